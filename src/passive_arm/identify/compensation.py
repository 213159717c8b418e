"""Friction compensation with identified values: another controller's torques plus the actuated
joints' identified friction.

The flat law (and the other controllers) command the torques of a friction-free model; the
actuated joints' friction b qd + f sign(qd) is a torque the motors can simply add. The sign is
smoothed over :data:`SMOOTHING` (a controller that switches a 2 N m torque at every reversal
of a noisy velocity chatters). The passive joint's friction has no motor to cancel it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from passive_arm.controllers.base import Controller
from passive_arm.exceptions import InvalidTypeError
from passive_arm.model import JointFriction

Array = NDArray[np.float64]

SMOOTHING = 0.01
"""Joint speed [rad/s or m/s] over which the compensated dry friction rises to its full value."""


def with_friction_compensation(controller: Controller, friction: JointFriction) -> Controller:
    """A copy of ``controller`` that adds the actuated joints' ``friction`` (identified: an
    identification's ``joint_friction``, or an arm's) to its torques: b qd + f tanh(qd /
    :data:`SMOOTHING`) at the velocities it acts on (measured, or estimated and predicted)."""
    if not isinstance(controller, Controller):
        raise InvalidTypeError(
            "controller", controller, "a Controller", "make one with make_controller(plan)"
        )
    if not isinstance(friction, JointFriction):
        raise InvalidTypeError(
            "friction", friction, "a JointFriction", "take an identification's joint_friction"
        )
    damping = np.asarray(friction.damping[:2], dtype=float)
    dry = np.asarray(friction.friction[:2], dtype=float)

    def torque(qd: Array) -> Array:
        v = np.asarray(qd, dtype=float)[..., :2]
        return np.asarray(damping * v + dry * np.tanh(v / SMOOTHING))

    return controller.with_feedforward(torque)
