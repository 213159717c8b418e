"""Exact partial feedback linearization (Section 2.1 of the paper).

For a state (q, qd) and a wanted Cartesian acceleration a of the link-3 base, the actuated torques
that produce exactly that acceleration while the passive joint receives no torque. M(q) comes from
Pinocchio's CRBA, the nonlinear effects and the base Jacobian from Pinocchio: this is the
Schur-complement feedback of Section 2.1 written in joint space, valid for RR, RP, PR and PP pairs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics
from passive_arm._numbers import arm_of, vector
from passive_arm.dynamics import default_threads
from passive_arm.flat import Real
from passive_arm.kinematics import solve_jacobian
from passive_arm.model import Arm

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LinearizingTorques:
    """Result of :func:`linearizing_torques`: actuated torques (2,) and the joint accelerations (3,)
    they produce, with the passive joint torque-free."""

    tau: Array
    qdd: Array


class Measurement(NamedTuple):
    """What feedback needs at one state (q, qd), from one pass of Pinocchio, as plain floats.

    The passive link's state in the plane (x, y, theta, xd, yd, thetad) [m, rad, m/s, rad/s]; the
    link-3 base Jacobian J (2, 3) entry by entry and its bias Jdot qd (bx, by) [m/s^2]; the upper
    triangle of the CRBA inertia matrix M and the nonlinear effects h. The properties give the
    same as arrays. A named tuple: the controller builds one at every control step.
    """

    x: float
    y: float
    theta: float
    xd: float
    yd: float
    thetad: float
    j11: float
    j12: float
    j13: float
    j21: float
    j22: float
    j23: float
    bx: float
    by: float
    m11: float
    m12: float
    m13: float
    m22: float
    m23: float
    m33: float
    h1: float
    h2: float
    h3: float

    @property
    def link(self) -> Array:
        """(x, y, theta, xd, yd, thetad) (6,)."""
        return np.array(self[:6])

    @property
    def J(self) -> Array:
        """The link-3 base Jacobian (2, 3)."""
        return np.array(self[6:12]).reshape(2, 3)

    @property
    def bias(self) -> Array:
        """Jdot qd (2,) [m/s^2]."""
        return np.array([self.bx, self.by])

    @property
    def M(self) -> Array:
        """The joint-space inertia matrix (3, 3)."""
        m11, m12, m13, m22, m23, m33 = self.m11, self.m12, self.m13, self.m22, self.m23, self.m33
        return np.array([[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]])

    @property
    def h(self) -> Array:
        """The nonlinear effects h(q, qd) (3,)."""
        return np.array([self.h1, self.h2, self.h3])


def measure(arm: Arm, q: ArrayLike, qd: ArrayLike, data: pin.Data | None = None) -> Measurement:
    """Frame kinematics, base Jacobian, M(q) and h(q, qd) of ``arm`` at one state, from one
    ``computeAllTerms`` pass (``data``: the caller's own Pinocchio data, made if not given).

    ``q`` and ``qd`` (3,) each; anything else raises
    :class:`~passive_arm.exceptions.InvalidShapeError`. The controllers call
    it at every step with lists or arrays of three: only other inputs pay for the full check.
    """
    if not (isinstance(q, list) and isinstance(qd, list) and len(q) == len(qd) == 3) and not (
        _is_three(q) and _is_three(qd)
    ):
        q, qd = vector("q", q, 3), vector("qd", qd, 3)
    model = arm.model
    data = data if data is not None else model.createData()
    try:
        velocity = np.array(qd, dtype=float)
        configuration = arm.configuration(q)
    except (TypeError, ValueError):  # three entries that are not numbers: the checked error
        q, qd = vector("q", q, 3), vector("qd", qd, 3)
        velocity, configuration = qd, arm.configuration(q)
    pin.computeAllTerms(model, data, configuration, velocity)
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
    h1, h2, h3 = data.nle.tolist()
    return Measurement(
        x, y, math.atan2(com_y - y, com_x - x),
        j11 * qd1 + j12 * qd2 + j13 * qd3, j21 * qd1 + j22 * qd2 + j23 * qd3,
        w1 * qd1 + w2 * qd2 + w3 * qd3,
        j11, j12, j13, j21, j22, j23, bx, by, m11, m12, m13, m22, m23, m33, h1, h2, h3,
    )  # fmt: skip


def _is_three(value: object) -> bool:
    """The shapes the simulation loops pass: a list or an array of three."""
    if type(value) is list:
        return len(value) == 3
    return isinstance(value, np.ndarray) and value.shape == (3,)


def partial_linearization(m: Measurement, ax: float, ay: float) -> tuple[float, ...]:
    """(tau1, tau2, qdd1, qdd2, qdd3) for base acceleration (ax, ay) [m/s^2] with tau3 = 0
    (docs/derivations.md, D2).

    Solves J_a qdd_a = a - Jdot qd by Cramer's rule, the
    passive row of M qdd + h = (tau, 0) for qdd_3, and the actuated rows for tau. Plain floats:
    the controller calls it at every step.
    """
    # one destructuring in the fields' order (cheaper than 16 attribute reads at every step)
    _, _, _, _, _, _, j11, j12, _, j21, j22, _, bx, by, m11, m12, m13, m22, m23, m33, h1, h2, h3 = m
    qdd1, qdd2 = solve_jacobian(j11, j12, j21, j22, ax - bx, ay - by)
    r1, r2, r3 = (
        m11 * qdd1 + m12 * qdd2 + h1,
        m12 * qdd1 + m22 * qdd2 + h2,
        m13 * qdd1 + m23 * qdd2 + h3,
    )
    tau1, tau2, qdd3 = passive_row(r1, r2, r3, m13, m23, m33)
    return tau1, tau2, qdd1, qdd2, qdd3


def passive_row(r1: Real, r2: Real, r3: Real, c1: Real, c2: Real, c3: Real) -> tuple[Real, ...]:
    """(tau1, tau2, qdd3) with zero passive torque, from r = M(q) (qdd1, qdd2, 0) + h(q, qd) and
    c = M's third column: qdd3 solves the passive row r3 + c3 qdd3 = 0 and the actuated rows give
    tau = (r1, r2) + (c1, c2) qdd3 (D2). Floats (one run, from CRBA) or arrays (a batch, from
    RNEA)."""
    qdd3 = -r3 / c3
    return r1 + c1 * qdd3, r2 + c2 * qdd3, qdd3


class BatchLinearization:
    """The measurement and the partial linearization (D2) of B runs at once: the link's state from
    the planar kinematics (:mod:`passive_arm.kinematics`), and the torques from one batched RNEA
    over 2B samples: r = M (qdd1, qdd2, 0) + h and r + M's third column (RNEA is affine in the
    acceleration), which :func:`passive_row` solves."""

    def __init__(self, arm: Arm, runs: int, threads: int | None = None) -> None:
        self.arm = arm
        self.threads = default_threads(runs * 10) if threads is None else threads
        self.pool = arm.model_pool(self.threads)
        self._accelerations = np.zeros((2 * runs, 3))
        self._accelerations[runs:, 2] = 1.0
        self._configurations = np.zeros((2 * runs, arm.model.nq))
        self._velocities = np.zeros((2 * runs, 3))

    def measure(self, q: Array, qd: Array) -> tuple[kinematics.BaseFrame, Any]:
        """The base frame and the :class:`~passive_arm.controllers.law.LinkMeasurement` fields
        (x, y, cos, sin of theta, xd, yd, thetad) of the runs (arrays (B,))."""
        arm = self.arm
        q1, q2, qd1, qd2 = q[:, 0], q[:, 1], qd[:, 0], qd[:, 1]
        frame = kinematics.base_frame(arm, q1, q2)
        theta = kinematics.link_angle(arm, q)
        link = LinkArrays(
            frame.px, frame.py, np.cos(theta), np.sin(theta),
            frame.j11 * qd1 + frame.j12 * qd2, frame.j21 * qd1 + frame.j22 * qd2,
            kinematics.link_rate(arm, qd),
        )  # fmt: skip
        return frame, link

    def torques(
        self, q: Array, qd: Array, frame: kinematics.BaseFrame, ax: Array, ay: Array
    ) -> Array:
        """The actuated torques (B, 2) giving base accelerations (ax, ay) with zero passive
        torque."""
        n = len(q)
        qdd1, qdd2 = kinematics.actuated_accelerations(self.arm, frame, qd[:, 0], qd[:, 1], ax, ay)
        self._accelerations[:n, 0] = self._accelerations[n:, 0] = qdd1
        self._accelerations[:n, 1] = self._accelerations[n:, 1] = qdd2
        self._configurations[:n] = self._configurations[n:] = self.arm.configuration(q)
        self._velocities[:n] = self._velocities[n:] = qd
        out = pin.rneaInParallel(
            self.threads, self.pool, self._configurations.T, self._velocities.T,
            self._accelerations.T,
        )  # fmt: skip
        rows = np.asarray(out).reshape(3, -1)
        r, column = rows[:, :n], rows[:, n:] - rows[:, :n]
        tau1, tau2, _ = passive_row(r[0], r[1], r[2], column[0], column[1], column[2])
        return np.stack([tau1, tau2], axis=-1)


class LinkArrays(NamedTuple):
    """The passive link's state of B runs (the fields of the law's ``LinkMeasurement``)."""

    x: Array
    y: Array
    c: Array
    s: Array
    xd: Array
    yd: Array
    thetad: Array


def base_jacobian(arm: Arm, q: ArrayLike, qd: ArrayLike) -> tuple[Array, Array]:
    """Base Jacobian (2, 3) and bias acceleration Jdot qd (2,) of the link-3 base, by Pinocchio."""
    m = measure(arm_of(arm), q, qd)
    return m.J, m.bias


def torques_for_acceleration(m: Measurement, a: ArrayLike) -> LinearizingTorques:
    """Actuated torques (2,) giving base acceleration ``a`` (2,) [m/s^2] with tau3 = 0."""
    ax, ay = vector("a", a, 2, "the link-3 base acceleration (ax, ay) [m/s^2]").tolist()
    tau1, tau2, *qdd = partial_linearization(m, ax, ay)
    return LinearizingTorques(tau=np.array([tau1, tau2]), qdd=np.array(qdd))


def linearizing_torques(arm: Arm, q: ArrayLike, qd: ArrayLike, a: ArrayLike) -> LinearizingTorques:
    """Actuated torques (2,) [N m or N] giving the base acceleration ``a`` [m/s^2], tau3 = 0."""
    return torques_for_acceleration(measure(arm_of(arm), q, qd), a)
