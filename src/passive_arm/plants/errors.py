"""How a plant differs from the controller's model: :class:`PlantErrors` and the perturbed arm.

A plant simulates the nominal :class:`~passive_arm.model.Arm` with errors a controller does not
know of: every link's mass and inertia scaled, the passive link's K scaled, viscous damping on the
passive joint, dry friction on every joint, rotor inertia on the actuated joints. The first three
may have one value per run (a batch on one Pinocchio model, docs/derivations.md, D8); the last two
are one value for all runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm.exceptions import InvalidPlantError, InvalidScaleError, shown
from passive_arm.model import Arm, rebuilt

Array = NDArray[np.float64]


def plant_option(
    name: str, value: object, positive: bool, scalar_only: str | None = None
) -> Array | float:
    """A plant's model-error option checked: a finite number, or (unless ``scalar_only`` names a
    plant that takes plain numbers only) an array with one per run; positive, or zero or positive.
    Raises :class:`~passive_arm.exceptions.InvalidPlantError` saying which."""
    per_run = "" if scalar_only else " (or one per run, for a Pinocchio batch)"
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidPlantError(
            f"{name} must be a finite number{per_run}, got {shown(value)}"
        ) from None
    if scalar_only and array.ndim != 0:
        raise InvalidPlantError(
            f"{name} must be one number for {scalar_only}, got {shown(value)}; for one value "
            "per run use PinocchioPlant"
        )
    if array.ndim > 1 or array.size == 0 or not np.all(np.isfinite(array)):
        raise InvalidPlantError(f"{name} must be a finite number{per_run}, got {shown(value)}")
    if np.any(array <= 0.0 if positive else array < 0.0):
        bound = "positive" if positive else "zero or positive"
        raise InvalidPlantError(f"{name} must be {bound}, got {show_option(array)}")
    return float(array) if array.ndim == 0 else array.copy()


def show_option(value: ArrayLike) -> str:
    """An option for a message: a number, or the range of the per-run values."""
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        return f"{float(array):g}"
    return f"[{float(array.min()):g} .. {float(array.max()):g}] over {array.size} runs"


def _joint_values(name: str, value: object, size: int, unit: str) -> tuple[float, ...]:
    """``size`` finite numbers >= 0 (one number stands for all), else InvalidPlantError."""
    try:
        array = np.broadcast_to(np.asarray(value, dtype=float), (size,))
    except (TypeError, ValueError):
        array = np.full(size, np.nan)
    if not (np.all(np.isfinite(array)) and np.all(array >= 0.0)):
        raise InvalidPlantError(
            f"{name} must be one number or {size} (one per joint), finite and >= 0 [{unit}], "
            f"got {shown(value)}"
        )
    return tuple(float(v) for v in array)


@dataclass(frozen=True)
class PlantErrors:
    """What a plant adds to the nominal arm (checked on construction).

    ``mass_scale`` multiplies every link's mass and inertia; ``K_scale`` the passive link's K
    (through its inertia about the joint, its mass and centre of mass kept); ``passive_damping``
    is viscous friction on the passive joint [N m s/rad]; each may be an array with one value per
    run. ``friction`` is dry (Coulomb) friction on the three joints [N m or N] and
    ``rotor_inertia`` the two actuated joints' reflected rotor inertia [kg m^2 or kg], both added
    to what the URDF declares; one number stands for every joint.
    """

    mass_scale: Any = 1.0
    K_scale: Any = 1.0
    passive_damping: Any = 0.0
    friction: Any = (0.0, 0.0, 0.0)
    rotor_inertia: Any = (0.0, 0.0)

    def __post_init__(self) -> None:
        for name, positive in (("mass_scale", True), ("K_scale", True), ("passive_damping", False)):
            object.__setattr__(self, name, plant_option(name, getattr(self, name), positive))
        object.__setattr__(self, "friction", _joint_values("friction", self.friction, 3, "N m"))
        rotor = _joint_values("rotor_inertia", self.rotor_inertia, 2, "kg m^2")
        object.__setattr__(self, "rotor_inertia", rotor)

    @property
    def runs(self) -> int | None:
        """The number of runs of the per-run errors (None: all plain numbers), refused unless
        every array among them has that one length."""
        sizes = {
            name: np.size(v)
            for name, v in (
                ("mass_scale", self.mass_scale),
                ("K_scale", self.K_scale),
                ("passive_damping", self.passive_damping),
            )
            if np.ndim(v)
        }
        if len(set(sizes.values())) > 1:
            shown_sizes = ", ".join(f"{name} {size}" for name, size in sizes.items())
            raise InvalidPlantError(
                f"per-run errors must have one value per run each, got {shown_sizes}; give "
                "arrays of one length (or plain numbers for errors every run shares)"
            )
        return next(iter(sizes.values()), None)

    def scalar(self, plant: str) -> PlantErrors:
        """These errors, refused unless every one is a plain number (``plant`` takes no more)."""
        for name in ("mass_scale", "K_scale", "passive_damping"):
            plant_option(name, getattr(self, name), name != "passive_damping", plant)
        return self

    def describe(self) -> list[str]:
        """The errors away from the nominal arm, as short phrases."""
        parts = [
            f"{name}{show_option(value)}"
            for name, value, neutral in (
                ("mass x", self.mass_scale, 1.0),
                ("K x", self.K_scale, 1.0),
                ("passive damping [N m s/rad] ", self.passive_damping, 0.0),
            )
            if np.any(np.asarray(value) != neutral)
        ]
        if any(self.friction):
            parts.append(f"dry friction [N m or N] {list(self.friction)}")
        if any(self.rotor_inertia):
            parts.append(f"rotor inertia [kg m^2] {list(self.rotor_inertia)}")
        return parts


NO_ERRORS = PlantErrors()

SCALE_RANGE = (1e-3, 1e3)
"""Mass and K scales :func:`perturbed` accepts: a plant a thousand times heavier or lighter than
its model is another arm, and far beyond (1e300, 1e-300) the scaled inertias overflow or fall
below the model checks' tolerances, which would then blame the URDF."""


def smallest_K_scale(arm: Arm) -> float:
    """The K scale at and below which no rigid passive link exists: K = d3 (its centre of mass)
    needs I3 = m3 d3 (K - d3) = 0, and below it I3 < 0 (:func:`perturbed` refuses it)."""
    return arm.d3 / arm.K


def perturbed(
    arm: Arm,
    mass_scale: float = 1.0,
    K_scale: float = 1.0,
    rotor_inertia: tuple[float, float] = (0.0, 0.0),
) -> Arm:
    """A copy of ``arm`` with every link's mass and inertia times ``mass_scale``, the passive
    link's inertia about its joint changed so that K becomes ``K_scale`` times K (d3 kept), and
    ``rotor_inertia`` (2,) added to the actuated joints' armature (which Pinocchio's ABA and CRBA
    use): a plant that differs from the controller's model; ``arm`` itself when nothing changes.
    Raises :class:`InvalidScaleError` for scales that are not positive, outside
    :data:`SCALE_RANGE`, or would make I3 negative."""
    if not (mass_scale > 0.0 and K_scale > 0.0):
        raise InvalidScaleError(mass_scale, K_scale, "scales must be positive")
    low, high = SCALE_RANGE
    if not (low <= mass_scale <= high and low <= K_scale <= high):
        raise InvalidScaleError(
            mass_scale,
            K_scale,
            f"scales must lie within [{low:g}, {high:g}] (a model error, not another arm)",
            "for another arm, load its own URDF",
        )
    if mass_scale == 1.0 and K_scale == 1.0 and not any(rotor_inertia):
        return arm
    model = pin.Model(arm.model)
    for joint_id in range(1, model.njoints):
        inertia = model.inertias[joint_id]
        model.inertias[joint_id] = pin.Inertia(
            mass_scale * inertia.mass, inertia.lever, mass_scale * inertia.inertia
        )
    passive_id = arm.passive_joint_id
    inertia = model.inertias[passive_id]
    m3, d3 = inertia.mass, arm.d3
    new_I3 = K_scale * arm.K * m3 * d3 - m3 * d3**2  # I3 + m3 d3^2 = K m3 d3
    if not (new_I3 > 0.0 and np.isfinite(new_I3)):
        raise InvalidScaleError(
            mass_scale,
            K_scale,
            f"K would need a passive-link inertia I3 = {new_I3:.3g} kg m^2, not a positive number",
        )
    axis = arm.passive_local_jacobian[3:, 2]
    axis = axis / np.linalg.norm(axis)
    change = (new_I3 - mass_scale * arm.I3) * np.outer(axis, axis)
    rotational = np.asarray(inertia.inertia) + change
    model.inertias[passive_id] = pin.Inertia(inertia.mass, inertia.lever, rotational)
    if any(rotor_inertia):
        armature = np.array(model.armature, dtype=float)
        for joint, extra in zip(arm.joint_names[:2], rotor_inertia, strict=True):
            armature[model.joints[model.getJointId(joint)].idx_v] += extra
        model.armature = armature
    return rebuilt(arm, model)
