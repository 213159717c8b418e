"""The multi-phase planner of Arai et al. that the paper compares against.

Three maneuvers, each from rest to rest: translate the passive link along its axis until its centre
of percussion reaches the point c where the start and goal link lines meet, rotate the link about
its CP (which stays at c), then translate along the new axis to the goal. Along-axis accelerations
and rotations about the CP are exactly the motions that need no passive torque, so each phase can
follow any rest-to-rest profile; here the degree-7 one, with phase durations in proportion to the
square root of each phase's travel.
"""

from __future__ import annotations

import math
import time

import numpy as np

from passive_arm.angles import wrap_angle
from passive_arm.baselines.motion import (
    BaselineMotion,
    LinkTrajectory,
    rest_to_rest_profile,
    to_joints,
)
from passive_arm.exceptions import BaselineTaskError
from passive_arm.flat import LinkState
from passive_arm.model import Arm

_NAME = "Arai et al. (3 phases)"


def arai_plan(
    arm: Arm, start: LinkState, goal: LinkState, duration: float, samples: int = 3001
) -> BaselineMotion:
    """Translation, rotation about the CP, translation: ``duration`` [s] in all, rest to rest."""
    begin = time.perf_counter()
    if any((start.xd, start.yd, start.thetad, goal.xd, goal.yd, goal.thetad)):
        raise BaselineTaskError(_NAME, "its maneuvers go from rest to rest; give rest states")
    K = arm.K
    e_s = np.array([math.cos(start.theta), math.sin(start.theta)])
    e_g = np.array([math.cos(goal.theta), math.sin(goal.theta)])
    cp_s = np.array([start.x, start.y]) + K * e_s
    cp_g = np.array([goal.x, goal.y]) + K * e_g
    A = np.column_stack([e_s, -e_g])
    if abs(np.linalg.det(A)) < 1e-9:
        raise BaselineTaskError(
            _NAME,
            "start and goal links are parallel: the lines meet nowhere to rotate; turn the goal "
            "link, or plan the motion with plan_motion",
        )
    s, u = np.linalg.solve(A, cp_g - cp_s)
    c = cp_s + s * e_s
    turn = wrap_angle(goal.theta - start.theta)
    travel = np.array([abs(s), abs(turn) * K, abs(u)])
    durations = duration * np.sqrt(travel) / np.sum(np.sqrt(travel))
    pieces = []
    n = max(3, samples // 3)
    offset = 0.0
    for phase, T in enumerate(durations):
        lam = np.linspace(0.0, 1.0, n)
        sigma, dsigma, ddsigma = rest_to_rest_profile(lam)
        if phase == 1:
            theta = start.theta + turn * sigma
            thetad, thetadd = turn * dsigma / T, turn * ddsigma / T**2
            e = np.column_stack([np.cos(theta), np.sin(theta)])
            nrm = np.column_stack([-np.sin(theta), np.cos(theta)])
            p = c - K * e
            pd = -K * thetad[:, None] * nrm
            pdd = -K * (thetadd[:, None] * nrm - (thetad**2)[:, None] * e)
        else:
            cp_from, cp_to, angle = (cp_s, c, start.theta) if phase == 0 else (c, cp_g, goal.theta)
            e0 = np.array([math.cos(angle), math.sin(angle)])
            d = cp_to - cp_from
            p = (cp_from - K * e0) + sigma[:, None] * d
            pd, pdd = dsigma[:, None] * d / T, ddsigma[:, None] * d / T**2
            theta = np.full(n, angle if phase == 0 else start.theta + turn)
            thetad = thetadd = np.zeros(n)
        pieces.append((offset + lam * T, p, pd, pdd, theta, thetad, thetadd))
        offset += T
    t, p, pd, pdd, theta, thetad, thetadd = (
        np.concatenate([piece[k] for piece in pieces]) for k in range(7)
    )
    link = LinkTrajectory(t, p, pd, pdd, theta, thetad, thetadd, stops=2)
    joints, tau = to_joints(arm, link)
    return BaselineMotion(_NAME, link, joints, tau, time.perf_counter() - begin)
