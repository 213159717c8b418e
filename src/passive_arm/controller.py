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

from passive_arm.flat import flat_outputs, link_from_flat
from passive_arm.linearization import linearizing_torques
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
            raise ValueError(f"give one or four finite poles, got {list(p)}")
        if np.any(p >= 0.0):
            raise ValueError(
                f"poles must lie in the open left half-plane (negative), got {list(p)}; "
                "e.g. -2 for the paper's gains [8 24 32 16]"
            )
        coefficients = np.poly(p)  # s^4 + f3 s^3 + f2 s^2 + f1 s + f0
        return cls(F=np.asarray(coefficients[1:], dtype=float))


@dataclass(frozen=True)
class ControlOutput:
    """One evaluation of the controller.

    ``tau`` (2,) actuated torques; ``xid``, ``etad`` the compensator rates; ``flags`` (4, 2) the
    measured CP derivatives 0..3; ``reference`` (5, 2) the desired ones 0..4; ``gamma`` [m/s^2].
    """

    tau: Array
    xid: float
    etad: float
    flags: Array
    reference: Array
    gamma: float
    v: Array


class FlatTrackingController:
    """Dynamic feedback linearizing controller with its own compensator state (xi, eta)."""

    def __init__(
        self, arm: Arm, reference: FlatReference, gains: Gains | None = None, sign: float = -1.0
    ) -> None:
        self.arm = arm
        self.reference = reference
        self.gains = gains or Gains.from_poles(DEFAULT_POLES)
        self.sign = float(np.sign(sign)) or -1.0

    def measured_flags(self, q: ArrayLike, qd: ArrayLike, xi: float, eta: float) -> Array:
        """CP derivatives 0..3 (4, 2) from joint measurements by Pinocchio's frame kinematics."""
        base, theta = self.arm.link_pose(q)
        velocity, thetad = self.arm.link_velocity(q, qd)
        state = np.array([base[0], base[1], theta, velocity[0], velocity[1], thetad])
        return flat_outputs(state, xi, eta, self.arm.K, self.arm.gravity)

    def __call__(
        self, t: float, q: ArrayLike, qd: ArrayLike, xi: float, eta: float
    ) -> ControlOutput:
        """Torques and compensator rates at time t [s] for the measured state."""
        arm = self.arm
        flags = self.measured_flags(q, qd, xi, eta)
        desired = self.reference.flat(np.array([min(t, self.reference.duration)]))[0]
        f3, f2, f1, f0 = self.gains.F
        v = desired[4] + f3 * (desired[3] - flags[3]) + f2 * (desired[2] - flags[2])
        v = v + f1 * (desired[1] - flags[1]) + f0 * (desired[0] - flags[0])
        link = link_from_flat(np.vstack([flags, v]), arm.K, self.sign, arm.gravity)
        result = linearizing_torques(arm, q, qd, link.base_acceleration)
        return ControlOutput(
            tau=result.tau,
            xid=float(link.xid),
            etad=float(link.alpha1),
            flags=flags,
            reference=desired,
            gamma=float(link.gamma),
            v=v,
        )
