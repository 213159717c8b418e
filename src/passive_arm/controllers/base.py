"""The controller interface: one object per run, stepped once per control period.

Whoever runs the loop, the simulator or a real arm's control loop, calls :meth:`Controller.reset`
once with the arm's measured state at t = 0, then :meth:`Controller.update` once per period with
the time and the measured joint positions and velocities; ``update`` returns the two actuated
torques and advances the controller's own state by one period. ``events`` and ``mode`` say what
the controller did.

:class:`Controller` is a template: ``reset`` and ``update`` check their input, switch to the hold
mode at the plan's end, keep the events and advance the controller's state; each kind writes
``_reset``, ``_track`` (which may give up, e.g. at the singularity), ``_hold`` and ``_advance``,
and names the ``channels`` it records. A kind that is ``vectorized`` also steps B runs at once
(``reset`` and ``update`` with (B, 3) arrays, :meth:`Controller._step_batch`); the batch driver
(:func:`passive_arm.simulation.simulate_batch`) steps the others run by run.

The pieces of control law the kinds share, the compensator step, the hold law and the
singularity guard, are written here once and serve plain floats (one run) and arrays (a batch).
"""

from __future__ import annotations

import copy
import math
import numbers
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.controllers.inputs import control_time, measured_batch, measured_joints
from passive_arm.controllers.safety_layer import safety_for
from passive_arm.controllers.sensing import Measurements, Sensing
from passive_arm.events import MODES, Event, EventKind, Mode
from passive_arm.exceptions import (
    ControlClockError,
    ControllerStateError,
    InvalidControllerSettingError,
    InvalidGuardError,
    InvalidTimeStepError,
    MeasurementModeError,
    PlanTooShortError,
    UnknownChoiceError,
)
from passive_arm.flat import Real, xi_rate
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

    def singularity(self, gamma: float, sign: float) -> str:
        """The event's sentence for gamma [m/s^2] found too close to zero or of the wrong sign."""
        if gamma * sign <= 0.0:
            how = "has the sign opposite to the plan's (it crossed the singularity gamma = 0)"
        else:
            how = f"is within {self.gamma_threshold:g} of the singularity gamma = 0"
        return f"gamma = {gamma:.3g} m/s^2 {how}: switched to hold"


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
    xi_next = xi + xi_rate(eta, thetad, alpha2) * h
    if method == "rk4":
        xi_next += 0.5 * alpha1 * h * h
    elif method != "euler":
        raise UnknownChoiceError("compensator integrator", method, ("rk4", "euler"))
    return xi_next, eta + alpha1 * h


_State = TypeVar("_State")

MIN_PLAN_PERIODS = 10
"""Fewest control periods a plan must last for any controller. With fewer, the held torques are a
coarse staircase of the plan's (see the TVLQR controller's discretization)."""

END_TOLERANCE = 1e-12
"""Time [s] before T at which a controller already holds (the last sample lands on T)."""

CLOCK_CALLS = 10
"""Updates over which the controller's clock averages the time between calls."""
CLOCK_TOLERANCE = 0.25
"""Relative deviation of that average from the period beyond which the loop's rate is refused: a
real loop jitters, and a late call is integrated over its true elapsed time, but a loop at another
rate than the controller's period would integrate the controller's state at the wrong rate."""


def require_reset(state: _State | None) -> _State:
    """The controller's state set by its reset, refused (the controller was never reset with the
    measured state) where it is None."""
    if state is None:
        raise ControllerStateError("call reset(q, qd) with the measured state before update")
    return state


@runtime_checkable
class ContinuousLaw(Protocol):
    """A controller whose law can also run inside every integrator stage, its own state z
    integrated with the joints (the paper's continuous-time simulations,
    :func:`passive_arm.simulation.simulate_continuous`)."""

    def law_state(self) -> list[float]:
        """The controller's own state z, to integrate with the joints."""

    def set_law_state(self, z: list[float]) -> None:
        """Make z the controller's own state."""

    def law_rates(self, t: float, q: list[float], qd: list[float]) -> tuple[Array, list[float]]:
        """The torques (2,) and z' at time t for the measured joints and the current z, in the
        current mode, changing nothing."""


class Controller(ABC):
    """A tracking controller for ``plan``, stepped once per ``period`` [s] (the template of the
    module docstring)."""

    kind: ClassVar[str]
    channels: ClassVar[tuple[str, ...]] = ()
    """What :attr:`recorded` holds after each update, for the run's record (e.g. gamma, xi, eta)."""
    vectorizes: ClassVar[bool] = False
    """Whether the kind's law also steps B runs at once as (B, 3) arrays."""

    def __init__(
        self,
        plan: Plan,
        period: float,
        measurements: Measurements = "state",
        latency: int = 0,
        safety: object = None,
        velocity_noise: float | None = None,
    ) -> None:
        real = isinstance(period, numbers.Real) and not isinstance(period, bool)  # type: ignore[unreachable]
        if not (real and np.isfinite(period) and period > 0.0):
            raise InvalidTimeStepError("control period", period)
        if not isinstance(plan, Plan):
            raise InvalidControllerSettingError(self.kind, "plan", plan, "a Plan (plan_motion)")
        if plan.duration < MIN_PLAN_PERIODS * float(period) * (1.0 - 1e-9):
            raise PlanTooShortError(plan.duration, float(period), MIN_PLAN_PERIODS)
        self.plan = plan
        self.period = float(period)
        sensing = Sensing(
            plan.arm, self.period, measurements, latency, duration=plan.duration,
            velocity_noise=velocity_noise, kind=self.kind,
        )  # fmt: skip
        self.measurements, self.latency = sensing.measurements, sensing.latency
        self.velocity_noise = sensing.velocity_noise
        """The measured velocities' noise [rad/s or m/s] the observer weighs them by (None: the
        velocities are taken as measured)."""
        self._sensing = None if sensing.passthrough else sensing
        self.safety = safety_for(plan.arm, self.period, safety)
        """The safety layer (:class:`~passive_arm.controllers.safety_layer.SafetyLayer`), None
        where the option turned it off or the URDF gives no limits."""
        self.vectorized = self.vectorizes and self._sensing is None and self.safety is None
        """Whether ``reset``/``update`` also take B runs at once (a kind whose law vectorizes,
        with neither an observer, a latency to predict nor the safety layer)."""
        self.batch_threads: int | None = None
        """Threads of a vectorized kind's batched Pinocchio calls over B runs (None: chosen by
        the batch's size); :func:`~passive_arm.simulation.simulate_batch` sets its plant's."""
        self.events: list[Event] = []
        self.recorded: tuple[Any, ...] = (math.nan,) * len(self.channels)
        """The channels' values of the last update (see :attr:`channels`)."""
        self._mode = Mode.TRACK
        self._started = False
        self._runs: int | None = None
        self._clock: list[float] = []
        self._feedforward: Callable[[Any], Array] | None = None

    @property
    def mode(self) -> Mode:
        """What the controller does now (see :class:`~passive_arm.events.Mode`)."""
        return self._mode

    @property
    def runs(self) -> int | None:
        """The number of runs stepped at once (None: one run of floats)."""
        return self._runs

    @property
    def compensator(self) -> tuple[float, float] | None:
        """The compensator state (xi [m/s^2], eta [m/s^3]) of a kind that has one (None
        otherwise, and before reset)."""
        return None

    def reset(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Start a run from the arm's measured joint positions and velocities (3,) at t = 0 (with
        ``measurements="positions"``, qd is the initial guess, at rest if None); a vectorized kind
        also takes B runs as (B, 3) arrays."""
        self.events = []
        self._mode = Mode.TRACK
        self._clock = []
        if self.safety is not None:
            self.safety.reset()
        if self._sensing is not None:
            self._sensing.reset(q, qd)
            qd = [0.0, 0.0, 0.0] if qd is None else qd
        elif qd is None:
            raise MeasurementModeError("state")
        if np.ndim(q) == 2 and self.vectorized:
            Q, QD = measured_batch(q, qd)
            self._runs = len(Q)
            self.run_events: list[list[Event]] = [[] for _ in range(self._runs)]
            self.modes = np.zeros(self._runs, dtype=np.int8)
            """Each run's mode code (:data:`~passive_arm.events.MODES`)."""
            self._reset_batch(Q, QD)
        else:
            self._runs = None
            self._reset(*measured_joints(q, qd))
        self._started = True

    def update(self, t: float, q: ArrayLike, qd: ArrayLike | None = None) -> Array:
        """Actuated torques (2,) [N m or N] for the measured state at time t [s] ((B, 2) for B
        runs). With ``measurements="positions"`` pass q alone; with a ``latency`` of L periods
        the torque acts from t + L h, from the state predicted there
        (:class:`~passive_arm.controllers.sensing.Sensing`). The controller's own state is first
        advanced over the time since the last update (about one period: :meth:`_tick` checks the
        loop's clock), with what it sent then."""
        t = control_time(t)
        if not self._started:
            require_reset(None)
        sensing = self._sensing
        if sensing is not None:
            q, qd = sensing.estimate(q, qd)
            t += sensing.lead
        elif qd is None:
            raise MeasurementModeError("state")
        if self.safety is None:
            tau = self._update(t, q, qd)
        else:  # a non-finite measurement is the layer's to stop on
            q_f, qd_f = measured_joints(q, qd, finite=False)
            elapsed = self._tick(t)  # the loop's clock, checked whatever the layer decides
            tau = self.safety.step(
                self, t, q_f, qd_f, lambda: self._advanced_law(t, q_f, qd_f, elapsed)
            )
        if sensing is not None:
            sensing.sent(tau)
        return tau

    def _update(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        if self._runs is None:
            q, qd = measured_joints(q, qd)
        else:
            q, qd = measured_batch(q, qd, self._runs)
        return self._advanced_law(
            t, q, qd, self._tick(t)
        )  # ticked after the checks: a refused update
        # does not count

    def _advanced_law(self, t: float, q: ArrayLike, qd: ArrayLike, elapsed: float | None) -> Array:
        """The kind's state advanced over ``elapsed`` [s] (None at the first update), then its
        torques at t with the feedforward."""
        if elapsed is not None:
            if self._runs is None:
                self._advance(elapsed)
            else:
                self._advance_batch(elapsed)
        tau = self._evaluate(t, q, qd)
        if self._feedforward is not None:
            tau = tau + self._feedforward(qd)
        return tau

    def with_feedforward(self, torque: Callable[[Any], Array]) -> Controller:
        """A copy that adds ``torque(qd)`` (2,) (or (B, 2) for a batch's (B, 3)) to every torque
        it computes, at the joint velocities it acts on: a model of the actuators' own losses
        (e.g. :func:`passive_arm.identify.with_friction_compensation`)."""
        if not callable(torque):
            raise InvalidControllerSettingError(self.kind, "feedforward", torque, "a function")
        twin = self.copy_for_run()
        twin._feedforward = torque
        return twin

    def _tick(self, t: float) -> float | None:
        """The time [s] since the last update (None at the first), refused where time does not
        advance or where the last :data:`CLOCK_CALLS` calls came at another rate than the
        period."""
        clock = self._clock
        if not clock:
            clock.append(t)
            return None
        elapsed = t - clock[-1]
        if not elapsed > 0.0:
            raise ControlClockError(clock[-1], t, self.period, None)
        clock.append(t)
        if len(clock) > CLOCK_CALLS:
            del clock[0]
            mean = (clock[-1] - clock[0]) / (len(clock) - 1)
            if abs(mean - self.period) > CLOCK_TOLERANCE * self.period:
                raise ControlClockError(clock[-2], t, self.period, mean)
        return elapsed

    def evaluate(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        """The torques for the measured state at time t with the mode changes (end of plan, a
        kind giving up) and their events, without advancing the controller's own state."""
        return self._evaluate(control_time(t), q, qd)

    def _evaluate(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        if not self._started:
            require_reset(None)
        if self._runs is not None:
            return self._evaluate_batch(t, q, qd)
        q_floats, qd_floats = measured_joints(q, qd)
        if self._mode == Mode.TRACK and t >= self.plan.duration - END_TOLERANCE:
            self._switch(t, Mode.HOLD, EventKind.END_OF_PLAN, self._end_detail())
        if self._mode == Mode.TRACK:
            tau = self._track(t, q_floats, qd_floats)
            if tau is not None:
                return tau
        return self._hold(t, q_floats, qd_floats)

    def _switch(self, t: float, mode: Mode, kind: EventKind, detail: str) -> None:
        """Change to ``mode`` with an event (one run)."""
        self._mode = mode
        self.events.append(Event(t, kind, detail))

    def _give_up(self, t: float, kind: EventKind, detail: str) -> None:
        """Stop tracking this period (called from ``_track``): hold from now on, with an event."""
        self._switch(t, Mode.HOLD, kind, detail)

    def _end_detail(self) -> str:
        return "plan finished: holding the arm at rest"

    def _evaluate_batch(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        """:meth:`evaluate` for B runs: the end of the plan for every run still tracking, then
        the kind's step, whose ``gave_up`` runs switch to hold with their events."""
        Q, QD = measured_batch(q, qd, self._runs)
        track, hold = Mode.TRACK.code, Mode.HOLD.code
        if t >= self.plan.duration - END_TOLERANCE:
            for run in np.flatnonzero(self.modes == track).tolist():
                self.run_events[run].append(Event(t, EventKind.END_OF_PLAN, self._end_detail()))
            self.modes[self.modes == track] = hold
        tau, gave_up = self._step_batch(t, Q, QD)
        for run, detail in gave_up:
            self.run_events[run].append(Event(t, EventKind.SINGULARITY, detail))
            self.modes[run] = hold
        return tau

    def close(self) -> None:  # noqa: B027 (optional: a kind that holds no resource)
        """Release what the controller holds outside this process (the robust controller's
        re-planning worker); the next :meth:`reset` takes it again."""

    def __enter__(self) -> Controller:
        return self

    def __exit__(self, *exception: object) -> None:
        """``with make_controller(...) as controller:`` closes it at the end of the block."""
        self.close()

    def copy_for_run(self) -> Controller:
        """An independent copy for another run (what the constructor computed shared, the run's
        state made anew by the next :meth:`reset`)."""
        twin = copy.copy(self)
        twin.events = []
        twin._started = False
        twin._clock = []
        twin._sensing = copy.deepcopy(self._sensing)
        twin.safety = copy.deepcopy(self.safety)
        return twin

    @property
    def mode_names(self) -> tuple[Mode, ...]:
        """Each run's mode of a batch (the modes of :attr:`modes` by name)."""
        return tuple(MODES[code] for code in self.modes.tolist())

    @abstractmethod
    def _reset(self, q: list[float], qd: list[float]) -> None:
        """Start the kind's own state from the measured joints (checked floats)."""

    @abstractmethod
    def _track(self, t: float, q: list[float], qd: list[float]) -> Array | None:
        """The tracking torques, or None after :meth:`_give_up` (the hold then acts)."""

    @abstractmethod
    def _hold(self, t: float, q: list[float], qd: list[float]) -> Array:
        """The torques that hold the arm (after the plan, or once tracking was given up)."""

    def _advance(self, h: float) -> None:  # noqa: B027 (optional: a kind without state of its own)
        """Advance the kind's own state over h [s] (about one period) from what the last
        evaluation sent."""

    def _reset_batch(self, q: Array, qd: Array) -> None:
        raise NotImplementedError(f"the {self.kind} controller steps one run at a time")

    def _step_batch(self, t: float, q: Array, qd: Array) -> tuple[Array, list[tuple[int, str]]]:
        """The torques (B, 2) of every run in its mode (:attr:`modes`), and the runs that gave
        up tracking this period with their events' sentences."""
        raise NotImplementedError(f"the {self.kind} controller steps one run at a time")

    def _advance_batch(self, h: float) -> None:  # noqa: B027 (optional, as _advance)
        """:meth:`_advance` for B runs."""
