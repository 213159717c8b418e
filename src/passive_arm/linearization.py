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


def base_jacobian(arm: Arm, q: ArrayLike, qd: ArrayLike) -> tuple[Array, Array]:
    """Base Jacobian (2, 3) and bias acceleration Jdot qd (2,) of the link-3 base, by Pinocchio."""
    model, data = arm.model, arm.model.createData()
    config = arm.configuration(q)
    velocity = np.asarray(qd, dtype=float)
    pin.forwardKinematics(model, data, config, velocity, np.zeros(model.nv))
    joint_id = arm.passive_joint_id
    bias = pin.getClassicalAcceleration(model, data, joint_id, pin.LOCAL_WORLD_ALIGNED).linear
    pin.computeJointJacobians(model, data, config)
    J = pin.getJointJacobian(model, data, joint_id, pin.LOCAL_WORLD_ALIGNED)[:3]
    return arm.plane.vector_to_plane(np.asarray(J).T).T, arm.plane.vector_to_plane(bias)


def linearizing_torques(arm: Arm, q: ArrayLike, qd: ArrayLike, a: ArrayLike) -> LinearizingTorques:
    """Actuated torques (2,) [N m or N] giving base acceleration ``a`` (2,) [m/s^2] with tau3 = 0.

    Solves J_a qdd_a = a - Jdot qd for the actuated accelerations, the passive row of
    M qdd + h = (tau, 0) for qdd_3, and the actuated rows for tau.
    """
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    J, bias = base_jacobian(arm, q, qd)
    M = arm.mass_matrix(q)
    h = arm.nonlinear_effects(q, qd)
    qdd_a = np.linalg.solve(J[:, :2], np.asarray(a, dtype=float) - bias)
    qdd_3 = -(M[2, :2] @ qdd_a + h[2]) / M[2, 2]
    qdd = np.array([qdd_a[0], qdd_a[1], qdd_3])
    tau = M[:2] @ qdd + h[:2]
    return LinearizingTorques(tau=tau, qdd=qdd)
