"""Motion tasks: start, goal, duration and compensator values, and the two examples of the paper."""

from __future__ import annotations

import math
from dataclasses import dataclass

from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.planner import DEFAULT_ETA, DEFAULT_XI, plan_motion
from passive_arm.trajectory import Plan


@dataclass(frozen=True)
class MotionTask:
    """A state-to-state planning request (Section 4): what :func:`plan_motion` needs but the arm."""

    name: str
    start: LinkState
    goal: LinkState
    duration: float
    xi: tuple[float, float] = DEFAULT_XI
    eta: tuple[float, float] = DEFAULT_ETA

    def plan(self, arm: Arm, branch: int | None = None) -> Plan:
        """Plan this task for ``arm``."""
        return plan_motion(arm, self.start, self.goal, self.duration, self.xi, self.eta, branch)


REST_TO_REST = MotionTask(
    name="rest_to_rest",
    start=LinkState(x=0.5, y=1.0, theta=0.0),
    goal=LinkState(x=1.5, y=2.0, theta=math.radians(45.0)),
    duration=10.0,
)
"""Figs. 1-5 of the paper: (0.5 m, 1 m, 0 deg) to (1.5 m, 2 m, 45 deg) at rest, T = 10 s."""

MOTION_TO_REST = MotionTask(
    name="motion_to_rest",
    start=LinkState(x=1.0, y=1.0, theta=0.0, xd=-0.1, yd=-0.1, thetad=math.radians(30.0)),
    goal=LinkState(x=1.0, y=1.0, theta=math.radians(90.0)),
    duration=10.0,
)
"""Figs. 6-9 of the paper: from (1 m, 1 m, 0 deg) moving at (-0.1, -0.1) m/s, 30 deg/s, to rest."""

PAPER_TASKS: tuple[MotionTask, ...] = (REST_TO_REST, MOTION_TO_REST)

TRACKING_START = LinkState(x=0.5, y=0.9, theta=math.radians(15.0))
"""Section 5: the arm starts off the rest-to-rest plan, at rest at (0.5 m, 0.9 m, 15 deg)."""
