"""The plant protocol: joint accelerations of an arm with a passive third joint from (q, qd, tau).

A plant is what a controller drives: a simulator's rigid-body engine (Pinocchio's ABA, MuJoCo,
:mod:`~passive_arm.plants.engines`) or, through wrappers (:mod:`~passive_arm.plants.wrappers`),
the same engine seen through what a real arm adds to it: actuators that saturate, lag, add noise
or act late, external pushes, noisy or quantized sensors. The simulation loops ask a plant for
five things only, so any member of the family serves any loop:

* :meth:`Plant.accelerations` for one state and :meth:`Plant.accelerations_batch` for many;
* :meth:`Plant.actuate`, the torques that reach the joints for the ones commanded at time t,
  once per control period;
* :meth:`Plant.measure`, the joint positions and velocities the sensors report for the true ones;
* :meth:`Plant.reset`, called at the start of every run (noise streams restart, actuators rest);
* :meth:`Plant.events`, what the plant did that a run should report (torques clipped).

Torques ``tau`` are the two actuated ones [N m or N]: the passive joint receives no torque but
the plant's friction. The engines apply one :class:`FrictionLaw` to the three joints: the URDF's
``<dynamics>`` damping and dry friction (:attr:`~passive_arm.model.Arm.joint_friction`) plus the
plant's own errors (:class:`~passive_arm.plants.errors.PlantErrors`: viscous damping on the
passive joint, dry friction on every joint; docs/derivations.md, D12).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, NamedTuple

import numpy as np
from numpy.typing import NDArray

from passive_arm._numbers import arm_of
from passive_arm.events import Event
from passive_arm.exceptions import (
    InvalidPlantError,
    InvalidTypeError,
    NonFiniteStateError,
    PlantInputError,
    shown,
)
from passive_arm.model import NO_FRICTION, Arm
from passive_arm.plants.errors import NO_ERRORS, PlantErrors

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


def friction_law(arm: Arm, errors: PlantErrors, urdf_friction: bool) -> FrictionLaw | None:
    """The plant's :class:`FrictionLaw`: the URDF's damping and friction of ``arm``'s joints
    (unless ``urdf_friction`` is False) with the errors' ``passive_damping`` b [N m s/rad] (a
    number or one per run) added to the passive joint's damping and their dry ``friction`` to
    every joint's; None when every coefficient is zero."""
    declared = arm.joint_friction if urdf_friction else NO_FRICTION
    extra = np.asarray(errors.passive_damping, dtype=float)
    damping = np.tile(np.asarray(declared.damping, dtype=float), (*extra.shape, 1))
    damping[..., 2] += extra
    friction = np.asarray(declared.friction, dtype=float) + np.asarray(errors.friction)
    if not (np.any(damping) or np.any(friction)):
        return None
    joints = (
        None if damping.ndim > 1 else tuple(zip(damping.tolist(), friction.tolist(), strict=True))
    )
    return FrictionLaw(damping, friction, joints)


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

    threads: int | None = None
    """Threads of the plant's batched Pinocchio calls (None: chosen by the batch's size); a
    batch run gives the controller the same (:func:`~passive_arm.simulation.simulate_batch`)."""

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

    def actuate(self, tau: Array, t: float) -> Array:
        """The actuated torques (2,) or (B, 2) that reach the joints over the control period
        starting at t [s] when ``tau`` is commanded (called once per period)."""
        return tau

    @property
    def nominal_arm(self) -> Arm:
        """The arm this plant was made for, before its errors (what a controller's plan names)."""
        return self.arm

    @property
    def runs(self) -> int | None:
        """The number of runs of per-run errors (None: one plant for every run)."""
        return None

    def run(self, b: int) -> Plant:
        """The plant of run ``b`` alone (this plant, unless its errors differ per run)."""
        return self

    def measure(self, x: list[float]) -> list[float]:
        """The joint positions and velocities (6) the sensors report for the true ones ``x``."""
        return x

    @property
    def exact_sensors(self) -> bool:
        """Whether :meth:`measure` reports the true state (a batch needs it)."""
        return True

    @property
    def stateless_actuators(self) -> bool:
        """Whether :meth:`actuate` depends on the commanded torque only, so that it may be called
        at any instant (the continuous-time loop needs it)."""
        return True

    def reset(self) -> None:  # noqa: B027 (optional hook: most plants keep no run state)
        """Start a new run (noise streams restart from their seeds, actuators from rest)."""

    def events(self) -> list[Event]:
        """What the plant did since :meth:`reset` that a run reports."""
        return []

    def describe(self) -> str:
        """One line saying what this plant is."""
        return type(self).__name__


class PlantWrapper(Plant):
    """A plant that changes one aspect of another and passes everything else through."""

    def __init__(self, plant: Plant) -> None:
        self.plant = plant_of(plant)

    @property
    def arm(self) -> Arm:
        return self.plant.arm

    def accelerations(
        self, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]
    ) -> list[float]:
        return self.plant.accelerations(q, qd, tau)

    def accelerations_batch(self, q: Array, qd: Array, tau: Array) -> Array:
        return self.plant.accelerations_batch(q, qd, tau)

    def actuate(self, tau: Array, t: float) -> Array:
        return self.plant.actuate(tau, t)

    @property
    def nominal_arm(self) -> Arm:
        return self.plant.nominal_arm

    @property
    def runs(self) -> int | None:
        return self.plant.runs

    def run(self, b: int) -> Plant:
        inner = self.plant.run(b)
        if inner is self.plant:
            return self
        twin = copy.copy(self)
        twin.plant = inner
        return twin

    def measure(self, x: list[float]) -> list[float]:
        return self.plant.measure(x)

    @property
    def exact_sensors(self) -> bool:
        return self.plant.exact_sensors

    @property
    def threads(self) -> int | None:  # type: ignore[override]  # read through to the plant
        return self.plant.threads

    @property
    def stateless_actuators(self) -> bool:
        return self.plant.stateless_actuators

    def reset(self) -> None:
        self.plant.reset()

    def events(self) -> list[Event]:
        return self.plant.events()

    def describe(self) -> str:
        return self.plant.describe()


class EnginePlant(Plant):
    """What every rigid-body engine shares: the nominal arm, the model errors checked once
    (:class:`~passive_arm.plants.errors.PlantErrors`), the friction law applied
    (:func:`friction_law`) and the description. A subclass names its ``ENGINE`` and, after this
    constructor, sets ``_arm``, the model it integrates."""

    ENGINE: ClassVar[str]
    PER_RUN: ClassVar[bool] = False
    """Whether the engine takes errors with one value per run (one model for a batch)."""
    _arm: Arm

    def __init__(
        self, arm: Arm, errors: PlantErrors = NO_ERRORS, urdf_friction: bool = True
    ) -> None:
        if not isinstance(errors, PlantErrors):
            raise InvalidPlantError(
                f"errors must be a PlantErrors (passive_arm.plants.PlantErrors(mass_scale=...)), "
                f"got {shown(errors)}"
            )
        self.nominal = arm_of(arm)
        self.errors = errors if self.PER_RUN else errors.scalar(f"{self.ENGINE}'s plant")
        self._runs = errors.runs
        self.urdf_friction = flag_option("urdf_friction", urdf_friction)
        self._friction = friction_law(self.nominal, self.errors, self.urdf_friction)

    @property
    def arm(self) -> Arm:
        return self._arm

    @property
    def nominal_arm(self) -> Arm:
        return self.nominal

    @property
    def runs(self) -> int | None:
        return self._runs

    def run(self, b: int) -> Plant:
        if self._runs is None:
            return self
        errors = self.errors
        one = dataclasses.replace(
            errors,
            **{
                name: float(np.broadcast_to(getattr(errors, name), (self._runs,))[b])
                for name in ("mass_scale", "K_scale", "passive_damping")
            },
        )
        return type(self)(self.nominal, one, urdf_friction=self.urdf_friction)

    def describe(self) -> str:
        """The engine's name and, in brackets, its model errors away from the nominal ones and
        the URDF's damping and friction it applies."""
        parts = self.errors.describe()
        declared = self.nominal.joint_friction
        if self.urdf_friction and declared.any:
            words = [
                f"{name} {[round(v, 6) for v in values]}"
                for name, values in (("damping", declared.damping), ("friction", declared.friction))
                if any(values)
            ]
            parts.append("URDF " + " and ".join(words))
        return self.ENGINE + (f" ({', '.join(parts)})" if parts else "")


def plant_of(value: object) -> Plant:
    """``value`` if it is a :class:`Plant`, else :class:`InvalidTypeError`."""
    if not isinstance(value, Plant):
        raise InvalidTypeError(
            "plant", value, "a Plant", "make one with passive_arm.make_plant(arm)"
        )
    return value
