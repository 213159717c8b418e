"""The safe stop: the actuated joints braked to rest in joint space, the passive link left to swing.

Once tracking is given up (:mod:`~passive_arm.controllers.safety`), nothing may divide by the
link-3 base Jacobian any more: near an arm singularity (q2 -> 0 on the RRR arm) its inverse is
what turned the hold mode's braking into 10^7 N m. The brake therefore asks for joint
accelerations, never base accelerations: each actuated joint i is decelerated by

    qdd_i = -sat(qd_i / time_constant, deceleration_i),

a first-order decay of its speed with the deceleration bounded, and the torques that give these
accelerations with the passive joint torque-free come from the joint-space dynamics M(q) qdd +
h(q, qd) = (tau, 0): qdd_3 from the passive row, tau from the actuated rows (docs/derivations.md,
D2 written for joint accelerations instead of the base's; D16). M is Pinocchio's CRBA, positive
definite at every configuration, so m33 > 0 and nothing is ever singular. The stop distance of
each joint is :func:`stop_distance` (D16); the torques are scaled down together, the direction of
the deceleration kept, where the actuators' limits would not give them.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from passive_arm.exceptions import InvalidSafetyLimitError
from passive_arm.model import Arm

BRAKE_EFFORT_SHARE = 0.5
"""Default deceleration of each actuated joint: the one that this share of its effort limit gives
on the largest effective inertia it has over the arm's configurations (the rest of the effort is
left for the Coriolis, centrifugal and gravity torques the brake also cancels)."""
BRAKE_TIME_CONSTANT = 0.25
"""Default time constant [s] of the brake's speed decay. Measured (``benchmarks/safety.py
--brake``, a law failing at mid-plan on the exact plant): where gravity makes the passive link a
pendulum (the Panda's, 7.3 rad/s) the swing it is left with falls as 1 / sqrt(1 + (omega T)^2),
+-0.19 rad/s at T = 0.05 s, +-0.10 at 0.25 s, +-0.03 at 1 s, while the stop distance grows as T;
on the horizontal RRR arm the passive rate left (0.28 to 0.40 rad/s) hardly depends on T."""
REST_SPEED = 0.01
"""Default speed [rad/s or m/s] under which an actuated joint counts as at rest (above the
steady speed a 1 % model error leaves under the brake while the passive link swings)."""


def stop_distance(speed: float, deceleration: float, time_constant: float) -> float:
    """Distance [rad or m] a joint moving at ``speed`` travels under the brake qdd = -sat(qd / T,
    a) until it is at rest (docs/derivations.md, D16):

        d = |v| T                      for |v| <= a T,
        d = v^2 / (2 a) + a T^2 / 2    otherwise.

    Sampled with a zero-order hold of period h < T the decay travels less, |v| (T - h/2).
    """
    v = abs(speed)
    if v <= deceleration * time_constant:
        return v * time_constant
    return v * v / (2.0 * deceleration) + 0.5 * deceleration * time_constant * time_constant


@dataclass(frozen=True)
class Brake:
    """How the safe stop brakes the actuated joints: ``deceleration`` (2,) the bound on each
    joint's deceleration [rad/s^2 or m/s^2], ``time_constant`` [s] of the speed's decay below
    it, ``rest_speed`` [rad/s or m/s] under which a joint counts as at rest. Each must be a
    positive finite number (:class:`~passive_arm.exceptions.InvalidSafetyLimitError`);
    :meth:`for_arm` gives the defaults."""

    deceleration: tuple[float, float]
    time_constant: float = BRAKE_TIME_CONSTANT
    rest_speed: float = REST_SPEED

    def __post_init__(self) -> None:
        deceleration = _positive_pair("brake deceleration", self.deceleration)
        object.__setattr__(self, "deceleration", deceleration)
        for name in ("time_constant", "rest_speed"):
            object.__setattr__(self, name, positive_limit(f"brake {name}", getattr(self, name)))

    @classmethod
    def for_arm(
        cls,
        arm: Arm,
        torque_limits: Sequence[float | None],
        speed_limits: Sequence[float | None] = (None, None),
        time_constant: float = BRAKE_TIME_CONSTANT,
        rest_speed: float = REST_SPEED,
    ) -> Brake:
        """The default brake of ``arm`` under actuator limits ``torque_limits`` (2,) [N m or N]:
        each joint's deceleration is :data:`BRAKE_EFFORT_SHARE` of its limit over its largest
        effective inertia (:func:`largest_inertias`); for a joint without a torque limit, its
        speed limit (``speed_limits`` (2,) [rad/s or m/s]) over the time constant, a bound the
        speed's decay never reaches within that limit. Refused where a joint has neither."""
        inertias = largest_inertias(arm)
        deceleration = []
        for k in range(2):
            torque, speed = torque_limits[k], speed_limits[k]
            if torque is not None and math.isfinite(torque):
                deceleration.append(BRAKE_EFFORT_SHARE * torque / inertias[k])
            elif speed is not None and math.isfinite(speed):
                deceleration.append(speed / time_constant)
            else:
                raise InvalidSafetyLimitError(
                    f"torque limit of '{arm.joint_names[k]}'",
                    torque,
                    "a positive finite number (or a speed limit) to derive the brake's "
                    "deceleration from; give Brake(deceleration=(a1, a2)) [rad/s^2 or m/s^2] for "
                    "an arm whose URDF has neither effort nor velocity limits",
                )
        return cls((deceleration[0], deceleration[1]), time_constant, rest_speed)


def largest_inertias(arm: Arm, samples: int = 24) -> tuple[float, float]:
    """The largest effective inertia of each actuated joint with the passive joint free, the
    diagonal of M_aa - M_a3 M_3a / m33 [kg m^2 or kg], over a grid of (q2, q3) (M does not depend
    on q1; prismatic strokes are sampled within their limits, or +-1 m without)."""
    model, data = arm.model, arm.model.createData()
    grids = [_grid(arm, k, samples) for k in (1, 2)]
    largest = [0.0, 0.0]
    for q2 in grids[0]:
        for q3 in grids[1]:
            M = pin.crba(model, data, arm.configuration_of(0.0, float(q2), float(q3)))
            m13, m23, m33 = float(M[0, 2]), float(M[1, 2]), float(M[2, 2])
            largest[0] = max(largest[0], float(M[0, 0]) - m13 * m13 / m33)
            largest[1] = max(largest[1], float(M[1, 1]) - m23 * m23 / m33)
    return largest[0], largest[1]


def _grid(arm: Arm, k: int, samples: int) -> np.ndarray:
    if arm.joint_types[k] == "R":
        return np.linspace(-math.pi, math.pi, samples, endpoint=False)
    low, high = float(arm.lower_limits[k]), float(arm.upper_limits[k])
    if not (math.isfinite(low) and math.isfinite(high)):
        low, high = -1.0, 1.0
    return np.linspace(low, high, samples)


def positive_limit(name: str, value: object) -> float:
    """``value`` as a float, refused unless it is a positive finite number."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InvalidSafetyLimitError(name, value)
    number = float(value)
    if not (math.isfinite(number) and number > 0.0):
        raise InvalidSafetyLimitError(name, value)
    return number


def _positive_pair(name: str, value: object) -> tuple[float, float]:
    if not (isinstance(value, (tuple, list, np.ndarray)) and len(value) == 2):
        raise InvalidSafetyLimitError(name, value, "two positive finite numbers, one per joint")
    first, second = value[0], value[1]
    return positive_limit(f"{name} of joint 1", first), positive_limit(f"{name} of joint 2", second)


class SafeStop:
    """The brake as a law: actuated torques (2,) [N m or N] for a measured state, through
    Pinocchio's CRBA and RNEA on the controller's model ``arm`` (module docstring), within
    ``torque_limits`` (2,) [N m or N] by a common scale of the decelerations; ``rate_limits``
    (2,) [N m/s or N/s] enter the predicted stop distances (None: no limit)."""

    def __init__(
        self,
        arm: Arm,
        brake: Brake,
        torque_limits: Sequence[float | None],
        rate_limits: Sequence[float | None] = (None, None),
    ) -> None:
        self.arm, self.brake = arm, brake
        self._data = arm.model.createData()
        self._limits = tuple(math.inf if v is None else float(v) for v in torque_limits)
        self._rates = tuple(math.inf if v is None else float(v) for v in rate_limits)

    def accelerations(self, qd1: float, qd2: float) -> tuple[float, float]:
        """The brake's actuated joint accelerations [rad/s^2 or m/s^2]: -sat(qd / T, a)."""
        (a1, a2), T = self.brake.deceleration, self.brake.time_constant
        return -min(max(qd1 / T, -a1), a1), -min(max(qd2 / T, -a2), a2)

    def torques(self, q: Sequence[float], qd: Sequence[float]) -> tuple[float, float]:
        """The actuated torques that brake the arm at (q, qd) (3 each) with tau3 = 0."""
        return self._brake(self._reduced(q, qd), qd)

    def _reduced(self, q: Sequence[float], qd: Sequence[float]) -> tuple[float, ...]:
        """The actuated rows with the passive joint torque-free, tau = A qdd_a + b (D16): the
        Schur complement (a11, a12, a22) of m33 in M and b = h_a - M_a3 h3 / m33."""
        model, data = self.arm.model, self._data
        config = self.arm.configuration_of(q[0], q[1], q[2])
        M = pin.crba(model, data, config)
        (m11, m12, m13), (_, m22, m23), (_, _, m33) = M.tolist()
        h1, h2, h3 = pin.nonLinearEffects(model, data, config, np.array(qd, dtype=float)).tolist()
        return (
            m11 - m13 * m13 / m33, m12 - m13 * m23 / m33, m22 - m23 * m23 / m33,
            h1 - m13 * h3 / m33, h2 - m23 * h3 / m33,
        )  # fmt: skip

    def _brake(self, reduced: tuple[float, ...], qd: Sequence[float]) -> tuple[float, float]:
        a11, a12, a22, b1, b2 = reduced
        qdd1, qdd2 = self.accelerations(qd[0], qd[1])
        c1, c2 = a11 * qdd1 + a12 * qdd2, a12 * qdd1 + a22 * qdd2
        scale = min(_room(c1, b1, self._limits[0]), _room(c2, b2, self._limits[1]))
        return scale * c1 + b1, scale * c2 + b2

    def distances(
        self, q: Sequence[float], qd: Sequence[float], last: tuple[float, float] | None
    ) -> tuple[float, float]:
        """Each actuated joint's predicted stop distance [rad or m] from (q, qd) (3 each) when
        the last command was ``last`` (2,) (None: the brake acts at once), D16: first the ramp,
        each torque moving from the last command to the brake's at its rate limit while
        qdd_a = A^-1 (tau - b) (A, b frozen at the start), integrated exactly piece by piece;
        then :func:`stop_distance` from the speed the ramp leaves."""
        reduced = self._reduced(q, qd)
        (a1, a2), T = self.brake.deceleration, self.brake.time_constant
        x, v = [0.0, 0.0], [qd[0], qd[1]]
        if last is not None:
            ramp = _Ramp(last, self._brake(reduced, qd), self._rates)
            for t0, t1 in itertools.pairwise(ramp.breakpoints):
                start = _accelerations(reduced, ramp.torques(t0))
                end = _accelerations(reduced, ramp.torques(t1))
                dt = t1 - t0
                for k in range(2):
                    x[k] += v[k] * dt + (2.0 * start[k] + end[k]) * dt * dt / 6.0
                    v[k] += 0.5 * (start[k] + end[k]) * dt
        return (
            abs(x[0] + math.copysign(stop_distance(v[0], a1, T), v[0])),
            abs(x[1] + math.copysign(stop_distance(v[1], a2, T), v[1])),
        )


class _Ramp:
    """Torques moving from ``last`` to ``target`` (2 each) at ``rates`` [N m/s or N/s]: each
    linear in time until it arrives, so the ramp is piecewise linear between its breakpoints."""

    def __init__(
        self, last: Sequence[float], target: Sequence[float], rates: Sequence[float]
    ) -> None:
        self.last, self.target = last, target
        self.times = [abs(target[k] - last[k]) / rates[k] for k in range(2)]
        self.breakpoints = sorted({0.0, *self.times})

    def torques(self, t: float) -> list[float]:
        """The two torques at time t [s] into the ramp."""
        out = []
        for k in range(2):
            share = min(1.0, t / self.times[k]) if self.times[k] else 1.0
            out.append(self.last[k] + share * (self.target[k] - self.last[k]))
        return out


def _accelerations(reduced: tuple[float, ...], tau: Sequence[float]) -> tuple[float, float]:
    """qdd_a = A^-1 (tau - b) for the reduced actuated dynamics (A positive definite)."""
    a11, a12, a22, b1, b2 = reduced
    r1, r2 = tau[0] - b1, tau[1] - b2
    det = a11 * a22 - a12 * a12
    return (a22 * r1 - a12 * r2) / det, (a11 * r2 - a12 * r1) / det


def _room(c: float, b: float, limit: float) -> float:
    """The largest s in [0, 1] with |s c + b| <= limit (1 where b alone exceeds the limit: that
    joint is clipped, the other keeps its deceleration)."""
    if abs(c + b) <= limit or abs(b) >= limit:
        return 1.0
    return max(0.0, (math.copysign(limit, c) - b) / c)
