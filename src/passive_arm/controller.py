"""Trajectory tracking through the flat outputs (Section 5 of the paper).

:class:`FlatTrackingController` is the dynamic feedback of the paper: from measured joint positions
and velocities it computes the CP derivatives by Pinocchio's forward kinematics and eqs. (4), (5),
(8), (11), the auxiliary input v of eq. (14), the inversion law (12), the compensator rates
(NOTES.md, point 6) and the actuated torques through the exact partial linearization.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.exceptions import InvalidGainsError
from passive_arm.flat import flat_outputs, link_from_flat
from passive_arm.linearization import measure, torques_for_acceleration
from passive_arm.model import Arm

Array = NDArray[np.float64]

DEFAULT_POLES: tuple[float, float, float, float] = (-2.0, -2.0, -2.0, -2.0)


class FlatReference(Protocol):
    """Anything that gives the desired CP and its derivatives 0..4, like a planned trajectory."""

    @property
    def duration(self) -> float: ...

    def flat(self, t: ArrayLike, orders: int = 5) -> Array: ...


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

    def auxiliary_input(self, desired: Array, flags: Array) -> Array:
        """v of eq. (14): desired CP derivatives 0..4 (5, 2) against measured 0..3 (..., 4, 2)."""
        f3, f2, f1, f0 = self.F
        v = desired[4] + f3 * (desired[3] - flags[..., 3, :]) + f2 * (desired[2] - flags[..., 2, :])
        return np.asarray(
            v + f1 * (desired[1] - flags[..., 1, :]) + f0 * (desired[0] - flags[..., 0, :])
        )


@dataclass(frozen=True)
class ControlOutput:
    """One evaluation of the controller.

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

    def measured_flags(self, q: ArrayLike, qd: ArrayLike, xi: float, eta: float) -> Array:
        """CP derivatives 0..3 (4, 2) from joint measurements by Pinocchio's frame kinematics."""
        link = measure(self.arm, q, qd, self._data).link
        return flat_outputs(link, xi, eta, self.arm.K, self.arm.gravity)

    def __call__(
        self, t: float, q: ArrayLike, qd: ArrayLike, xi: float, eta: float, mode: str = "track"
    ) -> ControlOutput:
        """Torques and compensator rates at time t [s] for the measured state."""
        arm = self.arm
        m = measure(arm, q, qd, self._data)
        flags = flat_outputs(m.link, xi, eta, arm.K, arm.gravity)
        desired = self.reference.flat(np.array([min(max(t, 0.0), self.reference.duration)]))[0]
        gam = float(xi - arm.K * m.link[5] ** 2)
        if mode == "track" and gam * self.sign < self.gamma_threshold:
            mode = "hold"  # the singularity: never divide by a tiny gamma
        if mode == "hold":
            a = -self.hold_damping * m.link[3:5]
            tau = torques_for_acceleration(m, a).tau
            zero = np.zeros(2)
            return ControlOutput(tau, 0.0, 0.0, flags, desired, gam, zero, zero, m.link[5], mode)
        if mode != "track":
            raise ValueError(f"unknown mode '{mode}'; modes are 'track' and 'hold'")
        v = self.gains.auxiliary_input(desired, flags)
        link = link_from_flat(np.vstack([flags, v]), arm.K, self.sign, arm.gravity)
        tau = torques_for_acceleration(m, link.base_acceleration).tau
        return ControlOutput(
            tau=tau,
            xid=float(link.xid),
            etad=float(link.alpha1),
            flags=flags,
            reference=desired,
            gamma=gam,
            v=v,
            alpha=np.array([float(link.alpha1), float(link.alpha2)]),
            thetad=float(m.link[5]),
            mode=mode,
        )
