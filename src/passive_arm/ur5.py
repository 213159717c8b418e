"""The UR5 of example-robot-data as a passive-wrist arm: a real URDF through the generic path.

shoulder_lift and elbow are actuated, wrist_1 is passive and the other joints are locked, so the
arm moves in the UR5's vertical plane. Its passive body (the wrist with wrist_2 and wrist_3 locked)
has its centre of mass 6.8 mm off the wrist_1 axis, which puts the centre of percussion K = 13.6 m
away: with gravity the link hangs and the scheme plans gentle rest-to-rest motions; without
gravity a rest-to-rest motion is impossible within the UR5's reach (see :func:`braking_task`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from passive_arm.flat import LinkState
from passive_arm.model import Arm, load_arm
from passive_arm.presets import example_robot_data_file
from passive_arm.tasks import MotionTask

ACTUATED = ("shoulder_lift_joint", "elbow_joint")
PASSIVE = "wrist_1_joint"
_URDF = "ur_description/urdf/ur5_robot.urdf"


def ur5_urdf() -> Path:
    """Path of the UR5 URDF shipped by the ``example-robot-data`` package (no network)."""
    return example_robot_data_file(_URDF)


def load_ur5_subarm(gravity: bool = True) -> Arm:
    """The UR5 with shoulder_lift and elbow actuated, wrist_1 passive, the rest locked at 0."""
    return load_arm(ur5_urdf(), actuated=ACTUATED, passive=PASSIVE, gravity=gravity)


def rest_to_rest_task(arm: Arm) -> MotionTask:
    """With gravity: the hanging wrist carried from shoulder_lift, elbow = (-1, 1.2) to (-1.4, 1.5)
    rad in 4 s, the base not accelerating at either end (xi = -e . g = -9.81 m/s^2)."""
    start = arm.link_pose(np.array([-1.0, 1.2, 0.0]))[0]
    goal = arm.link_pose(np.array([-1.4, 1.5, 0.0]))[0]
    down = -math.pi / 2
    xi = -float(np.array([math.cos(down), math.sin(down)]) @ arm.gravity)
    return MotionTask(
        name="ur5_rest_to_rest",
        start=LinkState(start[0], start[1], down),
        goal=LinkState(goal[0], goal[1], down),
        duration=4.0,
        xi=(xi, xi),
    )


def braking_task(arm: Arm) -> MotionTask:
    """Without gravity: the wrist, sliding at 0.1 m/s along itself, brought to rest in 4 s.

    A rest-to-rest motion cannot be planned here: y_dot(0) = y_dot(T) = 0 makes the integral of
    y_ddot vanish, so its direction, which is theta, must sweep at least 180 deg, which moves the
    wrist_1 joint by 2K = 27 m, far beyond the UR5's 0.82 m reach.
    """
    position, theta = arm.link_pose(np.array([-1.0, 1.2, 0.0]))
    e = np.array([math.cos(theta), math.sin(theta)])
    speed, duration = 0.1, 4.0
    end = position + 0.5 * speed * duration * e
    return MotionTask(
        name="ur5_braking",
        start=LinkState(position[0], position[1], theta, speed * e[0], speed * e[1], 0.0),
        goal=LinkState(end[0], end[1], theta),
        duration=duration,
        xi=(-speed / duration, -speed / duration),
    )
