"""The safety layer of every controller: its limits checked each period, a safe stop on failure.

:class:`SafetyLayer` is one stage of :meth:`Controller.update
<passive_arm.controllers.base.Controller.update>`, on by default where the URDF gives limits. Each
period it checks the state the controller acts on
(:meth:`~passive_arm.controllers.safety.SafetyMonitor.state`), runs the kind's law and keeps its
torques within the actuators' limits and rate limits (clipped, each kind of limit met an event
once). Tracking is given up, for good, on a state beyond a limit (speeds, the position where the
brake would stop, the passive joint's speed, the actuated pair's singularity, a non-finite
measurement), on torques that are not finite, on the kind's own give-up before the plan's end
(its singularity guard, a re-plan that found no plan: a hold before T) and on an arithmetic error
of the law (a misuse, such as a clock that does not advance, still raises). From then on the arm
is braked to rest in joint space (:class:`~passive_arm.controllers.safe_stop.SafeStop`, mode
``safe_stop``), never through the base Jacobian's inverse; events say what was met, with its
value and limit, when the stop began with its predicted distances (docs/derivations.md, D16) and
when the actuated joints came to rest. A run within every limit runs exactly as without the
layer.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from passive_arm.controllers.safe_stop import Brake, SafeStop
from passive_arm.controllers.safety import SafetyLimits, SafetyMonitor, Violation
from passive_arm.events import Event, EventKind, Mode
from passive_arm.exceptions import InvalidSafetyLimitError, InvalidTypeError, PassiveArmError
from passive_arm.model import Arm

if TYPE_CHECKING:
    from passive_arm.controllers.base import Controller

Array = np.ndarray
CLIPPED = (EventKind.TORQUE_LIMIT, EventKind.TORQUE_RATE_LIMIT)
"""Limits the layer enforces by clipping the torques, tracking going on (an actuator saturates)."""


class StopStart(NamedTuple):
    """Where a safe stop began: ``time`` [s], the measured ``q``, ``qd`` (3 each), the
    ``cause`` and the brake's predicted stop ``distances`` (2,) [rad or m] of the actuated
    joints (docs/derivations.md, D16)."""

    time: float
    q: tuple[float, float, float]
    qd: tuple[float, float, float]
    cause: str
    distances: tuple[float, float]


def safety_for(arm: Arm, period: float, safety: object) -> SafetyLayer | None:
    """The layer a controller option asks for: ``True`` (the URDF's limits, refused where it
    gives none), ``None`` (the default: the URDF's limits where it gives the brake what it needs,
    else no layer), ``False`` (none) or :class:`SafetyLimits`."""
    if safety is False:
        return None
    if isinstance(safety, SafetyLimits):
        return SafetyLayer(arm, safety, period)
    if safety is not None and safety is not True:
        raise InvalidTypeError(
            "safety", safety, "True, False, None or a SafetyLimits",
            "give SafetyLimits.for_arm(arm, torque=(...)) for limits of your own",
        )  # fmt: skip
    try:
        return SafetyLayer(arm, SafetyLimits.for_arm(arm), period)
    except InvalidSafetyLimitError:
        if safety is True:
            raise
        return None  # the URDF gives no limits to brake within


class SafetyLayer:
    """The limits of ``limits`` checked for ``arm`` stepped every ``period`` [s], and the safe
    stop with ``brake`` (None: :meth:`Brake.for_arm` of the limits)."""

    def __init__(
        self, arm: Arm, limits: SafetyLimits, period: float, brake: Brake | None = None
    ) -> None:
        self.arm, self.limits = arm, limits
        self.brake = Brake.for_arm(arm, limits.torque, limits.speed) if brake is None else brake
        self.monitor = SafetyMonitor(arm, limits, self.brake, period)
        self.stop = SafeStop(arm, self.brake, limits.torque, limits.torque_rate)
        self.stop_start: StopStart | None = None
        self._kinds: set[EventKind] = set()
        self._at_rest = False

    def reset(self) -> None:
        """Start a run: no command yet (the rate limit acts within a run), no event seen."""
        self.monitor.reset()
        self.stop_start, self._at_rest = None, False
        self._kinds = set()

    def step(
        self,
        controller: Controller,
        t: float,
        q: list[float],
        qd: list[float],
        law: Callable[[], Array],
    ) -> Array:
        """The torques (2,) for the state (q, qd) at time t: the kind's ``law`` within the
        limits while tracking (or holding after T) goes on, else the safe stop's."""
        if controller.mode is not Mode.SAFE_STOP:
            violation = self.monitor.state(q, qd)
            if violation is None:
                before = controller.mode
                try:
                    tau = law()
                except (ArithmeticError, np.linalg.LinAlgError, PassiveArmError) as error:
                    # the inputs and the clock were checked before: what the law raises now is
                    # its own failure (arithmetic, a model it cannot build), a reason to stop
                    violation = _error(error)
                else:
                    violation = self._kind_gave_up(controller, t, before)
                    if violation is None:
                        tau1, tau2, met = self.monitor.limit(*np.asarray(tau, float).tolist())
                        if met is None:
                            return tau
                        if met.kind in CLIPPED:
                            self._record(controller, t, met)
                            return np.array((tau1, tau2))
                        violation = met
            self._give_up(controller, t, q, qd, violation)
        return self._brake(controller, t, q, qd)

    def _kind_gave_up(self, controller: Controller, t: float, before: Mode) -> Violation | None:
        """The kind's own give-up (a hold before the plan's end) as a violation, None if it
        did not give up this period."""
        if not (before is Mode.TRACK and controller.mode is Mode.HOLD):
            return None
        if t >= controller.plan.duration - 1e-12:
            return None  # the plan-end hold, under the same checks
        last = controller.events[-1] if controller.events else None
        cause = last.kind if last is not None else EventKind.SINGULARITY
        self._kinds.add(cause)  # the kind's own event says it
        detail = last.detail if last is not None else "the controller switched to hold"
        return Violation(cause, "", math.nan, math.nan, "", detail)

    def _give_up(
        self, controller: Controller, t: float, q: list[float], qd: list[float], found: Violation
    ) -> None:
        """Stop tracking for good: the violation's event, then the safe stop's."""
        self._record(controller, t, found)
        finite = math.isfinite(sum(q) + sum(qd))
        distances = self.stop.distances(q, qd, self.monitor.last) if finite else (0.0, 0.0)
        self.stop_start = StopStart(
            t, (q[0], q[1], q[2]), (qd[0], qd[1], qd[2]), str(found.kind), distances
        )
        units = [("rad" if kind == "R" else "m") for kind in self.arm.joint_types]
        detail = (
            f"tracking given up ({found.kind}): braking the actuated joints to rest in joint "
            f"space, predicted stop distances {distances[0]:.3g} {units[0]} and "
            f"{distances[1]:.3g} {units[1]}"
        )
        controller._mode = Mode.SAFE_STOP
        controller.events.append(Event(t, EventKind.SAFE_STOP, detail, max(distances)))

    def _brake(self, controller: Controller, t: float, q: list[float], qd: list[float]) -> Array:
        """The safe stop's torques within the limits (moved at the rate limit: the brake's own
        ramp, no violation); the state's violations, the first of each kind, as events; the
        at-rest event once the actuated joints' speeds fall under the brake's rest speed."""
        if math.isfinite(sum(q) + sum(qd)):
            tau1, tau2 = self.stop.torques(q, qd)
            state = self.monitor.state(q, qd)
            if state is not None:
                self._record(controller, t, state)
            rest = self.brake.rest_speed
            if not self._at_rest and abs(qd[0]) < rest and abs(qd[1]) < rest:
                self._at_rest = True
                speed = max(abs(qd[0]), abs(qd[1]))
                controller.events.append(
                    Event(t, EventKind.AT_REST, "the actuated joints are at rest", speed, rest)
                )
        else:
            tau1, tau2 = 0.0, 0.0  # no state to brake on: torques off, at the rate limit
            self._record(controller, t, _non_finite_state())
        tau1, tau2, _ = self.monitor.limit(tau1, tau2)
        return np.array((tau1, tau2))

    def _record(self, controller: Controller, t: float, found: Violation) -> None:
        """The violation's event, the first of its kind in the run."""
        if found.kind in self._kinds:
            return
        self._kinds.add(found.kind)
        limited = math.isfinite(found.limit)
        value = found.value if limited else None
        limit = found.limit if limited else None
        controller.events.append(Event(t, found.kind, found.sentence(), value, limit))


def _error(error: BaseException) -> Violation:
    detail = f"the controller raised {type(error).__name__}: {error}"
    return Violation(EventKind.CONTROLLER_ERROR, "", math.nan, math.nan, "", detail)


def _non_finite_state() -> Violation:
    return Violation(EventKind.NON_FINITE_STATE, "", math.nan, math.nan, "", "the measured state")
