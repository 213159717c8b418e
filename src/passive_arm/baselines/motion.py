"""A passive-link motion given by samples, turned into joints and RNEA torques like a plan."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from passive_arm import kinematics
from passive_arm.angles import continuous_angles, whole_turns, wrap_angle
from passive_arm.dynamics import inverse_dynamics
from passive_arm.exceptions import WorkspaceError
from passive_arm.model import Arm
from passive_arm.trajectory import JointMotion, select_branch

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LinkTrajectory:
    """Samples (N,) of the link-3 base position, velocity, acceleration (N, 2) and of theta with
    its rates, at increasing times; ``stops`` counts the intermediate rests."""

    t: Array
    p: Array
    pd: Array
    pdd: Array
    theta: Array
    thetad: Array
    thetadd: Array
    stops: int = 0


@dataclass(frozen=True)
class BaselineMotion:
    """A baseline's motion on a task: the link trajectory, the joints and the RNEA torques."""

    name: str
    link: LinkTrajectory
    joints: JointMotion
    tau: Array
    planning_time: float

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(self.link.t[-1] - self.link.t[0])


def to_joints(arm: Arm, link: LinkTrajectory, branch: int = 1) -> tuple[JointMotion, Array]:
    """Joint motion (continuous angles) and RNEA torques (N, 3) of a sampled link trajectory."""
    ik = kinematics.solve_positions(arm, link.p)
    if not ik.reachable.all():
        k = int(np.argmin(ik.reachable))
        raise WorkspaceError(f"at t = {link.t[k]:.4g} s", link.p[k], "beyond the reach")
    qa, _ = select_branch(ik, branch)
    qa = qa.copy()
    for k in range(2):
        if arm.joint_types[k] == "R":
            qa[:, k] = continuous_angles(qa[:, k], wrap_angle(float(qa[0, k])))
    q, qd, qdd = kinematics.joint_motion(
        arm, qa, link.pd, link.pdd, link.theta, link.thetad, link.thetadd
    )
    q[:, 2] += whole_turns(float(q[0, 2]), 0.0)
    return JointMotion(q, qd, qdd), inverse_dynamics(arm, q, qd, qdd)


def rest_to_rest_profile(lam: Array) -> tuple[Array, Array, Array]:
    """sigma(lambda) = 35 l^4 - 84 l^5 + 70 l^6 - 20 l^7 and its first two derivatives in lambda:
    the degree-7 rest-to-rest profile (zero velocity, acceleration and jerk at both ends)."""
    s = lam**4 * (35 - 84 * lam + 70 * lam**2 - 20 * lam**3)
    ds = 140 * lam**3 * (1 - lam) ** 3
    dds = 420 * lam**2 * (1 - lam) ** 2 * (1 - 2 * lam)
    return s, ds, dds
