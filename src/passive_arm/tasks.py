"""Motion tasks: start, goal, duration and compensator values; the two examples of the paper and
the demo tasks of the real arms' presets."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.planner import DEFAULT_ETA, DEFAULT_XI, default_xi, plan_motion
from passive_arm.presets import PRESETS
from passive_arm.trajectory import Plan


@dataclass(frozen=True)
class MotionTask:
    """A state-to-state planning request (Section 4): what :func:`plan_motion` needs but the arm;
    ``xi=None`` takes :func:`~passive_arm.planner.default_xi` for the arm it is planned on."""

    name: str
    start: LinkState
    goal: LinkState
    duration: float
    xi: tuple[float, float] | None = None
    eta: tuple[float, float] = DEFAULT_ETA

    def plan(self, arm: Arm, branch: int | None = None) -> Plan:
        """Plan this task for ``arm``."""
        return plan_motion(arm, self.start, self.goal, self.duration, self.xi, self.eta, branch)


REST_TO_REST = MotionTask(
    name="rest_to_rest",
    start=LinkState(x=0.5, y=1.0, theta=0.0),
    goal=LinkState(x=1.5, y=2.0, theta=math.radians(45.0)),
    duration=10.0,
    xi=DEFAULT_XI,
)
"""Figs. 1-5 of the paper: (0.5 m, 1 m, 0 deg) to (1.5 m, 2 m, 45 deg) at rest, T = 10 s."""

MOTION_TO_REST = MotionTask(
    name="motion_to_rest",
    start=LinkState(x=1.0, y=1.0, theta=0.0, xd=-0.1, yd=-0.1, thetad=math.radians(30.0)),
    goal=LinkState(x=1.0, y=1.0, theta=math.radians(90.0)),
    duration=10.0,
    xi=DEFAULT_XI,
)
"""Figs. 6-9 of the paper: from (1 m, 1 m, 0 deg) moving at (-0.1, -0.1) m/s, 30 deg/s, to rest."""

PAPER_TASKS: tuple[MotionTask, ...] = (REST_TO_REST, MOTION_TO_REST)

TRACKING_START = LinkState(x=0.5, y=0.9, theta=math.radians(15.0))
"""Section 5: the arm starts off the rest-to-rest plan, at rest at (0.5 m, 0.9 m, 15 deg)."""


def preset_task(arm: Arm, name: str | None = None) -> MotionTask:
    """The demo task of the preset ``name`` (default: ``arm.name``) of
    :data:`~passive_arm.presets.PRESETS`, for ``arm`` loaded with gravity: its passive link hangs
    at rest at both ends (theta = -90 deg; xi from :func:`~passive_arm.planner.default_xi`,
    -e.g: the base not accelerating along the link)."""
    preset = PRESETS[arm.name if name is None else name]
    down = -math.pi / 2
    ends = (arm.link_pose(np.array([*q, 0.0]))[0] for q in (preset.demo_start, preset.demo_goal))
    start, goal = (LinkState(float(p[0]), float(p[1]), down) for p in ends)
    return MotionTask(
        name=f"{preset.name}_rest_to_rest",
        start=start,
        goal=goal,
        duration=preset.demo_duration,
        xi=default_xi(arm, start, goal),
    )


def default_task(arm: Arm) -> MotionTask:
    """The task to plan when none is given: a preset's demo task for a preset loaded with gravity
    in its plane (:func:`preset_task`), else the paper's rest-to-rest example."""
    if arm.name in PRESETS and np.any(arm.gravity):
        return preset_task(arm)
    return REST_TO_REST
