"""What a controller acts on: the measured joints, filtered and predicted past the latency.

A real arm's loop measures positions (an encoder per joint, quantized) and its torques reach the
motors L whole periods after they were computed. :class:`Sensing` is the front end between the
measurements and any controller kind: it owns the queue of the torques sent and gives the
controller the state its torque will act from (docs/derivations.md, D13):

* ``measurements="positions"``: a :class:`~passive_arm.controllers.observer.JointObserver`
  estimates (q, qd) from the positions and the torques that reached the motors;
* ``latency=L``: :class:`LatencyPredictor` carries the state L periods ahead, under the L
  torques already sent, with the model;
* ``measurements="state"`` with ``velocity_noise=sigma``: the same observer also fed the measured
  velocities, each measurement weighed by its noise (:func:`~.observer.fusion_gains`);
* ``measurements="state"`` with ``latency=0`` and no ``velocity_noise`` passes the measurement
  through untouched.

A loop with it reads ``sensing.reset(q0, qd0)`` once, then every period
``q, qd = sensing.estimate(q_meas[, qd_meas])``, ``tau = controller.update(t + sensing.lead, q,
qd)``, ``sensing.sent(tau)``.
"""

from __future__ import annotations

import math
import numbers
from collections import deque
from collections.abc import Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from passive_arm._numbers import arm_of
from passive_arm.controllers.inputs import measured_joints
from passive_arm.controllers.observer import (
    DEFAULT_BANDWIDTH,
    JointObserver,
    Joints,
    ModelStep,
    fusion_gains,
    observer_gains,
)
from passive_arm.exceptions import (
    ControllerStateError,
    InvalidControllerSettingError,
    InvalidLatencyError,
    InvalidShapeError,
    InvalidTimeStepError,
    MeasurementModeError,
    NonFiniteInputError,
    UnknownChoiceError,
)

Measurements = Literal["state", "positions"]
MEASUREMENTS: tuple[str, ...] = ("state", "positions")
"""What the loop measures: the whole joint state, or the joint positions only."""


class LatencyPredictor:
    """The state at t_{k+L} from the estimate at t_k and the L torques sent since t_{k-L}.

    Integrating L periods anew every period costs 4 L ABA calls. Instead the prediction p of the
    last period is carried one period forward under the newest torque (one RK4 step) and
    corrected by the estimate's innovation (what the new estimate adds to the model's one-period
    prediction) through the free-motion transition over L periods (:func:`carried`). On the
    exact model the innovation is zero and p is the plant's state L periods ahead (to rounding).

    Elsewhere the free-motion transition is not the model's, and what it misses of each
    innovation would be carried on without decay (measured: 0.03 rad after 10 s at L = 20 under a
    10 % mass error). So every L periods the prediction made L periods ago for now is checked
    against the estimate now: their difference, less the innovations of those L periods carried
    to now, is that prediction's own error, which is carried L periods on and removed.
    """

    def __init__(self, step: ModelStep, latency: int) -> None:
        self.step, self.latency = step, latency
        self.lead = latency * step.period
        self.p: Joints = [0.0] * 6
        self._innovations: deque[tuple[Joints, Joints | None]] = deque(maxlen=latency)
        self._past: Joints = self.p
        self._count = 0

    def restart(self, x: Joints, torques: Sequence[Joints], disturbance: Joints | None) -> Joints:
        """p = x integrated under ``torques`` (the L in flight, oldest first): 4 L ABA calls."""
        p = x
        for tau in torques:
            p = self.step(p, tau, disturbance)
        self.p, self._past, self._count = p, p, 0
        self._innovations.clear()
        return p

    def advance(
        self, tau: Joints, disturbance: Joints | None, dx: Joints, dd: Joints | None, x: Joints
    ) -> Joints:
        """p one period on under the newest torque ``tau`` (2) and the disturbance the estimate
        held over the period, corrected by the innovations dx (6) and dd (3 or None) of the new
        estimate x (6)."""
        step = carried(dx, dd, self.lead)
        p = [a + b for a, b in zip(self.step(self.p, tau, disturbance), step, strict=True)]
        self._innovations.append((dx, dd))
        self._count += 1
        if self._count % self.latency == 0:
            h = self.step.period
            gap = [b - a for a, b in zip(x, self._past, strict=True)]  # past - x
            for age, (dx_i, dd_i) in enumerate(reversed(self._innovations)):
                gap = [g + c for g, c in zip(gap, carried(dx_i, dd_i, age * h), strict=True)]
            p = [a - b for a, b in zip(p, carried(gap, None, self.lead), strict=True)]
            self._past = p
        self.p = p
        return p


def carried(dx: Joints, dd: Joints | None, span: float) -> Joints:
    """A change dx of (q, qd) (6) and dd of the acceleration disturbance (3) carried over
    ``span`` [s] of free motion: dq + span dv + span^2 / 2 dd, dv + span dd."""
    out = list(dx)
    for j in range(3):
        out[j] += span * dx[3 + j]
        if dd is not None:
            out[j] += 0.5 * span * span * dd[j]
            out[3 + j] += span * dd[j]
    return out


class Sensing:
    """The front end between a loop's measurements and a controller (module docstring).

    ``arm`` is the controller's model (its nominal arm: the observer and the predictor integrate
    its joint dynamics with its URDF friction), ``period`` [s] the control period,
    ``measurements`` "state" or "positions", ``latency`` L the whole periods between a torque's
    computation and its arrival at the motors (the motors receive zero for the first L periods),
    ``duration`` [s] the plan's (a latency at least that long is refused), ``bandwidth`` [rad/s]
    the observer's error poles, ``velocity_noise`` [rad/s or m/s] the standard deviation of the
    measured velocities (state measurements only; None: taken as exact, not filtered).
    """

    def __init__(
        self,
        arm: object,
        period: float,
        measurements: str = "state",
        latency: object = 0,
        *,
        duration: float | None = None,
        bandwidth: float = DEFAULT_BANDWIDTH,
        velocity_noise: object = None,
        kind: str = "sensing",
    ) -> None:
        self.arm = arm_of(arm)
        if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0):
            raise InvalidTimeStepError("control period", period)
        if measurements not in MEASUREMENTS:
            raise UnknownChoiceError("measurement mode", measurements, MEASUREMENTS)
        self.period, self.measurements = float(period), measurements
        self.latency = _latency(latency, self.period, duration)
        self.lead = self.latency * self.period
        """How far ahead [s] the state given to the controller is: call its update at t + lead."""
        self.velocity_noise = _velocity_noise(velocity_noise, measurements, kind)
        fused = self.velocity_noise is not None
        self.passthrough = measurements == "state" and self.latency == 0 and not fused
        step = ModelStep(self.arm, self.period)
        self._step = step
        self._observer: JointObserver | None = None
        if measurements == "positions":
            self._observer = JointObserver(step, observer_gains(bandwidth, self.period))
        elif fused:
            gains = fusion_gains(bandwidth, self.period, float(self.velocity_noise))  # type: ignore[arg-type]
            self._observer = JointObserver(step, gains)
        self._predictor = LatencyPredictor(step, self.latency) if self.latency else None
        self._queue: deque[Joints] = deque()
        self._applied: Joints | None = None  # the torque over the period now ending
        self._newest: Joints | None = None
        self._x: Joints | None = None
        self._awaiting: bool | None = None  # None: not reset; True: estimate due; False: sent

    def reset(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Start a run at the measured positions q (3) and velocities qd (3; for positions-only
        measurements the initial guess, at rest if None)."""
        if self.measurements == "state" and qd is None:
            raise MeasurementModeError("state")
        q_f, qd_f = measured_joints(q, [0.0, 0.0, 0.0] if qd is None else qd)
        if self._observer is not None:
            self._observer.reset(q_f, qd_f)
        self._x = [*q_f, *qd_f]
        self._queue = deque([[0.0, 0.0] for _ in range(self.latency)])
        self._applied = self._newest = None
        self._awaiting = True

    def estimate(self, q: ArrayLike, qd: ArrayLike | None = None) -> tuple[Joints, Joints]:
        """The joint positions and velocities (3 each) that the torque being computed acts from:
        the state L periods ahead, estimated from this period's measurement."""
        if self.passthrough:
            return q, qd  # type: ignore[return-value]  # the controller checks its input
        x_prev = self._x
        if self._awaiting is None or x_prev is None:
            raise ControllerStateError("call reset(q, qd) with the measured state before estimate")
        if not self._awaiting:
            raise ControllerStateError(
                "call sent(tau) with the torque the controller returned before the next estimate"
            )
        if (qd is None) != (self.measurements == "positions"):
            raise MeasurementModeError(self.measurements)
        self._awaiting = False
        applied = self._applied  # None at the first estimate: nothing was applied yet
        held = self._observer_disturbance()
        if self._observer is None:
            q_f, qd_f = measured_joints(q, qd)  # type: ignore[arg-type]  # qd given: checked
            x = [*q_f, *qd_f]
            dx = [] if applied is None else _minus(x, self._step(x_prev, applied))
            dd = None
        else:
            q_f, qd_f = measured_joints(q, [0.0, 0.0, 0.0] if qd is None else qd)
            if applied is not None:
                self._observer.predict(applied)
            dx, dd = self._observer.correct(q_f, None if qd is None else qd_f)
            x = self._observer.x
        self._x = x
        if self._predictor is None:
            return x[:3], x[3:]
        if applied is None or self._newest is None:
            p = self._predictor.restart(x, list(self._queue), self._observer_disturbance())
        else:
            p = self._predictor.advance(self._newest, held, dx, dd, x)
        return p[:3], p[3:]

    def sent(self, tau: ArrayLike) -> None:
        """The torques (2) [N m or N] the controller returned for the last estimate: they reach
        the motors ``latency`` periods from now."""
        if self.passthrough:
            return
        if self._awaiting is not False:
            raise ControllerStateError("call estimate with this period's measurement before sent")
        values = _torques(tau)
        self._newest = values
        if self.latency:
            self._queue.append(values)
            self._applied = self._queue.popleft()
        else:
            self._applied = values
        self._awaiting = True

    def use_model(self, arm: object, mass_scale: float = 1.0) -> None:
        """Predict with the controller's current model from the next period on: ``arm`` (for
        instance the nominal arm with an estimated K) with its masses times ``mass_scale`` (an
        estimated uniform scale, D8). Measured (docs/derivations.md, the observer entry): fed
        the robust controller's mass-scale estimate, the observer no longer lags a 25 % mass
        error, but where that estimate is wrong (K errors) the run fails sooner."""
        self._step.use(arm_of(arm), mass_scale)

    @property
    def disturbance(self) -> Joints:
        """The observer's acceleration disturbance (3) [rad/s^2 or m/s^2] (zeros without one)."""
        return list(self._observer_disturbance() or [0.0, 0.0, 0.0])

    def _observer_disturbance(self) -> Joints | None:
        return None if self._observer is None else self._observer.disturbance


VELOCITY_NOISE_RANGE = (1e-6, 1e3)
"""The measured velocities' noise [rad/s or m/s] the fusion takes: below, the velocities are as
good as exact (give None); above, they carry nothing (use measurements="positions"); outside
it the filter's Riccati equation loses its precision."""


def _velocity_noise(value: object, measurements: str, kind: str) -> float | None:
    """The measured velocities' noise [rad/s or m/s]: None, or a number within
    :data:`VELOCITY_NOISE_RANGE` with state measurements."""
    if value is None:
        return None
    if measurements != "state":
        raise InvalidControllerSettingError(
            kind, "velocity_noise", value,
            "None with measurements='positions' (no velocity is measured; the observer "
            "estimates them from the positions)",
        )  # fmt: skip
    real = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    low, high = VELOCITY_NOISE_RANGE
    if not (real and low <= float(value) <= high):  # type: ignore[arg-type]  # real: checked
        raise InvalidControllerSettingError(
            kind, "velocity_noise", value,
            f"a number from {low:g} to {high:g} [rad/s or m/s], the measured velocities' "
            "standard deviation, or None (taken as exact)",
        )  # fmt: skip
    return float(value)  # type: ignore[arg-type]


def _latency(value: object, period: float, duration: float | None) -> int:
    """L as an int if it is a whole number >= 0 (an integral float included) shorter than the
    plan, else :class:`InvalidLatencyError`."""
    number = value if isinstance(value, (int, float, np.integer, np.floating)) else math.nan
    if isinstance(value, bool) or not (math.isfinite(number) and float(number).is_integer()):
        raise InvalidLatencyError(value, period)
    if number < 0:
        raise InvalidLatencyError(value, period)
    if duration is not None and number * period >= duration * (1.0 - 1e-12):
        raise InvalidLatencyError(value, period, duration)
    return int(number)


def _minus(a: Joints, b: Joints) -> Joints:
    return [u - v for u, v in zip(a, b, strict=True)]


def _torques(tau: ArrayLike) -> Joints:
    """The two actuated torques as floats, refused unless they are two finite numbers."""
    try:
        values: Joints = np.asarray(tau, dtype=float).reshape(-1).tolist()
    except (TypeError, ValueError):
        raise InvalidShapeError("tau", tau, "(2,)", None, "the actuated torques") from None
    if len(values) != 2:
        raise InvalidShapeError("tau", tau, "(2,)", (len(values),), "the actuated torques")
    if not math.isfinite(values[0] + values[1]):
        raise NonFiniteInputError("the torques sent", values)
    return values
