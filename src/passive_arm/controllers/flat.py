"""Trajectory tracking through the flat outputs (Section 5 of the paper).

:class:`FlatTrackingController` is the dynamic feedback of the paper: from measured joint positions
and velocities it computes the CP derivatives by Pinocchio's forward kinematics and eqs. (4), (5),
(8), (11), the auxiliary input v of eq. (14), the inversion law (12), the compensator rates
(NOTES.md, point 6) and the actuated torques through the exact partial linearization.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.exceptions import InvalidGainsError, NonFiniteInputError
from passive_arm.flat import (
    MATH_TRIG,
    Real,
    Trig,
    cp_derivatives,
    flat_outputs,
    link_components,
)
from passive_arm.linearization import measure, measured_values, partial_linearization
from passive_arm.model import Arm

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

    It multiplies the errors of the third, second, first and zeroth derivative (NOTES.md, point 5).
    """

    F: Array

    @classmethod
    def from_poles(cls, poles: Sequence[float]) -> Gains:
        """Gains placing the error dynamics' four real poles (all < 0) [1/s]."""
        p = np.asarray(poles, dtype=float).reshape(-1)
        if p.size == 1:
            p = np.repeat(p, 4)
        if p.size != 4 or not np.all(np.isfinite(p)):
            raise InvalidGainsError(f"give one or four finite poles, got {list(p)}")
        if np.any(p >= 0.0):
            raise InvalidGainsError(
                f"poles must lie in the open left half-plane (negative), got {list(p)}; "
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
) -> tuple[tuple[Real, Real], tuple[Real, ...]]:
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
    """One evaluation of the controller (a named tuple: built at every control step, cheaply).

    ``tau`` (2,) actuated torques; ``xid``, ``etad`` the compensator rates; ``flags`` (4, 2) the
    measured CP derivatives 0..3; ``reference`` (5, 2) the desired ones 0..4; ``gamma`` [m/s^2];
    ``alpha`` (2,) the compensator inputs of eq. (12); ``mode`` "track" or "hold" ("hold" also when
    a "track" call found gamma within the threshold of zero, or of the wrong sign).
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
    mode: str


class FlatTrackingController:
    """Dynamic feedback linearizing controller of Section 5.

    In "track" mode it makes y^(4) = v of eq. (14), so that the CP error obeys the linear error
    dynamics set by ``gains``. In "hold" mode (after the plan, or when |gamma| falls below
    ``gamma_threshold``) it brakes the link-3 base with a = -``hold_damping`` * base velocity
    (zero acceleration once at rest) and freezes the compensator, dividing by nothing.
    The compensator state (xi, eta) is passed in and its rates returned: the caller integrates it.
    """

    def __init__(
        self,
        arm: Arm,
        reference: FlatReference,
        gains: Gains | None = None,
        sign: float | None = None,
        gamma_threshold: float = 1e-3,
        hold_damping: float = 2.0,
    ) -> None:
        self.arm = arm
        self.reference = reference
        self.gains = gains or Gains.from_poles(DEFAULT_POLES)
        given = sign if sign is not None else getattr(reference, "sign", -1.0)
        self.sign = 1.0 if given > 0.0 else -1.0
        if not gamma_threshold > 0.0:
            raise ValueError(f"gamma_threshold must be positive, got {gamma_threshold}")
        self.gamma_threshold = float(gamma_threshold)
        self.hold_damping = float(hold_damping)
        self._data = arm.model.createData()
        self._gravity = (float(arm.gravity[0]), float(arm.gravity[1]))

    def measured_flags(self, q: ArrayLike, qd: ArrayLike, xi: float, eta: float) -> Array:
        """CP derivatives 0..3 (4, 2) from joint measurements by Pinocchio's frame kinematics."""
        link = measure(self.arm, q, qd, self._data).link
        return flat_outputs(link, xi, eta, self.arm.K, self.arm.gravity)

    def __call__(
        self, t: float, q: ArrayLike, qd: ArrayLike, xi: float, eta: float, mode: str = "track"
    ) -> ControlOutput:
        """Torques and compensator rates at time t [s] for the measured state.

        Runs on plain floats after one Pinocchio pass (``computeAllTerms``): a call costs tens of
        microseconds, so that a simulation at 1 kHz runs many times faster than real time.
        """
        if mode not in ("track", "hold"):
            raise ValueError(f"unknown mode '{mode}'; modes are 'track' and 'hold'")
        arm, K, (gx, gy) = self.arm, self.arm.K, self._gravity
        values = measured_values(arm, q, qd, self._data)
        xi, eta = float(xi), float(eta)
        if not math.isfinite(sum(values) + xi + eta):
            raise NonFiniteInputError("the measured state and the compensator state", values[:6])
        x, y, theta, xd, yd, thetad = values[:6]
        flags = cp_derivatives(
            x, y, math.cos(theta), math.sin(theta), xd, yd, thetad, xi, eta, K, gx, gy
        )
        desired = self.reference.flat_at(t)
        flag_rows = np.array(flags).reshape(4, 2)
        gam = xi - K * thetad * thetad
        if mode == "track" and gam * self.sign < self.gamma_threshold:
            mode = "hold"  # the singularity: never divide by a tiny gamma
        if mode == "hold":
            tau1, tau2, *_ = partial_linearization(
                values, -self.hold_damping * xd, -self.hold_damping * yd
            )
            zero = np.zeros(2)
            tau = np.array([tau1, tau2])
            return ControlOutput(tau, 0.0, 0.0, flag_rows, desired, gam, zero, zero, thetad, mode)
        v, link = feedback(self.gains, desired, flags, K, self.sign, gx, gy, MATH_TRIG)
        *_, thetad_flat, _, eta_flat, _, alpha1, alpha2, ax, ay = link
        tau1, tau2, *_ = partial_linearization(values, ax, ay)
        return ControlOutput(
            tau=np.array([tau1, tau2]),
            xid=eta_flat - 2.0 * thetad_flat * alpha2,
            etad=alpha1,
            flags=flag_rows,
            reference=desired,
            gamma=gam,
            v=np.array(v),
            alpha=np.array([alpha1, alpha2]),
            thetad=thetad,
            mode=mode,
        )
