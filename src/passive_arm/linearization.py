"""Exact partial feedback linearization (Section 2.1 of the paper).

For a state (q, qd) and a wanted Cartesian acceleration a of the link-3 base, the actuated torques
that produce exactly that acceleration while the passive joint receives no torque. M(q) comes from
Pinocchio's CRBA, the nonlinear effects and the base Jacobian from Pinocchio: this is the
Schur-complement feedback of Section 2.1 written in joint space, valid for RR, RP, PR and PP pairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm.model import Arm

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LinearizingTorques:
    """Result of :func:`linearizing_torques`: actuated torques (2,) and the joint accelerations (3,)
    they produce, with the passive joint torque-free."""

    tau: Array
    qdd: Array


@dataclass(frozen=True)
class Measurement:
    """What feedback needs at one state (q, qd), from one pass of Pinocchio.

    ``link`` (6,) is (x, y, theta, xd, yd, thetad) of the passive link in the plane [m, rad, m/s,
    rad/s]; ``J`` (2, 3) the link-3 base Jacobian and ``bias`` (2,) its Jdot qd [m/s^2]; ``M``
    (3, 3) the CRBA inertia matrix and ``h`` (3,) the nonlinear effects.
    """

    link: Array
    J: Array
    bias: Array
    M: Array
    h: Array


def measure(arm: Arm, q: ArrayLike, qd: ArrayLike, data: pin.Data | None = None) -> Measurement:
    """Frame kinematics, base Jacobian, M(q) and h(q, qd) of ``arm`` at one state, by Pinocchio."""
    model = arm.model
    data = data if data is not None else model.createData()
    config = arm.configuration(q)
    velocity = np.asarray(qd, dtype=float)
    joint_id = arm.passive_joint_id
    plane = arm.plane
    pin.forwardKinematics(model, data, config, velocity, np.zeros(model.nv))
    base, theta = arm.pose_in(data)
    base_velocity, thetad = arm.velocity_in(data)
    bias = pin.getClassicalAcceleration(model, data, joint_id, pin.LOCAL_WORLD_ALIGNED).linear
    pin.computeJointJacobians(model, data, config)
    J = pin.getJointJacobian(model, data, joint_id, pin.LOCAL_WORLD_ALIGNED)[:3]
    M = pin.crba(model, data, config)
    h = pin.nonLinearEffects(model, data, config, velocity)
    link = np.array([base[0], base[1], theta, base_velocity[0], base_velocity[1], thetad])
    return Measurement(
        link=link,
        J=plane.vector_to_plane(np.asarray(J).T).T,
        bias=plane.vector_to_plane(bias),
        M=np.triu(M) + np.triu(M, 1).T,
        h=np.array(h),
    )


def base_jacobian(arm: Arm, q: ArrayLike, qd: ArrayLike) -> tuple[Array, Array]:
    """Base Jacobian (2, 3) and bias acceleration Jdot qd (2,) of the link-3 base, by Pinocchio."""
    m = measure(arm, q, qd)
    return m.J, m.bias


def torques_for_acceleration(m: Measurement, a: ArrayLike) -> LinearizingTorques:
    """Actuated torques (2,) giving base acceleration ``a`` (2,) [m/s^2] with tau3 = 0.

    Solves J_a qdd_a = a - Jdot qd for the actuated accelerations, the passive row of
    M qdd + h = (tau, 0) for qdd_3, and the actuated rows for tau.
    """
    qdd_a = np.linalg.solve(m.J[:, :2], np.asarray(a, dtype=float) - m.bias)
    qdd_3 = -(m.M[2, :2] @ qdd_a + m.h[2]) / m.M[2, 2]
    qdd = np.array([qdd_a[0], qdd_a[1], qdd_3])
    return LinearizingTorques(tau=m.M[:2] @ qdd + m.h[:2], qdd=qdd)


def linearizing_torques(arm: Arm, q: ArrayLike, qd: ArrayLike, a: ArrayLike) -> LinearizingTorques:
    """Actuated torques (2,) [N m or N] giving the base acceleration ``a`` [m/s^2], tau3 = 0."""
    return torques_for_acceleration(measure(arm, q, qd), a)
