"""Trajectory tracking through the flat outputs (Section 5 of the paper).

:class:`FlatTrackingController` is the dynamic feedback of the paper as a law: from measured joint
positions and velocities and the compensator state (xi, eta) it computes the CP derivatives by
Pinocchio's frame kinematics and eqs. (4), (5), (8), (11), the auxiliary input v of eq. (14), the
inversion law (12), the compensator rates (docs/errata.md, E7) and the actuated torques through
the exact partial linearization. The continuous-time simulation evaluates it inside every
integrator stage. :class:`FlatController` is the same law as a
:class:`~passive_arm.controllers.base.Controller` stepped once per control period, owning its
compensator: the object a real control loop or the sampled-data simulation uses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics
from passive_arm._numbers import real
from passive_arm.controllers.base import (
    DEFAULT_GUARD,
    CompensatorIntegrator,
    Controller,
    Guard,
    compensator_step,
    measured_joints,
    measured_state,
    require_reset,
)
from passive_arm.events import EventKind, Mode
from passive_arm.exceptions import (
    InitialStateError,
    InvalidGainsError,
    InvalidModeError,
    InvalidTypeError,
    NonFiniteInputError,
    UnknownChoiceError,
    shown,
)
from passive_arm.flat import (
    MATH_TRIG,
    LinkComponents,
    Real,
    Trig,
    cp_derivatives,
    flat_outputs,
    link_components,
)
from passive_arm.linearization import measure, partial_linearization
from passive_arm.model import Arm
from passive_arm.trajectory import Plan

Array = NDArray[np.float64]

DEFAULT_POLES: tuple[float, float, float, float] = (-2.0, -2.0, -2.0, -2.0)


class FlatReference(Protocol):
    """Anything that gives the desired CP and its derivatives 0..4, like a planned trajectory:
    ``flat`` at an array of times, ``flat_at`` at one time (clamped to [0, T])."""

    @property
    def duration(self) -> float: ...

    def flat(self, t: ArrayLike, orders: int = 5) -> Array: ...

    def flat_at(self, t: float) -> Array: ...


@dataclass(frozen=True)
class Gains:
    """Gain row F = [f3 f2 f1 f0] of eq. (14), the same for both CP coordinates.

    It multiplies the errors of the third, second, first and zeroth derivative (docs/errata.md,
    E6).
    """

    F: Array

    def __post_init__(self) -> None:
        """Refuse a gain row that is not four finite numbers making the error dynamics stable
        (s^4 + f3 s^3 + f2 s^2 + f1 s + f0 with every root in the open left half-plane)."""
        try:
            F = np.asarray(self.F, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InvalidGainsError(
                f"the gain row F must be four numbers, got {self.F!r}"
            ) from None
        if F.shape != (4,) or not np.all(np.isfinite(F)):
            raise InvalidGainsError(f"the gain row F must be four finite numbers, got {shown(F)}")
        if np.any(np.roots(np.r_[1.0, F]).real >= 0.0):
            raise InvalidGainsError(
                f"the gain row F = {shown(F)} leaves an error-dynamics pole with real part >= 0; "
                "give gains of a stable s^4 + f3 s^3 + f2 s^2 + f1 s + f0, e.g. Gains.from_poles"
            )
        object.__setattr__(self, "F", F)

    @classmethod
    def from_poles(cls, poles: Sequence[float]) -> Gains:
        """Gains placing the error dynamics' four real poles (all < 0) [1/s]."""
        try:
            p = np.asarray(poles, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InvalidGainsError(f"give one or four finite poles, got {shown(poles)}") from None
        if p.size == 1:
            p = np.repeat(p, 4)
        if p.size != 4 or not np.all(np.isfinite(p)):
            raise InvalidGainsError(f"give one or four finite poles, got {shown(p)}")
        if np.any(p >= 0.0):
            raise InvalidGainsError(
                f"poles must lie in the open left half-plane (negative), got {shown(p)}; "
                "e.g. -2 for the paper's gains [8 24 32 16]"
            )
        coefficients = np.poly(p)  # s^4 + f3 s^3 + f2 s^2 + f1 s + f0
        return cls(F=np.asarray(coefficients[1:], dtype=float))

    def law(self, desired: Sequence[float], measured: Sequence[Real]) -> Real:
        """Eq. (14) for one coordinate: desired derivatives 0..4 against measured 0..3.

        Floats or arrays alike (the single controller and the batch use it).
        """
        f3, f2, f1, f0 = self._coefficients
        d0, d1, d2, d3, d4 = desired
        y0, y1, y2, y3 = measured
        return d4 + f3 * (d3 - y3) + f2 * (d2 - y2) + f1 * (d1 - y1) + f0 * (d0 - y0)

    @cached_property
    def _coefficients(self) -> tuple[float, float, float, float]:
        f3, f2, f1, f0 = self.F.tolist()
        return f3, f2, f1, f0


def feedback(
    gains: Gains,
    desired: Array,
    flags: Sequence[Real],
    K: float,
    sign: float,
    gx: float,
    gy: float,
    trig: Trig,
) -> tuple[tuple[Real, Real], LinkComponents]:
    """The tracking law on components: v of eq. (14), then the inverse flat map of Section 3.

    ``desired`` (5, 2) are the reference CP derivatives 0..4, ``flags`` the measured ones 0..3 as
    8 components (floats for one arm, arrays for a batch, with the matching ``trig``). Returns v
    and :func:`passive_arm.flat.link_components` of (flags, v): the base acceleration, alpha1,
    alpha2 that make y^(4) = v.
    """
    dx, dy = desired.T.tolist()
    vx, vy = gains.law(dx, flags[0::2]), gains.law(dy, flags[1::2])
    components: list[Real] = [*flags, vx, vy]  # type: ignore[list-item]  # Real: float or array
    return (vx, vy), link_components(components, K, sign, gx, gy, trig)


class ControlOutput(NamedTuple):
    """One evaluation of the law (a named tuple: built at every control step, cheaply).

    ``tau`` (2,) actuated torques; ``xid``, ``etad`` the compensator rates; ``flags`` (4, 2) the
    measured CP derivatives 0..3; ``reference`` (5, 2) the desired ones 0..4; ``gamma`` [m/s^2];
    ``alpha`` (2,) the compensator inputs of eq. (12); ``mode`` track or hold (hold also when a
    track call found gamma within the guard's threshold of zero, or of the wrong sign).
    """

    tau: Array
    xid: float
    etad: float
    flags: Array
    reference: Array
    gamma: float
    v: Array
    alpha: Array
    thetad: float
    mode: Mode


class FlatTrackingController:
    """Dynamic feedback linearizing law of Section 5.

    In track mode it makes y^(4) = v of eq. (14), so that the CP error obeys the linear error
    dynamics set by ``gains``. In hold mode (after the plan, or when the ``guard`` acts on gamma)
    it brakes the link-3 base with the guard's hold law and freezes the compensator, dividing by
    nothing. The compensator state (xi, eta) is passed in and its rates returned: the caller
    integrates it.
    """

    def __init__(
        self,
        arm: Arm,
        reference: FlatReference,
        gains: Gains | None = None,
        sign: float | None = None,
        guard: Guard = DEFAULT_GUARD,
    ) -> None:
        self.arm = arm
        self.reference = reference
        self.gains = gains or Gains.from_poles(DEFAULT_POLES)
        given = sign if sign is not None else getattr(reference, "sign", -1.0)
        self.sign = 1.0 if given > 0.0 else -1.0
        self.guard = guard
        self._data = arm.model.createData()
        self._gravity = (float(arm.gravity[0]), float(arm.gravity[1]))

    def measured_flags(self, q: ArrayLike, qd: ArrayLike, xi: float, eta: float) -> Array:
        """CP derivatives 0..3 (4, 2) from joint measurements by Pinocchio's frame kinematics."""
        link = measure(self.arm, q, qd, self._data).link
        return flat_outputs(link, xi, eta, self.arm.K, self.arm.gravity)

    def __call__(
        self, t: float, q: ArrayLike, qd: ArrayLike, xi: float, eta: float, mode: str = Mode.TRACK
    ) -> ControlOutput:
        """Torques and compensator rates at time t [s] for the measured state.

        Runs on plain floats after one Pinocchio pass (``computeAllTerms``): a call costs tens of
        microseconds, so that a simulation at 1 kHz runs many times faster than real time.
        """
        if mode not in (Mode.TRACK, Mode.HOLD):
            raise InvalidModeError(mode)
        arm, K, (gx, gy) = self.arm, self.arm.K, self._gravity
        m = measure(arm, q, qd, self._data)
        xi, eta = float(xi), float(eta)
        if not math.isfinite(sum(m) + xi + eta):
            raise NonFiniteInputError("the measured state and the compensator state", list(m[:6]))
        x, y, theta, xd, yd, thetad = m[:6]
        flags = cp_derivatives(
            x, y, math.cos(theta), math.sin(theta), xd, yd, thetad, xi, eta, K, gx, gy
        )
        desired = self.reference.flat_at(t)
        flag_rows = np.array(flags).reshape(4, 2)
        gam = xi - K * thetad * thetad
        if mode == Mode.TRACK and not self.guard.gamma_ok(gam, self.sign):
            mode = Mode.HOLD  # the singularity: never divide by a tiny gamma
        if mode == Mode.HOLD:
            tau1, tau2, *_ = partial_linearization(m, *self.guard.hold_acceleration(xd, yd))
            zero = np.zeros(2)
            tau = np.array([tau1, tau2])
            hold = Mode.HOLD
            return ControlOutput(tau, 0.0, 0.0, flag_rows, desired, gam, zero, zero, thetad, hold)
        v, link = feedback(self.gains, desired, flags, K, self.sign, gx, gy, MATH_TRIG)
        tau1, tau2, *_ = partial_linearization(m, link.ax, link.ay)
        return ControlOutput(
            tau=np.array([tau1, tau2]),
            xid=link.eta - 2.0 * link.thetad * link.alpha2,
            etad=link.alpha1,
            flags=flag_rows,
            reference=desired,
            gamma=gam,
            v=np.array(v),
            alpha=np.array([link.alpha1, link.alpha2]),
            thetad=thetad,
            mode=Mode.TRACK,
        )


class FlatController(Controller):
    """The paper's controller of Section 5, stepped once per ``period`` [s].

    ``poles`` [1/s] (one or four) or ``gains`` set the CP error dynamics; ``xi0`` (default: the
    plan's xi_s) and ``eta0`` are the compensator's values at :meth:`reset`; between samples the
    compensator is integrated from the held inputs by ``compensator_integrator``. After T, or
    when the ``guard`` acts on gamma, it holds the arm (events ``end_of_plan``, ``singularity``).
    """

    kind = "flat"

    def __init__(
        self,
        plan: Plan,
        period: float = 1e-3,
        poles: Sequence[float] | None = None,
        gains: Gains | None = None,
        xi0: float | None = None,
        eta0: float = 0.0,
        guard: Guard = DEFAULT_GUARD,
        compensator_integrator: CompensatorIntegrator = "rk4",
    ) -> None:
        super().__init__(plan, period)
        if gains is not None and poles is not None:
            raise InvalidGainsError("give poles or gains, not both (the gains set the poles)")
        if gains is not None and not isinstance(gains, Gains):
            raise InvalidGainsError(f"gains must be a Gains (Gains.from_poles), got {gains!r}")
        if not isinstance(guard, Guard):
            raise InvalidTypeError(
                "guard", guard, "a Guard", "give Guard(gamma_threshold=..., hold_damping=...)"
            )
        gains = gains or Gains.from_poles(DEFAULT_POLES if poles is None else poles)
        self.law = FlatTrackingController(plan.arm, plan, gains, plan.sign, guard)
        self.xi0 = plan.xi[0] if xi0 is None else real("xi0", xi0, "m/s^2")
        self.eta0 = real("eta0", eta0, "m/s^3")
        if not (math.isfinite(self.xi0) and math.isfinite(self.eta0)):
            raise InitialStateError(
                f"the initial compensator state must be finite numbers, got {[self.xi0, self.eta0]}"
            )
        if compensator_integrator not in ("rk4", "euler"):
            raise UnknownChoiceError(
                "compensator integrator", compensator_integrator, ("rk4", "euler")
            )
        self.compensator_integrator = compensator_integrator
        self.last: ControlOutput | None = None
        self._state: tuple[float, float] | None = None

    @property
    def compensator(self) -> tuple[float, float] | None:
        return self._state

    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        """Start from the measured state, with the compensator at (xi0, eta0); refuse an initial
        gamma = xi0 - K thetad^2 of the wrong sign or within the guard's threshold of zero."""
        _, qd_floats = measured_joints(q, qd)
        arm, plan = self.plan.arm, self.plan
        thetad = float(kinematics.link_rate(arm, np.array(qd_floats)))
        gamma0 = self.xi0 - arm.K * thetad * thetad
        if not self.law.guard.gamma_ok(gamma0, plan.sign):
            raise InitialStateError(
                f"initial gamma = xi0 - K*thetad^2 = {gamma0:.4g} m/s^2 must have the plan's sign "
                f"({plan.sign:+.0f}) and |gamma| >= {self.law.guard.gamma_threshold:g}; choose an "
                f"initial xi like the plan's xi_s = {plan.xi[0]:g}"
            )
        self.set_compensator(self.xi0, self.eta0)
        self.events.clear()
        self._mode = Mode.TRACK
        self.last = None

    def set_compensator(self, xi: float, eta: float) -> None:
        """Set the compensator state (xi [m/s^2], eta [m/s^3]) (the continuous-time simulation
        integrates it with the joints)."""
        self._state = (float(xi), float(eta))

    def evaluate(self, t: float, q: ArrayLike, qd: ArrayLike) -> ControlOutput:
        """The law at time t for the measured state and the current compensator, with the mode
        changes it causes (end of plan, singularity) and their events; the compensator is not
        advanced."""
        xi, eta = require_reset(self._state)
        if self._mode == Mode.TRACK and t >= self.plan.duration - 1e-12:
            self._mode = Mode.HOLD
            self._event(t, EventKind.END_OF_PLAN, "plan finished: holding the arm at rest")
        out = self.law(t, q, qd, xi, eta, self._mode)
        if self._mode == Mode.TRACK and out.mode == Mode.HOLD:
            self._mode = Mode.HOLD
            crossed = out.gamma * self.plan.sign <= 0.0
            threshold = self.law.guard.gamma_threshold
            self._event(
                t,
                EventKind.SINGULARITY,
                f"gamma = {out.gamma:.3g} m/s^2 "
                + ("changed sign" if crossed else f"came within {threshold:g}")
                + " of the singularity gamma = 0: switched to hold",
            )
        self.last = out
        return out

    def update(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        t, q_floats, qd_floats = measured_state(t, q, qd)
        out = self.evaluate(t, q_floats, qd_floats)
        if out.mode == Mode.TRACK and self._state is not None:
            alpha1, alpha2 = out.alpha.tolist()
            self._state = compensator_step(
                self._state[0], self._state[1], out.thetad, alpha1, alpha2, self.period,
                self.compensator_integrator,
            )  # fmt: skip
        return out.tau
