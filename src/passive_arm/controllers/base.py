"""The controller interface: one object per run, stepped once per control period.

Whoever runs the loop, the simulator or a real arm's control loop, calls :meth:`Controller.reset`
once with the arm's measured state at t = 0, then :meth:`Controller.update` once per period with
the time and the measured joint positions and velocities; ``update`` returns the two actuated
torques and advances the controller's own state (for the flat controller, its compensator) by
one period. ``events`` and ``mode`` say what the controller did.

The pieces of control law that every loop shares, the compensator step, the hold law and the
singularity guard, are written here once and serve plain floats (one run) and arrays (a batch).
"""

from __future__ import annotations

import math
import numbers
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.events import Event, EventKind, Mode
from passive_arm.exceptions import (
    ControllerStateError,
    InvalidControllerSettingError,
    InvalidControlTimeError,
    InvalidGuardError,
    InvalidMeasurementError,
    InvalidTimeStepError,
    NonFiniteInputError,
    PlanTooShortError,
    UnknownChoiceError,
)
from passive_arm.flat import Real
from passive_arm.trajectory import Plan

Array = NDArray[np.float64]
CompensatorIntegrator = Literal["rk4", "euler"]


@dataclass(frozen=True)
class Guard:
    """The singularity guard and the hold mode, shared by every loop (single run and batch).

    ``gamma_threshold`` [m/s^2]: a tracking controller holds once gamma comes within this of zero
    or takes the wrong sign; ``hold_damping`` [1/s]: the hold mode brakes the link-3 base with
    a = -hold_damping * base velocity.
    """

    gamma_threshold: float = 1e-3
    hold_damping: float = 2.0

    def __post_init__(self) -> None:
        for name in ("gamma_threshold", "hold_damping"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise InvalidGuardError(name, value)

    def gamma_ok(self, gamma: Real, sign: float) -> Any:
        """Whether gamma [m/s^2] has the plan's sign with a margin of the threshold (floats or
        arrays)."""
        return gamma * sign >= self.gamma_threshold

    def hold_acceleration(self, xd: Real, yd: Real) -> tuple[Real, Real]:
        """The hold law: base acceleration (ax, ay) = -hold_damping (xd, yd) [m/s^2]."""
        return -self.hold_damping * xd, -self.hold_damping * yd


DEFAULT_GUARD = Guard()


def compensator_step(
    xi: Real,
    eta: Real,
    thetad: Real,
    alpha1: Real,
    alpha2: Real,
    h: float,
    method: CompensatorIntegrator = "rk4",
) -> tuple[Real, Real]:
    """(xi, eta) after a period h [s] of held inputs: eta' = alpha1, xi' = eta - 2 thetad alpha2
    (docs/errata.md, E7; docs/derivations.md, D7).

    With held inputs RK4 integrates this exactly; forward Euler drops the alpha1 h^2 / 2 term.
    Floats or arrays alike.
    """
    xi_next = xi + (eta - 2.0 * thetad * alpha2) * h
    if method == "rk4":
        xi_next += 0.5 * alpha1 * h * h
    elif method != "euler":
        raise UnknownChoiceError("compensator integrator", method, ("rk4", "euler"))
    return xi_next, eta + alpha1 * h


_State = TypeVar("_State")

MIN_PLAN_PERIODS = 10
"""Fewest control periods a plan must last for any controller. With fewer, the held torques are a
coarse staircase of the plan's (see the TVLQR controller's discretization)."""


def require_reset(state: _State | None) -> _State:
    """The controller's state set by its reset, refused (the controller was never reset with the
    measured state) where it is None."""
    if state is None:
        raise ControllerStateError("call reset(q, qd) with the measured state before update")
    return state


def measured_state(t: float, q: ArrayLike, qd: ArrayLike) -> tuple[float, list[float], list[float]]:
    """The control time [s] (a finite number >= 0) and :func:`measured_joints`, refused with the
    package's errors otherwise."""
    real = isinstance(t, numbers.Real) and not isinstance(t, bool)  # type: ignore[unreachable]
    if not (real and math.isfinite(t) and t >= 0.0):
        raise InvalidControlTimeError(t)
    q_floats, qd_floats = measured_joints(q, qd)
    return float(t), q_floats, qd_floats


def measured_joints(q: ArrayLike, qd: ArrayLike) -> tuple[list[float], list[float]]:
    """The measured joint positions and velocities as three floats each, refused with the
    package's error when they are not three finite numbers each."""
    if isinstance(q, list) and isinstance(qd, list) and len(q) == len(qd) == 3:  # simulator
        values = q + qd
        if all(type(v) is float for v in values) and math.isfinite(sum(values)):
            return q, qd
    out = []
    for name, value in (("q", q), ("qd", qd)):
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidMeasurementError(name, value) from None
        if array.shape != (3,):
            raise InvalidMeasurementError(name, value)
        floats: list[float] = array.tolist()
        out.append(floats)
    if not np.all(np.isfinite(out)):
        raise NonFiniteInputError("the measured joint positions and velocities", out)
    return out[0], out[1]


class Controller(ABC):
    """A tracking controller for ``plan``, stepped once per ``period`` [s]."""

    kind: ClassVar[str]

    def __init__(self, plan: Plan, period: float) -> None:
        real = isinstance(period, numbers.Real) and not isinstance(period, bool)  # type: ignore[unreachable]
        if not (real and np.isfinite(period) and period > 0.0):
            raise InvalidTimeStepError("control period", period)
        if not isinstance(plan, Plan):
            raise InvalidControllerSettingError(self.kind, "plan", plan, "a Plan (plan_motion)")
        if plan.duration < MIN_PLAN_PERIODS * float(period) * (1.0 - 1e-9):
            raise PlanTooShortError(plan.duration, float(period), MIN_PLAN_PERIODS)
        self.plan = plan
        self.period = float(period)
        self.events: list[Event] = []
        self._mode = Mode.TRACK

    @property
    def mode(self) -> Mode:
        """What the controller does now (see :class:`~passive_arm.events.Mode`)."""
        return self._mode

    @property
    def compensator(self) -> tuple[float, float] | None:
        """The compensator state (xi [m/s^2], eta [m/s^3]) where the controller has one."""
        return None

    @abstractmethod
    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        """Start a run from the arm's measured joint positions and velocities (3,) at t = 0."""

    @abstractmethod
    def update(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        """Actuated torques (2,) [N m or N] for the measured state at time t [s]; advances the
        controller's own state by one period."""

    def _event(self, time: float, kind: EventKind, detail: str) -> None:
        self.events.append(Event(time, kind, detail))
