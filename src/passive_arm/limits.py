"""The URDF's effort and velocity limits along a plan: where a plan first exceeds each of them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from passive_arm.model import Arm

Quantity = Literal["torque", "speed"]


@dataclass(frozen=True)
class LimitViolation:
    """The first time ``time`` [s] at which ``joint`` exceeds its URDF limit: its |torque|
    (effort) or |speed| (velocity) ``value`` against ``limit``, in ``unit``."""

    joint: str
    quantity: Quantity
    time: float
    value: float
    limit: float
    unit: str

    def __str__(self) -> str:
        kind = "effort" if self.quantity == "torque" else "velocity"
        return (
            f"joint '{self.joint}' reaches a {self.quantity} of {self.value:.4g} {self.unit} at "
            f"t = {self.time:.4g} s, beyond its URDF {kind} limit {self.limit:.4g} {self.unit}"
        )


def limit_violations(
    arm: Arm, t: NDArray[np.float64], qd: NDArray[np.float64], tau: NDArray[np.float64]
) -> tuple[LimitViolation, ...]:
    """Every joint and quantity that exceeds its limit at times t (N,) with joint speeds qd
    (N, 3) and torques tau (N, 3), each at its first time, earliest first. The passive joint's
    effort limit (zero) is not a torque bound: its torque is zero along any plan."""
    found = []
    speed_units = ["rad/s" if kind == "R" else "m/s" for kind in arm.joint_types]
    torque_units = ["N m" if kind == "R" else "N" for kind in arm.joint_types]
    velocity = np.asarray(arm.model.velocityLimit, dtype=float)
    bounds: list[tuple[Quantity, int, NDArray[np.float64], float, str]] = [
        ("torque", k, tau[:, k], float(arm.effort_limits[k]), torque_units[k]) for k in range(2)
    ]
    bounds += [("speed", k, qd[:, k], float(velocity[k]), speed_units[k]) for k in range(3)]
    for quantity, k, values, limit, unit in bounds:
        over = np.abs(values) > limit * (1 + 1e-9)
        if np.isfinite(limit) and limit > 0.0 and over.any():
            i = int(np.argmax(over))
            value = float(abs(values[i]))
            found.append(
                LimitViolation(arm.joint_names[k], quantity, float(t[i]), value, limit, unit)
            )
    return tuple(sorted(found, key=lambda v: v.time))
