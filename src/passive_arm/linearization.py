"""Exact partial feedback linearization (Section 2.1 of the paper).

For a state (q, qd) and a wanted Cartesian acceleration a of the link-3 base, the actuated torques
that produce exactly that acceleration while the passive joint receives no torque. M(q) comes from
Pinocchio's CRBA, the nonlinear effects and the base Jacobian from Pinocchio: this is the
Schur-complement feedback of Section 2.1 written in joint space, valid for RR, RP, PR and PP pairs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm.kinematics import solve_jacobian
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

    ``values`` are the 23 floats of :func:`measured_values`; the properties give them as arrays:
    ``link`` (6,) is (x, y, theta, xd, yd, thetad) of the passive link in the plane [m, rad, m/s,
    rad/s]; ``J`` (2, 3) the link-3 base Jacobian and ``bias`` (2,) its Jdot qd [m/s^2]; ``M``
    (3, 3) the CRBA inertia matrix and ``h`` (3,) the nonlinear effects.
    """

    values: list[float]

    @property
    def link(self) -> Array:
        return np.array(self.values[:6])

    @property
    def J(self) -> Array:
        return np.array(self.values[6:12]).reshape(2, 3)

    @property
    def bias(self) -> Array:
        return np.array(self.values[12:14])

    @property
    def M(self) -> Array:
        m11, m12, m13, m22, m23, m33 = self.values[14:20]
        return np.array([[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]])

    @property
    def h(self) -> Array:
        return np.array(self.values[20:23])


def measured_values(arm: Arm, q: ArrayLike, qd: ArrayLike, data: pin.Data) -> list[float]:
    """What :class:`Measurement` holds, as 23 plain floats, from one ``computeAllTerms`` pass.

    In order: the link state (x, y, theta, xd, yd, thetad), the base Jacobian J (2, 3) row by
    row, its bias Jdot qd (2), the upper triangle of M (M11, M12, M13, M22, M23, M33) and h (3).
    The controller reads these at every step; :func:`measure` wraps them in arrays.
    """
    model = arm.model
    velocity = np.array(qd, dtype=float)
    pin.computeAllTerms(model, data, arm.configuration(q), velocity)
    joint_id, plane = arm.passive_joint_id, arm.plane
    placement = plane.frame.actInv(data.oMi[joint_id])  # the passive joint in plane coordinates
    x, y, _ = placement.translation.tolist()
    com_x, com_y, _ = placement.act(arm.com_lever).tolist()
    bias = pin.getClassicalAcceleration(model, data, joint_id, pin.LOCAL_WORLD_ALIGNED)
    bx, by, _ = plane.axes.actInv(bias).linear.tolist()
    J = pin.getJointJacobian(model, data, joint_id, pin.LOCAL_WORLD_ALIGNED)
    (j11, j12, j13), (j21, j22, j23), _, _, _, (w1, w2, w3) = (plane.motion_to_plane @ J).tolist()
    qd1, qd2, qd3 = velocity.tolist()
    (m11, m12, m13), (_, m22, m23), (_, _, m33) = data.M.tolist()
    return [
        x, y, math.atan2(com_y - y, com_x - x),
        j11 * qd1 + j12 * qd2 + j13 * qd3, j21 * qd1 + j22 * qd2 + j23 * qd3,
        w1 * qd1 + w2 * qd2 + w3 * qd3,
        j11, j12, j13, j21, j22, j23, bx, by, m11, m12, m13, m22, m23, m33, *data.nle.tolist(),
    ]  # fmt: skip


def measure(arm: Arm, q: ArrayLike, qd: ArrayLike, data: pin.Data | None = None) -> Measurement:
    """Frame kinematics, base Jacobian, M(q) and h(q, qd) of ``arm`` at one state, by Pinocchio."""
    data = data if data is not None else arm.model.createData()
    return Measurement(measured_values(arm, q, qd, data))


def partial_linearization(values: list[float], ax: float, ay: float) -> tuple[float, ...]:
    """(tau1, tau2, qdd1, qdd2, qdd3) for base acceleration (ax, ay) [m/s^2] with tau3 = 0.

    ``values`` are :func:`measured_values`. Solves J_a qdd_a = a - Jdot qd by Cramer's rule, the
    passive row of M qdd + h = (tau, 0) for qdd_3, and the actuated rows for tau. Plain floats:
    the controller calls it at every step.
    """
    j11, j12, _, j21, j22, _, bx, by, m11, m12, m13, m22, m23, m33, h1, h2, h3 = values[6:23]
    qdd1, qdd2 = solve_jacobian(j11, j12, j21, j22, ax - bx, ay - by)
    qdd3 = -(m13 * qdd1 + m23 * qdd2 + h3) / m33
    tau1 = m11 * qdd1 + m12 * qdd2 + m13 * qdd3 + h1
    tau2 = m12 * qdd1 + m22 * qdd2 + m23 * qdd3 + h2
    return tau1, tau2, qdd1, qdd2, qdd3


def base_jacobian(arm: Arm, q: ArrayLike, qd: ArrayLike) -> tuple[Array, Array]:
    """Base Jacobian (2, 3) and bias acceleration Jdot qd (2,) of the link-3 base, by Pinocchio."""
    m = measure(arm, q, qd)
    return m.J, m.bias


def torques_for_acceleration(m: Measurement, a: ArrayLike) -> LinearizingTorques:
    """Actuated torques (2,) giving base acceleration ``a`` (2,) [m/s^2] with tau3 = 0."""
    ax, ay = np.asarray(a, dtype=float).tolist()
    tau1, tau2, *qdd = partial_linearization(m.values, ax, ay)
    return LinearizingTorques(tau=np.array([tau1, tau2]), qdd=np.array(qdd))


def linearizing_torques(arm: Arm, q: ArrayLike, qd: ArrayLike, a: ArrayLike) -> LinearizingTorques:
    """Actuated torques (2,) [N m or N] giving the base acceleration ``a`` [m/s^2], tau3 = 0."""
    return torques_for_acceleration(measure(arm, q, qd), a)
