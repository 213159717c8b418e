"""Controllers: tracking laws usable in the simulator and in a real control loop.

:func:`make_controller` builds one by kind; every kind has the interface of
:class:`~passive_arm.controllers.base.Controller`: ``reset(q, qd)`` once with the measured state at
t = 0, then ``update(t, q, qd) -> tau`` (2,) once per control period, ``events`` and ``mode``.
"""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from typing import Any

from passive_arm.controllers.base import (
    DEFAULT_GUARD,
    ContinuousLaw,
    Controller,
    Guard,
    compensator_step,
)
from passive_arm.controllers.flat import FlatController, FlatFamily
from passive_arm.controllers.gains import DEFAULT_POLES, Gains
from passive_arm.controllers.inputs import measured_joints
from passive_arm.controllers.law import FlatLaw, LinkMeasurement, flat_law
from passive_arm.controllers.robust import RobustController
from passive_arm.controllers.safe_stop import Brake, SafeStop, stop_distance
from passive_arm.controllers.safety import SafetyLimits, SafetyMonitor, Violation
from passive_arm.controllers.safety_layer import SafetyLayer, StopStart
from passive_arm.controllers.tvlqr import LQRWeights, TVLQRController
from passive_arm.exceptions import (
    InvalidControllerOptionError,
    InvalidControllerSettingError,
    InvalidTypeError,
    UnknownControllerError,
)
from passive_arm.trajectory import Plan

CONTROLLERS: dict[str, type[Controller]] = {
    FlatController.kind: FlatController,
    TVLQRController.kind: TVLQRController,
    RobustController.kind: RobustController,
}
"""The controller classes by kind."""


def controller_options(kind: str) -> tuple[str, ...]:
    """The options the controllers of ``kind`` take (their class's keyword parameters)."""
    if kind not in CONTROLLERS:
        raise UnknownControllerError(kind, tuple(CONTROLLERS))
    parameters = inspect.signature(CONTROLLERS[kind]).parameters
    return tuple(name for name in parameters if name not in ("plan", "period"))


def make_controller(
    plan: Plan, kind: str = "flat", period: float = 1e-3, **options: Any
) -> Controller:
    """A controller of ``kind`` tracking ``plan``, stepped every ``period`` [s].

    ``options`` go to the controller's class (for ``"flat"``: poles or gains, xi0, eta0, guard,
    compensator_integrator, see :class:`~passive_arm.controllers.flat.FlatController`; for
    ``"tvlqr"``: position_weight, velocity_weight, torque_weight, final_weight, Q, R,
    goal_weight, goal_rate_weight, see
    :class:`~passive_arm.controllers.tvlqr.TVLQRController`; for ``"robust"`` see
    :class:`~passive_arm.controllers.robust.RobustController`; :func:`controller_options` lists
    them).
    """
    accepted = controller_options(kind)
    cls = CONTROLLERS[kind]
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise InvalidControllerOptionError(kind, unknown, accepted)
    return cls(plan, period, **options)


def controllers_for(
    plan: Plan, controllers: Sequence[str | Controller], period: float
) -> dict[str, Controller]:
    """One controller per kind for ``plan`` at ``period`` [s], by kind: each of ``controllers``
    is a kind (made here) or a controller already made for that plan and period (used as it is:
    each run resets it, so one controller serves many runs)."""
    if isinstance(controllers, (str, Controller)) or not isinstance(controllers, Sequence):
        raise InvalidTypeError(
            "controllers", controllers, "a sequence of kinds or controllers",
            f"pass ({controllers!r},) for one",
        )  # fmt: skip
    out: dict[str, Controller] = {}
    for item in controllers:
        made = item if isinstance(item, Controller) else make_controller(plan, item, period)
        if made.plan is not plan or abs(made.period - period) > 1e-12 * period:
            raise InvalidControllerSettingError(
                made.kind, "plan and period", (made.plan.duration, made.period),
                f"those being tracked (T = {plan.duration:g} s, period {period:g} s)",
            )  # fmt: skip
        out[made.kind] = made
    return out


__all__ = [
    "CONTROLLERS",
    "DEFAULT_GUARD",
    "DEFAULT_POLES",
    "Brake",
    "ContinuousLaw",
    "Controller",
    "FlatController",
    "FlatFamily",
    "FlatLaw",
    "Gains",
    "Guard",
    "LQRWeights",
    "LinkMeasurement",
    "RobustController",
    "SafeStop",
    "SafetyLayer",
    "SafetyLimits",
    "SafetyMonitor",
    "StopStart",
    "TVLQRController",
    "Violation",
    "compensator_step",
    "controller_options",
    "controllers_for",
    "flat_law",
    "make_controller",
    "measured_joints",
    "stop_distance",
]
