"""The plant protocol: joint accelerations of an arm with a passive third joint from (q, qd, tau).

A plant is what a controller drives: a simulator's rigid-body engine (Pinocchio's ABA, MuJoCo) or,
through wrappers, the same engine seen through what a real arm adds to it: saturated actuators
(:class:`~passive_arm.plants.wrappers.TorqueLimits`) and noisy sensors
(:class:`~passive_arm.plants.wrappers.MeasurementNoise`). The simulation loops ask a plant for
four things only, so any member of the family serves any loop:

* :meth:`Plant.accelerations` for one state and :meth:`Plant.accelerations_batch` for many;
* :meth:`Plant.actuate`, the torques that reach the joints for the commanded ones;
* :meth:`Plant.measurement_noise`, the sensor error of one sample;
* :meth:`Plant.reset`, called at the start of every run (it restarts the noise stream).

Torques ``tau`` are the two actuated ones [N m or N]: the passive joint receives no torque but
the plant's friction. The engines apply one :class:`FrictionLaw` to the three joints: the URDF's
``<dynamics>`` damping and dry friction (:attr:`~passive_arm.model.Arm.joint_friction`) plus a
viscous ``passive_friction`` b on the passive joint, a model error of the plant's own
(docs/derivations.md, D12).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm._numbers import arm_of
from passive_arm.exceptions import (
    InvalidPlantError,
    NonFiniteStateError,
    PlantInputError,
    shown,
)
from passive_arm.model import NO_FRICTION, Arm

Array = NDArray[np.float64]

COULOMB_SPEED = 0.01
"""Joint speed [rad/s or m/s] over which dry friction f rises to its full value: the plants apply
f tanh(qd / COULOMB_SPEED), a smooth sign that explicit integrators can step (D12)."""


def _friction(b: Any, f: Any, qd: Any, tanh: Callable[[Any], Any]) -> Any:
    """-b qd - f tanh(qd / COULOMB_SPEED), for floats (``math.tanh``) or arrays (``np.tanh``)."""
    return -(b * qd) - f * tanh(qd / COULOMB_SPEED)


class FrictionLaw(NamedTuple):
    """Friction torques on the three joints, -b qd - f tanh(qd / COULOMB_SPEED) (D12).

    ``damping`` b is (3,) or, with one passive friction per run, (B, 3) [N m s/rad or N s/m];
    ``friction`` f is (3,) [N m or N]; ``joints`` the (b, f) of each joint as floats for one
    state (None with one passive friction per run).
    """

    damping: Array
    friction: Array
    joints: tuple[tuple[float, float], ...] | None

    def torques(self, qd: Array) -> Array:
        """The friction torques (3,) or (B, 3) at the joint velocities ``qd`` of that shape."""
        return np.asarray(_friction(self.damping, self.friction, qd, np.tanh))

    def torques_at(self, qd: Sequence[float]) -> list[float]:
        """The friction torques (3) at one state's joint velocities, as floats (the single-run
        loops call it at every integrator stage)."""
        if self.joints is None:
            raise InvalidPlantError("this friction has one value per run: step it with torques")
        (b1, f1), (b2, f2), (b3, f3) = self.joints
        v1, v2, v3 = qd
        tanh = math.tanh
        return [
            _friction(b1, f1, v1, tanh),
            _friction(b2, f2, v2, tanh),
            _friction(b3, f3, v3, tanh),
        ]


def friction_law(arm: Arm, passive_friction: ArrayLike, urdf_friction: bool) -> FrictionLaw | None:
    """The plant's :class:`FrictionLaw`: the URDF's damping and friction of ``arm``'s joints
    (unless ``urdf_friction`` is False) with ``passive_friction`` b [N m s/rad] (a number or one
    per run) added to the passive joint's damping; None when every coefficient is zero."""
    declared = arm.joint_friction if urdf_friction else NO_FRICTION
    extra = np.asarray(passive_friction, dtype=float)
    damping = np.tile(np.asarray(declared.damping, dtype=float), (*extra.shape, 1))
    damping[..., 2] += extra
    friction = np.asarray(declared.friction, dtype=float)
    if not (np.any(damping) or np.any(friction)):
        return None
    joints = (
        None if damping.ndim > 1 else tuple(zip(damping.tolist(), friction.tolist(), strict=True))
    )
    return FrictionLaw(damping, friction, joints)


def plant_option(
    name: str, value: object, positive: bool, scalar_only: str | None = None
) -> Array | float:
    """A plant's model-error option checked: a finite number, or (unless ``scalar_only`` names a
    plant that takes plain numbers only) an array with one per run; positive, or zero or positive.
    Raises :class:`~passive_arm.exceptions.InvalidPlantError` saying which."""
    per_run = "" if scalar_only else " or one per run"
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


def run_count(options: dict[str, Array | float]) -> int | None:
    """The number of runs of a plant's per-run options (None: all plain numbers), refused unless
    every array among them has that one length."""
    sizes = {name: np.size(v) for name, v in options.items() if np.ndim(v)}
    if len(set(sizes.values())) > 1:
        shown_sizes = ", ".join(f"{name} {size}" for name, size in sizes.items())
        raise InvalidPlantError(
            f"per-run options must have one value per run each, got {shown_sizes}; give arrays "
            "of one length (or plain numbers for errors every run shares)"
        )
    return next(iter(sizes.values()), None)


def flag_option(name: str, value: object) -> bool:
    """A plant's on/off option, refused unless it is a bool (a string such as "off" is true)."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidPlantError(f"{name} must be True or False, got {shown(value)}")
    return bool(value)


def finite(qdd: list[float], q: object, qd: object, tau: object) -> list[float]:
    """``qdd`` if its three accelerations are finite, else :class:`NonFiniteStateError` naming
    the state (a plant's check on its single-state result: one sum, no loop)."""
    if math.isfinite(qdd[0] + qdd[1] + qdd[2]):
        return qdd
    raise NonFiniteStateError(q, qd, tau)


def checked_batch(q: object, qd: object, tau: object) -> tuple[Array, Array, Array]:
    """``q``, ``qd`` (B, 3) and ``tau`` (B, 2) as float arrays, else :class:`PlantInputError`.
    Rows may be non-finite: they give non-finite rows, which a batch flags as diverged runs."""
    try:
        arrays = [np.asarray(v, dtype=float) for v in (q, qd, tau)]
    except (TypeError, ValueError):
        raise PlantInputError(q, qd, tau, batch=True) from None
    q_, qd_, tau_ = arrays
    if q_.ndim != 2 or q_.shape[1] != 3 or qd_.shape != q_.shape or tau_.shape != (len(q_), 2):
        raise PlantInputError(q, qd, tau, batch=True)
    return q_, qd_, tau_


class Plant(ABC):
    """Joint accelerations of a planar arm with a passive third joint under actuated torques."""

    @property
    @abstractmethod
    def arm(self) -> Arm:
        """The arm this plant simulates (its own masses and K, which may differ from a
        controller's model)."""

    @abstractmethod
    def accelerations(
        self, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]
    ) -> list[float]:
        """Joint accelerations (3) [rad/s^2 or m/s^2] at one state (q, qd) (3 each) under the
        actuated torques ``tau`` (2), as plain floats (the single-run loops call it at every
        integrator stage). Raises :class:`~passive_arm.exceptions.PlantInputError` for values of
        the wrong shape and :class:`~passive_arm.exceptions.NonFiniteStateError` where the
        accelerations are not finite."""

    @abstractmethod
    def accelerations_batch(self, q: Array, qd: Array, tau: Array) -> Array:
        """Joint accelerations (B, 3) at B states (B, 3) under actuated torques (B, 2); a run
        whose values are not finite gets a non-finite row (the batch flags it as diverged and goes
        on with the others). Raises :class:`~passive_arm.exceptions.PlantInputError` for arrays
        of other shapes."""

    def actuate(self, tau: Array) -> Array:
        """The actuated torques (2,) that reach the joints when ``tau`` is commanded."""
        return tau

    def measurement_noise(self) -> list[float] | None:
        """The sensor error on (q, qd) (6) for one sample, or None for exact sensors."""
        return None

    def reset(self) -> None:  # noqa: B027 (optional hook: most plants keep no run state)
        """Start a new run (a noisy plant restarts its noise stream from its seed)."""

    def describe(self) -> str:
        """One line saying what this plant is."""
        return type(self).__name__


class PlantWrapper(Plant):
    """A plant that changes one aspect of another and passes everything else through."""

    def __init__(self, plant: Plant) -> None:
        self.plant = plant

    @property
    def arm(self) -> Arm:
        return self.plant.arm

    def accelerations(
        self, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]
    ) -> list[float]:
        return self.plant.accelerations(q, qd, tau)

    def accelerations_batch(self, q: Array, qd: Array, tau: Array) -> Array:
        return self.plant.accelerations_batch(q, qd, tau)

    def actuate(self, tau: Array) -> Array:
        return self.plant.actuate(tau)

    def measurement_noise(self) -> list[float] | None:
        return self.plant.measurement_noise()

    def reset(self) -> None:
        self.plant.reset()

    def describe(self) -> str:
        return self.plant.describe()


class EnginePlant(Plant):
    """What both rigid-body engines share: the nominal arm, the model-error options checked once
    (:func:`plant_option`), the friction they apply (:func:`friction_law`) and their description.
    A subclass names its ``ENGINE``, calls :meth:`_set_options` first and sets ``_arm``, the
    model it integrates."""

    ENGINE: ClassVar[str]
    _arm: Arm

    def _set_options(
        self,
        arm: object,
        mass_scale: ArrayLike,
        K_scale: ArrayLike,
        passive_friction: ArrayLike,
        urdf_friction: object,
        scalar_only: str | None = None,
    ) -> None:
        """Check and keep the options (``scalar_only``: the engine takes plain numbers only)."""
        self.nominal = arm_of(arm)
        self.mass_scale = plant_option("mass_scale", mass_scale, True, scalar_only)
        self.K_scale = plant_option("K_scale", K_scale, True, scalar_only)
        self.passive_friction = plant_option(
            "passive_friction", passive_friction, False, scalar_only
        )
        self.urdf_friction = flag_option("urdf_friction", urdf_friction)
        self._friction = friction_law(self.nominal, self.passive_friction, self.urdf_friction)

    @property
    def arm(self) -> Arm:
        return self._arm

    def describe(self) -> str:
        """The engine's name and, in brackets, its model errors away from the nominal ones and
        the URDF's damping and friction it applies."""
        parts = [
            f"{name}{show_option(value)}"
            for name, value, neutral in (
                ("mass x", self.mass_scale, 1.0),
                ("K x", self.K_scale, 1.0),
                ("passive friction [N m s/rad] ", self.passive_friction, 0.0),
            )
            if np.any(np.asarray(value) != neutral)
        ]
        declared = self.nominal.joint_friction
        if self.urdf_friction and declared.any:
            words = [
                f"{name} {[round(v, 6) for v in values]}"
                for name, values in (("damping", declared.damping), ("friction", declared.friction))
                if any(values)
            ]
            parts.append("URDF " + " and ".join(words))
        return self.ENGINE + (f" ({', '.join(parts)})" if parts else "")
