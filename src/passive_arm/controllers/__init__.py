"""Controllers: tracking laws usable in the simulator and in a real control loop.

:func:`make_controller` builds one by kind; every kind has the interface of
:class:`~passive_arm.controllers.base.Controller`: ``reset(q, qd)`` once with the measured state at
t = 0, then ``update(t, q, qd) -> tau`` (2,) once per control period, ``events`` and ``mode``.
"""

from __future__ import annotations

import inspect
from typing import Any

from passive_arm.controllers.base import (
    DEFAULT_GUARD,
    Controller,
    Guard,
    compensator_step,
    measured_joints,
)
from passive_arm.controllers.flat import (
    DEFAULT_POLES,
    ControlOutput,
    FlatController,
    FlatTrackingController,
    Gains,
)
from passive_arm.controllers.robust import RobustController
from passive_arm.controllers.tvlqr import LQRWeights, TVLQRController
from passive_arm.exceptions import InvalidControllerOptionError, UnknownControllerError
from passive_arm.trajectory import Plan

CONTROLLERS: dict[str, type[Controller]] = {
    FlatController.kind: FlatController,
    TVLQRController.kind: TVLQRController,
    RobustController.kind: RobustController,
}
"""The controller classes by kind."""


def make_controller(
    plan: Plan, kind: str = "flat", period: float = 1e-3, **options: Any
) -> Controller:
    """A controller of ``kind`` tracking ``plan``, stepped every ``period`` [s].

    ``options`` go to the controller's class (for ``"flat"``: poles or gains, xi0, eta0, guard,
    compensator_integrator, see :class:`~passive_arm.controllers.flat.FlatController`; for
    ``"tvlqr"``: position_weight, velocity_weight, torque_weight, final_weight, Q, R,
    goal_weight, goal_rate_weight, see
    :class:`~passive_arm.controllers.tvlqr.TVLQRController`; for ``"robust"`` see
    :class:`~passive_arm.controllers.robust.RobustController`).
    """
    if kind not in CONTROLLERS:
        raise UnknownControllerError(kind, tuple(CONTROLLERS))
    cls = CONTROLLERS[kind]
    accepted = [
        name for name in inspect.signature(cls).parameters if name not in ("plan", "period")
    ]
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise InvalidControllerOptionError(kind, unknown, accepted)
    return cls(plan, period, **options)


__all__ = [
    "CONTROLLERS",
    "DEFAULT_GUARD",
    "DEFAULT_POLES",
    "ControlOutput",
    "Controller",
    "FlatController",
    "FlatTrackingController",
    "Gains",
    "Guard",
    "LQRWeights",
    "RobustController",
    "TVLQRController",
    "compensator_step",
    "make_controller",
    "measured_joints",
]
