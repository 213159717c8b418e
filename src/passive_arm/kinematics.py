"""Vectorized planar kinematics of the actuated pair, and its inverse.

The chain is described by the joint twists that :func:`passive_arm.model.load_arm` reads off
Pinocchio's world Jacobian at the zero configuration (product of exponentials): the link-3 base is
``p(q1, q2) = exp(xi1 q1) exp(xi2 q2) p0``. Every function works on arrays of samples at once, so
that a whole trajectory is inverted without a Python loop; the tests check each one against
Pinocchio's frame kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from passive_arm.model import Arm, Twist2

Array = NDArray[np.float64]

_J = np.array([[0.0, -1.0], [1.0, 0.0]])


def _rotate(angle: Array, points: Array) -> Array:
    c, s = np.cos(angle), np.sin(angle)
    out = np.empty(np.broadcast_shapes(points.shape, (*np.shape(angle), 2)))
    out[..., 0] = c * points[..., 0] - s * points[..., 1]
    out[..., 1] = s * points[..., 0] + c * points[..., 1]
    return out


def _perp(vectors: Array) -> Array:
    """J v: the vectors rotated by +90 deg."""
    out = np.empty(np.shape(vectors))
    out[..., 0] = -vectors[..., 0 + 1]
    out[..., 1] = vectors[..., 0]
    return out


def _cross(a: Array, b: Array) -> Array:
    return np.asarray(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])


def _centre(twist: Twist2) -> Array:
    """Fixed point of a revolute twist: v + omega J c = 0."""
    return np.asarray(_J @ twist.v / twist.omega)


def _apply(twist: Twist2, q: Array, points: Array) -> Array:
    """exp(twist q) applied to points (N, 2)."""
    if twist.omega == 0.0:
        return points + q[..., None] * twist.v
    c = _centre(twist)
    return c + _rotate(twist.omega * q, points - c)


def base_position(arm: Arm, qa: Array) -> Array:
    """Link-3 base positions (N, 2) [m] for actuated coordinates qa (N, 2)."""
    t1, t2, _ = arm.twists
    p0 = np.broadcast_to(arm.base_position_zero, qa.shape)
    return _apply(t1, qa[..., 0], _apply(t2, qa[..., 1], p0))


def _second_twist(arm: Arm, q1: Array) -> tuple[Array, Array, Array]:
    """Joint 2's twist after joint 1 moved by q1: (v2', origin t1 of exp(xi1 q1), R(q1) v2)."""
    t1, t2, _ = arm.twists
    t_1 = _apply(t1, q1, np.zeros((*q1.shape, 2)))
    turned = _rotate(t1.omega * q1, np.broadcast_to(t2.v, (*q1.shape, 2)))
    return turned - t2.omega * _perp(t_1), t_1, turned


def _columns(arm: Arm, q1: Array, p: Array) -> tuple[Array, Array]:
    """The Jacobian's columns (N, 2) at actuated coordinates with first entry q1, base at p."""
    t1, t2, _ = arm.twists
    v2, _, _ = _second_twist(arm, q1)
    return t1.v + t1.omega * _perp(p), v2 + t2.omega * _perp(p)


def jacobian(arm: Arm, qa: Array, p: Array | None = None) -> Array:
    """Jacobian dp/dqa (N, 2, 2) of the link-3 base position [m/rad or 1].

    ``p``, the base position at qa, saves its computation when it is known.
    """
    p = base_position(arm, qa) if p is None else p
    return np.stack(_columns(arm, qa[..., 0], p), axis=-1)


def bias_acceleration(arm: Arm, qa: Array, qda: Array, p: Array | None = None) -> Array:
    """Jdot(qa, qda) qda (N, 2) [m/s^2]: the base acceleration at zero joint acceleration."""
    t1, t2, _ = arm.twists
    p = base_position(arm, qa) if p is None else p
    col1, col2 = _columns(arm, qa[..., 0], p)
    pd = col1 * qda[..., 0:1] + col2 * qda[..., 1:2]
    _, t_1, turned = _second_twist(arm, qa[..., 0])
    t_1_dot = (t1.v + t1.omega * _perp(t_1)) * qda[..., 0:1]
    v2_dot = t1.omega * qda[..., 0:1] * _perp(turned) - t2.omega * _perp(t_1_dot)
    return np.asarray(
        t1.omega * _perp(pd) * qda[..., 0:1] + (v2_dot + t2.omega * _perp(pd)) * qda[..., 1:2]
    )


def link_angle(arm: Arm, q: Array) -> Array:
    """Angle theta [rad] of the passive link (line joint -> centre of mass) in the plane."""
    t1, t2, t3 = arm.twists
    return np.asarray(
        arm.theta_zero + t1.omega * q[..., 0] + t2.omega * q[..., 1] + t3.omega * q[..., 2]
    )


def cp_position(arm: Arm, q: Array) -> Array:
    """Centre of percussion (..., 2) [m] of the passive link at joints q (..., 3), eq. (4)."""
    theta = link_angle(arm, q)
    offset = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    return np.asarray(base_position(arm, q[..., :2]) + arm.K * offset)


def link_rate(arm: Arm, qd: Array) -> Array:
    """Angular rate theta_dot [rad/s] of the passive link from joint velocities (..., 3)."""
    t1, t2, t3 = arm.twists
    return np.asarray(t1.omega * qd[..., 0] + t2.omega * qd[..., 1] + t3.omega * qd[..., 2])


@dataclass(frozen=True)
class InverseKinematics:
    """Both solutions of the actuated pair for a set of base positions.

    ``candidates`` (2, N, 2) holds the two roots (equal for a PP pair), ``reachable`` (N,) marks the
    positions the pair can reach at all, and ``det`` (2, N) the Jacobian determinant of each root;
    its sign labels the branch and does not change along a motion that avoids arm singularities.
    """

    candidates: Array
    reachable: NDArray[np.bool_]
    det: Array
    conditioning: Array


def solve_positions(arm: Arm, p: Array) -> InverseKinematics:
    """Closed-form inverse kinematics of the actuated pair for base positions p (N, 2) [m]."""
    t1, t2, _ = arm.twists
    p0 = arm.base_position_zero
    n = p.shape[0]
    if t1.omega == 0.0 and t2.omega == 0.0:
        A = np.column_stack([t1.v, t2.v])
        qa = np.linalg.solve(A, (p - p0).T).T
        roots = np.stack([qa, qa])
        reachable = np.ones(n, dtype=bool)
    elif t1.omega != 0.0 and t2.omega != 0.0:
        c1, c2 = _centre(t1), _centre(t2)
        a, b = c2 - c1, p0 - c2
        r = np.linalg.norm(p - c1, axis=-1)
        cos_arg = (r**2 - a @ a - b @ b) / (2.0 * np.linalg.norm(a) * np.linalg.norm(b))
        reachable = np.abs(cos_arg) <= 1.0
        spread = np.arccos(np.clip(cos_arg, -1.0, 1.0))
        offset = np.arctan2(a[1], a[0]) - np.arctan2(b[1], b[0])
        roots_list = []
        for sign in (1.0, -1.0):
            phi = offset + sign * spread
            elbow = a + _rotate(phi, np.broadcast_to(b, (n, 2)))
            d = p - c1
            q1 = (np.arctan2(d[:, 1], d[:, 0]) - np.arctan2(elbow[:, 1], elbow[:, 0])) / t1.omega
            roots_list.append(np.column_stack([q1, phi / t2.omega]))
        roots = np.stack(roots_list)
    elif t1.omega != 0.0:
        c1 = _centre(t1)
        b = p0 - c1
        r2 = np.sum((p - c1) ** 2, axis=-1)
        bv = b @ t2.v
        disc = bv**2 - b @ b + r2
        reachable = disc >= 0.0
        roots_list = []
        for sign in (1.0, -1.0):
            q2 = -bv + sign * np.sqrt(np.maximum(disc, 0.0))
            arm_vec = b + q2[:, None] * t2.v
            d = p - c1
            q1 = (
                np.arctan2(d[:, 1], d[:, 0]) - np.arctan2(arm_vec[:, 1], arm_vec[:, 0])
            ) / t1.omega
            roots_list.append(np.column_stack([q1, q2]))
        roots = np.stack(roots_list)
    else:
        c2 = _centre(t2)
        b = p0 - c2
        d = p - c2
        dv = d @ t1.v
        disc = dv**2 - np.sum(d**2, axis=-1) + b @ b
        reachable = disc >= 0.0
        roots_list = []
        for sign in (1.0, -1.0):
            q1 = dv + sign * np.sqrt(np.maximum(disc, 0.0))
            e = d - q1[:, None] * t1.v
            phi = np.arctan2(e[:, 1], e[:, 0]) - np.arctan2(b[1], b[0])
            roots_list.append(np.column_stack([q1, phi / t2.omega]))
        roots = np.stack(roots_list)
    roots = np.stack([_wrap_revolute(arm, r) for r in roots])
    col1, col2 = _columns(arm, roots[..., 0], np.broadcast_to(p, roots.shape))
    det = _cross(col1, col2)
    norms = np.linalg.norm(col1, axis=-1) * np.linalg.norm(col2, axis=-1)
    conditioning = np.abs(det) / np.maximum(norms, 1e-300)
    return InverseKinematics(roots, reachable, det, conditioning)


def _wrap_revolute(arm: Arm, qa: Array) -> Array:
    wrapped = qa.copy()
    for k in range(2):
        if arm.joint_types[k] == "R":
            wrapped[:, k] = np.remainder(qa[:, k] + np.pi, 2.0 * np.pi) - np.pi
    return wrapped


def actuated_rates(
    arm: Arm, qa: Array, pd: Array, pdd: Array, p: Array | None = None
) -> tuple[Array, Array]:
    """Actuated joint velocities and accelerations (N, 2) from base velocity and acceleration.

    qd = J^-1 pd and qdd = J^-1 (pdd - Jdot qd), with J from :func:`jacobian`; ``p``, the base
    positions at qa, saves their computation when known.
    """
    p = base_position(arm, qa) if p is None else p
    col1, col2 = _columns(arm, qa[..., 0], p)
    det = _cross(col1, col2)[..., None]

    def solve(rhs: Array) -> Array:  # Cramer's rule for the 2x2 systems
        return (
            np.concatenate([_cross(rhs, col2)[..., None], _cross(col1, rhs)[..., None]], -1) / det
        )

    qda = solve(pd)
    qdda = solve(pdd - bias_acceleration(arm, qa, qda, p))
    return np.asarray(qda, dtype=np.float64), np.asarray(qdda, dtype=np.float64)


def joint_motion(
    arm: Arm,
    qa: Array,
    pd: Array,
    pdd: Array,
    theta: Array,
    thetad: Array,
    thetadd: Array,
    p: Array | None = None,
) -> tuple[Array, Array, Array]:
    """Joint coordinates, velocities and accelerations (N, 3) of a passive-link motion.

    ``qa`` (N, 2) are the actuated coordinates already solved for the base positions ``p``
    (computed when not given), ``pd`` and ``pdd`` the base velocity and acceleration, theta and
    its rates the link's angle [rad].
    """
    qda, qdda = actuated_rates(arm, qa, pd, pdd, p)
    t1, t2, t3 = arm.twists
    q3 = (theta - arm.theta_zero - t1.omega * qa[:, 0] - t2.omega * qa[:, 1]) / t3.omega
    qd3 = (thetad - t1.omega * qda[:, 0] - t2.omega * qda[:, 1]) / t3.omega
    qdd3 = (thetadd - t1.omega * qdda[:, 0] - t2.omega * qdda[:, 1]) / t3.omega
    return (
        np.column_stack([qa, q3]),
        np.column_stack([qda, qd3]),
        np.column_stack([qdda, qdd3]),
    )


def joint_positions(arm: Arm, x: float, y: float, theta: float, branch: int) -> Array:
    """Joint coordinates (3,) putting the link-3 base at (x, y) [m] with link angle theta [rad].

    ``branch`` is the sign of the actuated Jacobian's determinant. Raises ``ValueError`` if the
    point is out of reach or no root has that sign.
    """
    ik = solve_positions(arm, np.array([[x, y]]))
    roots = [k for k in range(2) if np.sign(ik.det[k, 0]) == branch]
    if not ik.reachable[0] or not roots:
        raise ValueError(f"({x:g}, {y:g}) m cannot be reached on branch {branch:+d}")
    qa = ik.candidates[roots[0], 0]
    t1, t2, t3 = arm.twists
    q3 = (theta - arm.theta_zero - t1.omega * qa[0] - t2.omega * qa[1]) / t3.omega
    return np.array([qa[0], qa[1], np.angle(np.exp(1j * q3))])
