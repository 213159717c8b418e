"""The safety layer's limits, and the monitor that checks them once per control period.

:class:`SafetyLimits` is what a run must never exceed: the actuators' torques and torque rates,
the actuated joints' positions (with a braking margin) and speeds, the passive joint's speed, and
a margin from the actuated pair's kinematic singularity. :meth:`SafetyLimits.for_arm` reads them
from the arm's URDF (``effort``, ``velocity``, ``lower``/``upper``) and sets the rest from
measured defaults. :class:`SafetyMonitor` checks, each period and on plain floats, the state a
controller acts on and the torques it returns: a violation is a :class:`Violation` (its cause,
joint, value and limit), on which the controller gives up tracking and the arm is brought to rest
(:mod:`~passive_arm.controllers.safe_stop`). A position is checked where the arm would stop:
q + sign(qd) (d(qd) + |qd| h), d the brake's stop distance (docs/derivations.md, D16), must stay
``position_margin`` inside the limits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from passive_arm.controllers.safe_stop import Brake, positive_limit
from passive_arm.events import EventKind
from passive_arm.exceptions import InvalidSafetyLimitError
from passive_arm.model import Arm

Limit = float | None
"""A bound on a magnitude: a positive finite number, or None where there is none."""

RISE_TIME = 0.002
"""Default torque-rate limit: each actuator's effort limit per this time [s] (full scale in 20 ms).
Measured (``benchmarks/safety.py``): the paper's plan needs 1.7 effort limits per second on the
RRR arm, the robust controller's re-plans 5.0 and its noisy runs 6.8; the flat law 1.4."""
CONDITIONING = 0.1
"""Default margin from the actuated pair's singularity: the smallest |det J| / (|J_1| |J_2|)
(:data:`passive_arm.kinematics.CONDITIONING_THRESHOLD`'s measure) tracking may reach. The
paper's and the optimized plans keep 0.47 and more, the successful runs 0.46 (measured); the hold
mode's run into q2 -> 0 gave 8e3 N m at 0.07."""
POSITION_MARGIN = {"R": 0.05, "P": 0.02}
"""Default braking margin [rad for a revolute joint, m for a prismatic one]: the stop must end at
least this far inside the joint's limits."""


class Violation(NamedTuple):
    """A limit met at one control period: its ``kind`` (an :class:`EventKind`), the ``joint``
    ("" where none), the ``value`` found and the ``limit`` it met [``unit``] (NaN for a value
    that is not finite), ``what`` was checked and a ``note`` on the limit."""

    kind: EventKind
    joint: str
    value: float
    limit: float
    unit: str
    what: str
    note: str = ""

    def sentence(self) -> str:
        """The violation for an event's detail."""
        where = f" of '{self.joint}'" if self.joint else ""
        if not math.isfinite(self.limit):
            return f"{self.what}{where} is not finite"
        side = "below" if self.kind == EventKind.ARM_SINGULARITY else "beyond"
        unit = f" {self.unit}" if self.unit else ""
        return (
            f"{self.what}{where} is {self.value:.4g}{unit}, {side} its limit "
            f"{self.limit:.4g}{unit}{self.note}"
        )


@dataclass(frozen=True)
class SafetyLimits:
    """What the safety layer never lets a run exceed (a bound of None is not checked).

    ``torque`` (2,) [N m or N] and ``torque_rate`` (2,) [N m/s or N/s] of the actuated joints'
    commands; ``speed`` (2,) [rad/s or m/s] of the actuated joints and ``passive_speed`` [rad/s]
    of the passive joint; ``lower`` and ``upper`` (2,) [rad or m], the actuated joints' position
    limits, with ``position_margin`` (2,) [rad or m] left inside them at the end of a stop;
    ``conditioning``, the smallest |det J| / (|J_1| |J_2|) of the actuated Jacobian, in (0, 1).
    Bounds must be positive finite numbers, margins finite and >= 0, lower < upper
    (:class:`~passive_arm.exceptions.InvalidSafetyLimitError`). :meth:`for_arm` reads the URDF's.
    """

    torque: tuple[Limit, Limit]
    torque_rate: tuple[Limit, Limit] = (None, None)
    speed: tuple[Limit, Limit] = (None, None)
    passive_speed: Limit = None
    lower: tuple[Limit, Limit] = (None, None)
    upper: tuple[Limit, Limit] = (None, None)
    position_margin: tuple[float, float] = (0.0, 0.0)
    conditioning: Limit = CONDITIONING
    _floats: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("torque", "torque_rate", "speed"):
            object.__setattr__(self, name, _bounds(name, getattr(self, name)))
        object.__setattr__(self, "passive_speed", _bound("passive_speed", self.passive_speed))
        lower, upper = _positions(self.lower, self.upper)
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)
        object.__setattr__(self, "position_margin", _margins(self.position_margin))
        for k in range(2):
            low, high, margin = self.lower[k], self.upper[k], self.position_margin[k]
            if low is not None and high is not None and not low + 2.0 * margin < high:
                raise InvalidSafetyLimitError(
                    f"lower of joint {k + 1}", low,
                    f"smaller than its upper limit {high:g} by more than twice the braking margin "
                    f"{margin:g} (the stop must end inside both)",
                )  # fmt: skip
        if self.conditioning is not None:
            value = positive_limit("conditioning", self.conditioning)
            if value >= 1.0:
                raise InvalidSafetyLimitError(
                    "conditioning", value, "a number in (0, 1) (1 is a square Jacobian's best)"
                )
            object.__setattr__(self, "conditioning", value)
        object.__setattr__(self, "_floats", self._as_floats())

    @classmethod
    def for_arm(cls, arm: Arm, **overrides: object) -> SafetyLimits:
        """The limits of ``arm``'s URDF: ``effort`` as torque limits, ``velocity`` as speed
        limits (the passive joint's as ``passive_speed``), ``lower``/``upper`` as position limits
        (none for a continuous joint); the torque-rate limit the effort per :data:`RISE_TIME`,
        the margins :data:`POSITION_MARGIN` and :data:`CONDITIONING`. ``overrides`` replace any
        of these by name."""
        effort = [urdf_bound(v) for v in arm.effort_limits[:2].tolist()]
        speeds = [urdf_bound(v) for v in arm.velocity_limits.tolist()]
        rates = [None if e is None else e / RISE_TIME for e in effort]
        lower = [None if math.isinf(v) else v for v in arm.lower_limits[:2].tolist()]
        upper = [None if math.isinf(v) else v for v in arm.upper_limits[:2].tolist()]
        values: dict[str, object] = {
            "torque": (effort[0], effort[1]),
            "torque_rate": (rates[0], rates[1]),
            "speed": (speeds[0], speeds[1]),
            "passive_speed": speeds[2],
            "lower": (lower[0], lower[1]),
            "upper": (upper[0], upper[1]),
            "position_margin": tuple(POSITION_MARGIN[kind] for kind in arm.joint_types[:2]),
            "conditioning": CONDITIONING,
        }
        unknown = sorted(set(overrides) - set(values))
        if unknown:
            raise InvalidSafetyLimitError(
                unknown[0], overrides[unknown[0]], f"one of the limits {', '.join(values)}"
            )
        return cls(**{**values, **overrides})  # type: ignore[arg-type]

    def _as_floats(self) -> tuple[float, ...]:
        """The bounds as floats for the checks, +inf (-inf for lower limits) where None."""

        def up(value: Limit) -> float:
            return math.inf if value is None else value

        lower = [-math.inf if v is None else v for v in self.lower]
        return (
            *map(up, self.torque), *map(up, self.torque_rate), *map(up, self.speed),
            up(self.passive_speed), lower[0] + self.position_margin[0],
            up(self.upper[0]) - self.position_margin[0], lower[1] + self.position_margin[1],
            up(self.upper[1]) - self.position_margin[1], self.conditioning or 0.0,
        )  # fmt: skip


def urdf_bound(value: float) -> Limit:
    """A URDF effort or velocity as a bound: None where the file gives none (0, inf, or the
    largest double Pinocchio stores for a missing one)."""
    return value if math.isfinite(value) and 0.0 < value < 1e300 else None


def _bound(name: str, value: object) -> Limit:
    return None if value is None else positive_limit(name, value)


def _bounds(name: str, value: object) -> tuple[Limit, Limit]:
    if not (isinstance(value, (tuple, list, np.ndarray)) and len(value) == 2):
        raise InvalidSafetyLimitError(
            name, value, "two positive finite numbers (or None), one per actuated joint"
        )
    return _bound(f"{name} of joint 1", value[0]), _bound(f"{name} of joint 2", value[1])


def _positions(lower: object, upper: object) -> tuple[tuple[Limit, Limit], tuple[Limit, Limit]]:
    """The position limits checked: finite numbers or None, lower < upper."""
    out: list[list[Limit]] = []
    for name, values in (("lower", lower), ("upper", upper)):
        if not (isinstance(values, (tuple, list, np.ndarray)) and len(values) == 2):
            raise InvalidSafetyLimitError(
                name, values, "two finite positions (or None) [rad or m], one per actuated joint"
            )
        row: list[Limit] = []
        for k, v in enumerate(values):
            finite = isinstance(v, (int, float, np.number)) and math.isfinite(float(v))
            if v is not None and (isinstance(v, bool) or not finite):
                raise InvalidSafetyLimitError(
                    f"{name} of joint {k + 1}", v, "a finite position [rad or m], or None"
                )
            row.append(None if v is None else float(v))
        out.append(row)
    return (out[0][0], out[0][1]), (out[1][0], out[1][1])


def _margins(value: object) -> tuple[float, float]:
    if not (isinstance(value, (tuple, list, np.ndarray)) and len(value) == 2):
        raise InvalidSafetyLimitError(
            "position_margin", value, "two finite numbers >= 0 [rad or m], one per joint"
        )
    margins = []
    for k, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.number)):
            raise InvalidSafetyLimitError(f"position_margin of joint {k + 1}", v, "a number >= 0")
        if not (math.isfinite(float(v)) and float(v) >= 0.0):
            raise InvalidSafetyLimitError(
                f"position_margin of joint {k + 1}", v, "a finite number >= 0 [rad or m]"
            )
        margins.append(float(v))
    return margins[0], margins[1]


class SafetyMonitor:
    """The limits checked once per control period, on plain floats, for ``arm`` stepped every
    ``period`` [s] with the safe stop's ``brake`` (whose stop distances the position check
    predicts): :meth:`state` for a measured state, :meth:`command` for a controller's torques,
    :meth:`limit` to bring any torques within the limits."""

    def __init__(self, arm: Arm, limits: SafetyLimits, brake: Brake, period: float) -> None:
        self.arm, self.limits, self.brake, self.period = arm, limits, brake, period
        bounds = limits._floats
        self._torque1, self._torque2, rate1, rate2, self._speed1, self._speed2 = bounds[:6]
        self._passive_speed, low1, high1, low2, high2, self._conditioning = bounds[6:]
        self._step1, self._step2 = rate1 * period, rate2 * period
        self._low1, self._high1, self._low2, self._high2 = low1, high1, low2, high2
        T = brake.time_constant
        self._reach1, self._reach2 = (
            (a, T, a * T, 0.5 * a * T * T, period) for a in brake.deceleration
        )
        self._pair = PairConditioning(arm)
        self._units = [("rad" if kind == "R" else "m") for kind in arm.joint_types]
        self._last: tuple[float, float] | None = None

    def reset(self) -> None:
        """Forget the last command: the rate limit acts between the commands of one run."""
        self._last = None

    @property
    def last(self) -> tuple[float, float] | None:
        """The last command within the limits [N m or N] (None before the first)."""
        return self._last

    def state(self, q: Sequence[float], qd: Sequence[float]) -> Violation | None:
        """The first limit the measured state (q, qd) (3 each) meets, None if it meets none."""
        q1, q2, q3 = q
        v1, v2, v3 = qd
        within = (
            math.isfinite(q1 + q2 + q3 + v1 + v2 + v3)
            and abs(v1) <= self._speed1
            and abs(v2) <= self._speed2
            and abs(v3) <= self._passive_speed
            and self._low1 <= self._stop_end(q1, v1, self._reach1) <= self._high1
            and self._low2 <= self._stop_end(q2, v2, self._reach2) <= self._high2
            and self._pair(q2) >= self._conditioning
        )
        return None if within else self._state_violation(q, qd)

    @staticmethod
    def _stop_end(q: float, v: float, reach: tuple[float, float, float, float, float]) -> float:
        """Where the brake would stop the joint: q + sign(v) (d(v) + |v| h), d of
        :func:`~passive_arm.controllers.safe_stop.stop_distance` (D16) written out."""
        a, T, knee, tail, h = reach
        s = abs(v)
        d = (s * T if s <= knee else s * s / (2.0 * a) + tail) + s * h
        return q + d if v >= 0.0 else q - d

    def _state_violation(self, q: Sequence[float], qd: Sequence[float]) -> Violation | None:
        """Which limit the state meets, as :meth:`state` found it does (the checks in its
        order)."""
        if not math.isfinite(sum(q) + sum(qd)):
            return Violation(
                EventKind.NON_FINITE_STATE, "", math.nan, math.nan, "", "the measured state"
            )
        for k, limit in ((0, self._speed1), (1, self._speed2)):
            if abs(qd[k]) > limit:
                return self._joint(EventKind.SPEED_LIMIT, k, abs(qd[k]), limit, "/s", "the speed")
        if abs(qd[2]) > self._passive_speed:
            return self._joint(
                EventKind.PASSIVE_SPEED_LIMIT, 2, abs(qd[2]), self._passive_speed, "/s",
                "the speed",
            )  # fmt: skip
        bounds = ((self._low1, self._high1, self._reach1), (self._low2, self._high2, self._reach2))
        for k, (low, high, reach) in enumerate(bounds):
            end = self._stop_end(q[k], qd[k], reach)
            if not low <= end <= high:
                margin, unit = self.limits.position_margin[k], self._units[k]
                found = self._joint(
                    EventKind.POSITION_LIMIT, k, end, high if end > high else low, "",
                    "the position where the brake would stop it",
                )  # fmt: skip
                side = "upper" if end > high else "lower"
                return found._replace(
                    note=f" ({side} limit less the braking margin {margin:g} {unit})"
                )
        conditioning = self._pair(q[1])
        if conditioning < self._conditioning:
            return Violation(
                EventKind.ARM_SINGULARITY, "", conditioning, self._conditioning, "",
                "the actuated Jacobian's conditioning |det J| / (|J_1| |J_2|)",
            )  # fmt: skip
        return None

    def command(self, tau1: float, tau2: float) -> Violation | None:
        """The first limit the commanded torques [N m or N] meet (finite, within the torque
        limits, within one period's rate limit of the last command), None if they meet none;
        then they are the last command."""
        last = self._last
        within = (
            math.isfinite(tau1 + tau2)
            and abs(tau1) <= self._torque1
            and abs(tau2) <= self._torque2
            and (
                last is None
                or (abs(tau1 - last[0]) <= self._step1 and abs(tau2 - last[1]) <= self._step2)
            )
        )
        if within:
            self._last = (tau1, tau2)
            return None
        return self._command_violation(tau1, tau2)

    def _command_violation(self, tau1: float, tau2: float) -> Violation:
        """Which limit the torques meet, as :meth:`command` found they do."""
        if not math.isfinite(tau1 + tau2):
            return Violation(
                EventKind.NON_FINITE_TORQUE, "", math.nan, math.nan, "", "the commanded torque"
            )
        for k, tau, limit in ((0, tau1, self._torque1), (1, tau2, self._torque2)):
            if abs(tau) > limit:
                return self._torque(EventKind.TORQUE_LIMIT, k, abs(tau), limit)
        last, period = self._last or (tau1, tau2), self.period  # within limits: the rate it is
        k = 0 if abs(tau1 - last[0]) > self._step1 else 1
        change, step = abs((tau1, tau2)[k] - last[k]), (self._step1, self._step2)[k]
        return self._torque(EventKind.TORQUE_RATE_LIMIT, k, change / period, step / period, "/s")

    def limit(self, tau1: float, tau2: float) -> tuple[float, float, Violation | None]:
        """Torques that keep every limit, and the first limit the given ones met: a non-finite
        torque becomes zero, then each is clipped to its torque limit and moved at most one
        period's rate limit from the last command."""
        found = self.command(tau1, tau2)
        if found is None:
            return tau1, tau2, None
        out = [t if math.isfinite(t) else 0.0 for t in (tau1, tau2)]
        limits, steps = (self._torque1, self._torque2), (self._step1, self._step2)
        for k in range(2):
            out[k] = min(max(out[k], -limits[k]), limits[k])
            if self._last is not None:
                last = self._last[k]
                out[k] = min(max(out[k], last - steps[k]), last + steps[k])
        self._last = (out[0], out[1])
        return out[0], out[1], found

    def _joint(
        self, kind: EventKind, k: int, value: float, limit: float, per: str, what: str
    ) -> Violation:
        unit = self._units[k] + per
        return Violation(kind, self.arm.joint_names[k], value, limit, unit, what)

    def _torque(
        self, kind: EventKind, k: int, value: float, limit: float, per: str = ""
    ) -> Violation:
        unit = ("N m" if self.arm.joint_types[k] == "R" else "N") + per
        what = "the commanded torque" if not per else "the commanded torque's rate"
        return Violation(kind, self.arm.joint_names[k], value, limit, unit, what)


class PairConditioning:
    """|det J| / (|J_1| |J_2|) of the actuated pair's base Jacobian as a function of q2 alone
    (joint 1 moves both columns alike), on floats: the base at (0, q2) by the product of
    exponentials of :func:`passive_arm.kinematics.base_frame`, and its two columns there."""

    def __init__(self, arm: Arm) -> None:
        t1, t2, _ = arm.twists
        self._v1 = (float(t1.v[0]), float(t1.v[1]), float(t1.omega))
        self._v2 = (float(t2.v[0]), float(t2.v[1]), float(t2.omega))
        self._p0 = (float(arm.base_position_zero[0]), float(arm.base_position_zero[1]))

    def __call__(self, q2: float) -> float:
        (v1x, v1y, w1), (v2x, v2y, w2), (x, y) = self._v1, self._v2, self._p0
        if w2:
            c, s = math.cos(w2 * q2), math.sin(w2 * q2)
            cx, cy = -v2y / w2, v2x / w2
            x, y = cx + c * (x - cx) - s * (y - cy), cy + s * (x - cx) + c * (y - cy)
        else:
            x, y = x + q2 * v2x, y + q2 * v2y
        j11, j21 = v1x - w1 * y, v1y + w1 * x
        j12, j22 = v2x - w2 * y, v2y + w2 * x
        norms = math.hypot(j11, j21) * math.hypot(j12, j22)
        return abs(j11 * j22 - j12 * j21) / norms if norms > 0.0 else 0.0
