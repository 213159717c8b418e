"""The joint-torque equation, linear in the arm's parameters (docs/derivations.md, D15).

The rigid-body torques are tau = Y(q, qd, qdd) pi, with pi the 10 inertial parameters of each of
the three moving bodies in Pinocchio's order (``Inertia.toDynamicParameters``: the mass, the first
moment m c, and the inertia about the body's joint frame origin, Ixx, Ixy, Iyy, Ixz, Iyz, Izz);
``pinocchio.computeJointTorqueRegressor`` gives Y. Joint friction adds, for each joint j, the
columns qd_j (viscous b_j) and sign(qd_j) (Coulomb f_j) to row j only.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm._numbers import arm_of, sample_rows
from passive_arm.model import Arm

Array = NDArray[np.float64]

INERTIAL = ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
"""The 10 inertial parameters of a body, in Pinocchio's order (inertia about the joint frame)."""
FRICTION = ("b1", "b2", "b3", "f1", "f2", "f3")
"""The friction parameters: viscous b_j [N m s/rad or N s/m] and Coulomb f_j [N m or N]."""


def parameter_names() -> tuple[str, ...]:
    """The 30 inertial parameters' names, ``m_1`` .. ``Izz_3`` (body 3 the passive link)."""
    return tuple(f"{name}_{body}" for body in (1, 2, 3) for name in INERTIAL)


def inertial_parameters(arm: Arm) -> Array:
    """The arm's 30 inertial parameters (3 bodies x :data:`INERTIAL`) as Pinocchio holds them."""
    model = arm_of(arm).model
    return np.concatenate([model.inertias[j].toDynamicParameters() for j in range(1, 4)])


def body_inertias(parameters: ArrayLike) -> tuple[pin.Inertia, pin.Inertia, pin.Inertia]:
    """The three bodies' Pinocchio inertias of 30 inertial parameters."""
    values = np.asarray(parameters, dtype=float).reshape(3, 10)
    a, b, c = (pin.Inertia.FromDynamicParameters(row) for row in values)
    return a, b, c


def torque_regressor(arm: Arm, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
    """Y (N, 3, 30) with tau_k = Y_k pi at each sample k of (q, qd, qdd) (N, 3), by
    ``pinocchio.computeJointTorqueRegressor`` (gravity included, no friction)."""
    arm = arm_of(arm)
    positions = sample_rows("q", q, 3)
    velocity = sample_rows("qd", qd, 3, len(positions))
    acceleration = sample_rows("qdd", qdd, 3, len(positions))
    config = arm.configuration(positions)
    model, data = arm.model, arm.model.createData()
    out = np.empty((len(positions), 3, 30))
    regressor = pin.computeJointTorqueRegressor
    for k in range(len(positions)):
        out[k] = regressor(model, data, config[k], velocity[k], acceleration[k])
    return out


def friction_regressor(qd: ArrayLike) -> Array:
    """The friction columns (N, 3, 6) at velocities ``qd`` (N, 3): row j holds qd_j under b_j and
    sign(qd_j) under f_j, so that the friction torque -b qd - f sign(qd) moves to the left as
    tau + tau_f = Y pi, i.e. tau = Y pi + F (b, f)."""
    velocity = np.asarray(qd, dtype=float)
    out = np.zeros((len(velocity), 3, 6))
    joints = np.arange(3)
    out[:, joints, joints] = velocity
    out[:, joints, joints + 3] = np.sign(velocity)
    return out
