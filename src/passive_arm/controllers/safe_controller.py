"""Any controller behind the safety layer: its limits checked each period, a safe stop on failure.

:class:`SafeController` wraps a :class:`~passive_arm.controllers.base.Controller` and has its
interface (``reset``, ``update``, ``events``, ``mode``). Each period it checks the measured state
(:meth:`~passive_arm.controllers.safety.SafetyMonitor.state`), asks the wrapped controller for its
torques and checks them (:meth:`~passive_arm.controllers.safety.SafetyMonitor.command`). While
nothing is violated it returns the controller's own torques, unchanged: a run that needs no
safety runs exactly as without it. Tracking is given up, for good, on the first violation, on
the controller's own give-up before the plan's end (its singularity guard, a re-plan that found
no plan: mode ``hold`` before T) and on any error the controller raises; from then on the arm is
braked to rest in joint space (:class:`~passive_arm.controllers.safe_stop.SafeStop`, mode
``safe_stop``), the torques kept within the limits. Events say what was violated, with its value
and limit (the first of each kind in a run), when the stop began and when the actuated joints
came to rest. The plan-end hold stays the controller's own, under the same checks.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from passive_arm.controllers.base import Array, Controller, measured_state
from passive_arm.controllers.safe_stop import Brake, SafeStop
from passive_arm.controllers.safety import SafetyLimits, SafetyMonitor, Violation
from passive_arm.events import Event, EventKind, Mode
from passive_arm.exceptions import (
    ControllerStateError,
    InvalidTypeError,
    NonFiniteInputError,
    PassiveArmError,
)

_TRACK, _HOLD, _SAFE_STOP = Mode.TRACK, Mode.HOLD, Mode.SAFE_STOP


class StopStart(NamedTuple):
    """Where a safe stop began: ``time`` [s], the measured ``q``, ``qd`` (3 each), the
    ``cause`` and the brake's predicted stop ``distances`` (2,) [rad or m] of the actuated
    joints (docs/derivations.md, D13)."""

    time: float
    q: tuple[float, float, float]
    qd: tuple[float, float, float]
    cause: str
    distances: tuple[float, float]


class SafeController(Controller):
    """``controller`` with the safety layer: ``limits`` (None: :meth:`SafetyLimits.for_arm` of
    the plan's arm, the URDF's) and the safe stop's ``brake`` (None: :meth:`Brake.for_arm`)."""

    kind = "safe"

    def __init__(
        self,
        controller: Controller,
        limits: SafetyLimits | None = None,
        brake: Brake | None = None,
    ) -> None:
        if not isinstance(controller, Controller):
            raise InvalidTypeError(
                "controller", controller, "a Controller", "give one of make_controller(plan, kind)"
            )
        for name, value, kind in (("limits", limits, SafetyLimits), ("brake", brake, Brake)):
            if value is not None and not isinstance(value, kind):
                raise InvalidTypeError(
                    name, value, f"a {kind.__name__} or None", f"give {kind.__name__}.for_arm(arm)"
                )
        super().__init__(controller.plan, controller.period)
        arm = controller.plan.arm
        self.controller = controller
        self.limits = SafetyLimits.for_arm(arm) if limits is None else limits
        if brake is None:
            brake = Brake.for_arm(arm, self.limits.torque, self.limits.speed)
        self.brake = brake
        self.monitor = SafetyMonitor(arm, self.limits, self.brake, self.period)
        self.stop = SafeStop(arm, self.brake, self.limits.torque, self.limits.torque_rate)
        self.stop_start: StopStart | None = None
        self._end = self.plan.duration - 1e-12  # a hold from here on is the plan-end hold
        self._reset = False
        self._seen = 0
        self._kinds: set[EventKind] = set()
        self._at_rest = False

    @property
    def compensator(self) -> tuple[float, float] | None:
        """The wrapped controller's compensator (frozen once tracking is given up)."""
        return self.controller.compensator

    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        self.controller.reset(q, qd)
        self.monitor.reset()
        self.events.clear()
        self._mode, self._reset, self._seen = self.controller.mode, True, 0
        self._kinds.clear()
        self.stop_start, self._at_rest = None, False

    def update(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        if not self._reset:
            raise ControllerStateError("call reset(q, qd) with the measured state before update")
        lists = _lists(q, qd) if type(t) is float and 0.0 <= t < math.inf else None
        if lists is None:
            t, q_f, qd_f = _measured(t, q, qd)
        else:  # what the simulation loops pass: checked by the monitor as they are
            q_f, qd_f = lists
        if self._mode is not _SAFE_STOP:
            try:
                violation = self.monitor.state(q_f, qd_f)
            except TypeError:  # entries that are not numbers: the package's error for them
                _measured(t, q, qd)
                raise
            if violation is None:
                tau, violation = self._track(t, q_f, qd_f)
                if violation is None:
                    return tau
            self._give_up(t, q_f, qd_f, violation)
        return self._brake(t, q_f, qd_f)

    def _track(self, t: float, q: list[float], qd: list[float]) -> tuple[Array, Violation | None]:
        """The wrapped controller's torques and the first violation they (or its own give-up,
        or its error) are."""
        controller = self.controller
        try:
            tau = controller.update(t, q, qd)
        except (PassiveArmError, ArithmeticError, np.linalg.LinAlgError) as error:
            self._copy_events()
            return np.zeros(2), Violation(
                EventKind.CONTROLLER_ERROR, "", math.nan, math.nan, "",
                f"the controller raised {type(error).__name__}: {error}",
            )  # fmt: skip
        if len(controller.events) != self._seen:
            self._copy_events()
        mode = controller.mode
        if mode == _HOLD and self._mode is _TRACK and t < self._end:
            last = controller.events[-1] if controller.events else None
            cause = last.kind if last is not None else EventKind.SINGULARITY
            detail = last.detail if last is not None else "the controller switched to hold"
            self._kinds.add(cause)  # the controller's own event says it
            return tau, Violation(cause, "", math.nan, math.nan, "", detail)
        values = tau.tolist() if isinstance(tau, np.ndarray) else list(np.ravel(tau))
        if len(values) != 2:
            return tau, Violation(
                EventKind.CONTROLLER_ERROR, "", math.nan, math.nan, "",
                f"the controller returned {len(values)} torques instead of 2",
            )  # fmt: skip
        violation = self.monitor.command(values[0], values[1])
        self._mode = mode
        return tau, violation

    def _copy_events(self) -> None:
        events = self.controller.events
        self.events.extend(events[self._seen :])
        self._seen = len(events)

    def _give_up(self, t: float, q: list[float], qd: list[float], violation: Violation) -> None:
        """Stop tracking for good: the violation's event, then the safe stop's."""
        self._record(t, violation)
        finite = math.isfinite(sum(q) + sum(qd))
        distances = self.stop.distances(q, qd, self.monitor.last) if finite else (0.0, 0.0)
        self.stop_start = StopStart(
            t, (q[0], q[1], q[2]), (qd[0], qd[1], qd[2]), str(violation.kind), distances
        )
        self._mode = Mode.SAFE_STOP
        detail = (
            f"tracking given up ({violation.kind}): braking the actuated joints to rest in joint "
            f"space, predicted stop distances {distances[0]:.3g} {self._unit(0)} and "
            f"{distances[1]:.3g} {self._unit(1)}"
        )
        self.events.append(Event(t, EventKind.SAFE_STOP, detail, max(distances)))

    def _brake(self, t: float, q: list[float], qd: list[float]) -> Array:
        """The safe stop's torques within the limits (moved at the rate limit, which is the
        brake's ramp rather than a violation); the state's violations, the first of each kind,
        as events; the at-rest event once the actuated joints' measured speeds fall under the
        brake's rest speed."""
        if math.isfinite(sum(q) + sum(qd)):
            tau1, tau2 = self.stop.torques(q, qd)
            state = self.monitor.state(q, qd)
            if state is not None:
                self._record(t, state)
            rest = self.brake.rest_speed
            if not self._at_rest and abs(qd[0]) < rest and abs(qd[1]) < rest:
                self._at_rest = True
                speed = max(abs(qd[0]), abs(qd[1]))
                self.events.append(
                    Event(t, EventKind.AT_REST, "the actuated joints are at rest", speed, rest)
                )
        else:
            tau1, tau2 = 0.0, 0.0  # no state to brake on: torques off, at the rate limit
            self._record(
                t,
                Violation(
                    EventKind.NON_FINITE_STATE, "", math.nan, math.nan, "", "the measured state"
                ),
            )
        tau1, tau2, _ = self.monitor.limit(tau1, tau2)  # the brake's own ramp: no violation
        return np.array((tau1, tau2))

    def _record(self, t: float, violation: Violation) -> None:
        """The violation's event, the first of its kind in the run."""
        if violation.kind in self._kinds:
            return
        self._kinds.add(violation.kind)
        limited = math.isfinite(violation.limit)
        value = violation.value if limited else None
        limit = violation.limit if limited else None
        self.events.append(Event(t, violation.kind, violation.sentence(), value, limit))

    def _unit(self, k: int) -> str:
        return "rad" if self.plan.arm.joint_types[k] == "R" else "m"


def _lists(q: object, qd: object) -> tuple[list[float], list[float]] | None:
    """q and qd where they are lists of three each, else None."""
    if type(q) is list and type(qd) is list and len(q) == 3 and len(qd) == 3:
        return q, qd
    return None


def _measured(t: object, q: ArrayLike, qd: ArrayLike) -> tuple[float, list[float], list[float]]:
    """The time and the joints as floats, refused with the package's errors where they are not
    a time and three numbers each; non-finite joints are kept (the monitor's violation)."""
    try:
        return measured_state(t, q, qd)  # type: ignore[arg-type]
    except NonFiniteInputError:
        return float(t), np.asarray(q, float).tolist(), np.asarray(qd, float).tolist()  # type: ignore[arg-type]
