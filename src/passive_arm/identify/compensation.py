"""Friction compensation with identified values: another controller's torques plus the actuated
joints' identified friction.

The flat law (and the other controllers) command the torques of a friction-free model; the
actuated joints' friction b qd + f sign(qd) is a torque the motors can simply add. The sign is
smoothed over :data:`SMOOTHING` (a controller that switches a 2 N m torque at every reversal
of a noisy velocity chatters). The passive joint's friction has no motor to cancel it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.controllers.base import Controller
from passive_arm.events import Mode
from passive_arm.exceptions import InvalidTypeError
from passive_arm.model import JointFriction

Array = NDArray[np.float64]

SMOOTHING = 0.01
"""Joint speed [rad/s or m/s] over which the compensated dry friction rises to its full value."""


class FrictionCompensation(Controller):
    """``controller`` with the actuated joints' ``friction`` (identified: an identification's
    ``joint_friction``, or an arm's) added to its torques."""

    kind = "friction-compensated"

    def __init__(self, controller: Controller, friction: JointFriction) -> None:
        if not isinstance(controller, Controller):
            raise InvalidTypeError(
                "controller", controller, "a Controller", "make one with make_controller(plan)"
            )
        if not isinstance(friction, JointFriction):
            raise InvalidTypeError(
                "friction", friction, "a JointFriction", "take an identification's joint_friction"
            )
        super().__init__(controller.plan, controller.period)
        self.controller = controller
        self.events = controller.events
        self.damping = np.asarray(friction.damping[:2], dtype=float)
        self.dry = np.asarray(friction.friction[:2], dtype=float)

    @property
    def mode(self) -> Mode:
        return self.controller.mode

    @property
    def compensator(self) -> tuple[float, float] | None:
        return self.controller.compensator

    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        self.controller.reset(q, qd)

    def update(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        tau = self.controller.update(t, q, qd)
        v1, v2 = float(np.asarray(qd, dtype=float)[0]), float(np.asarray(qd, dtype=float)[1])
        return np.asarray(
            tau
            + self.damping * np.array([v1, v2])
            + self.dry * np.array([math.tanh(v1 / SMOOTHING), math.tanh(v2 / SMOOTHING)])
        )
