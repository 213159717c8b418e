"""Vectorized planar kinematics of the actuated pair, and its inverse.

The chain is described by the joint twists that :func:`passive_arm.model.load_arm` reads off
Pinocchio's world Jacobian at the zero configuration (product of exponentials): the link-3 base is
``p(q1, q2) = exp(xi1 q1) exp(xi2 q2) p0``. Every function works on arrays of samples at once, so
that a whole trajectory is inverted without a Python loop; the tests check each one against
Pinocchio's frame kinematics. The forward map is written component by component
(:func:`base_frame`, :func:`frame_bias`), each trigonometric function evaluated once, and the
inverse's Jacobian determinants come from its own construction: a plan of 10^5 samples is
inverted in a few tens of numpy passes. :func:`solve_point` is the one checked inverse of a single
point (reach, joint limits, conditioning, branch) that the planner and the tracking set-up share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from passive_arm.angles import preferred_turn, wrap_angle
from passive_arm.exceptions import ArmSingularityError, InvalidBranchError, WorkspaceError
from passive_arm.flat import Real
from passive_arm.model import Arm
from passive_arm.plane import Twist2

Array = NDArray[np.float64]

CONDITIONING_THRESHOLD = 1e-3
"""Smallest |det J| / (|J_1| |J_2|) of the actuated Jacobian (sine of the angle between columns)."""

_J = np.array([[0.0, -1.0], [1.0, 0.0]])


def _centre(twist: Twist2) -> Array:
    """Fixed point of a revolute twist: v + omega J c = 0."""
    return np.asarray(_J @ twist.v / twist.omega)


class BaseFrame(NamedTuple):
    """The link-3 base at actuated coordinates, component by component (arrays of samples).

    (px, py) is the position [m]; (j11, j21) and (j12, j22) the Jacobian's columns dp/dq1 and
    dp/dq2; (tx, ty) the image of the plane's origin under joint 1's motion and (ux, uy) joint 2's
    direction turned by joint 1, which :func:`frame_bias` needs for Jdot qd.
    """

    px: Array
    py: Array
    j11: Array
    j21: Array
    j12: Array
    j22: Array
    tx: Array
    ty: Array
    ux: Array
    uy: Array


def base_frame(arm: Arm, q1: Array, q2: Array) -> BaseFrame:
    """Position and Jacobian of the link-3 base by the product of exponentials, each
    trigonometric function evaluated once: p = exp(xi1 q1) exp(xi2 q2) p0."""
    t1, t2, _ = arm.twists
    (v1x, v1y), (v2x, v2y) = t1.v.tolist(), t2.v.tolist()
    w1, w2 = t1.omega, t2.omega
    x, y = arm.base_position_zero.tolist()
    if w2:
        c, s = np.cos(w2 * q2), np.sin(w2 * q2)
        cx, cy = -v2y / w2, v2x / w2
        x, y = cx + c * (x - cx) - s * (y - cy), cy + s * (x - cx) + c * (y - cy)
    else:
        x, y = x + q2 * v2x, y + q2 * v2y
    if w1:
        c, s = np.cos(w1 * q1), np.sin(w1 * q1)
        cx, cy = -v1y / w1, v1x / w1
        px, py = cx + c * (x - cx) - s * (y - cy), cy + s * (x - cx) + c * (y - cy)
        tx, ty = cx - c * cx + s * cy, cy - s * cx - c * cy
        ux, uy = c * v2x - s * v2y, s * v2x + c * v2y
    else:
        px, py = x + q1 * v1x, y + q1 * v1y
        tx, ty = q1 * v1x, q1 * v1y
        ux, uy = np.full_like(px, v2x), np.full_like(py, v2y)
    return BaseFrame(
        px, py, v1x - w1 * py, v1y + w1 * px,
        ux + w2 * (ty - py), uy + w2 * (px - tx), tx, ty, ux, uy,
    )  # fmt: skip


def frame_bias(arm: Arm, f: BaseFrame, qd1: Array, qd2: Array) -> tuple[Array, Array]:
    """Jdot qd (x and y components) [m/s^2]: the base acceleration at zero joint acceleration."""
    t1, t2, _ = arm.twists
    (v1x, v1y), w1, w2 = t1.v.tolist(), t1.omega, t2.omega
    pdx, pdy = f.j11 * qd1 + f.j12 * qd2, f.j21 * qd1 + f.j22 * qd2
    tdx, tdy = (v1x - w1 * f.ty) * qd1, (v1y + w1 * f.tx) * qd1
    v2dx, v2dy = -w1 * qd1 * f.uy + w2 * tdy, w1 * qd1 * f.ux - w2 * tdx
    return (
        -w1 * pdy * qd1 + (v2dx - w2 * pdy) * qd2,
        w1 * pdx * qd1 + (v2dy + w2 * pdx) * qd2,
    )


def solve_jacobian(
    j11: Real, j12: Real, j21: Real, j22: Real, r1: Real, r2: Real
) -> tuple[Real, Real]:
    """x with J x = r for the 2x2 actuated Jacobian J = [[j11, j12], [j21, j22]], by Cramer's rule;
    floats or arrays alike (the controller, the batch and the trajectory use it)."""
    det = j11 * j22 - j12 * j21
    return (r1 * j22 - r2 * j12) / det, (j11 * r2 - j21 * r1) / det


def actuated_accelerations(
    arm: Arm, f: BaseFrame, qd1: Array, qd2: Array, ax: Array, ay: Array
) -> tuple[Array, Array]:
    """Actuated joint accelerations J^-1 (a - Jdot qd) for the base acceleration (ax, ay)."""
    bx, by = frame_bias(arm, f, qd1, qd2)
    return solve_jacobian(f.j11, f.j12, f.j21, f.j22, ax - bx, ay - by)


def base_position(arm: Arm, qa: Array) -> Array:
    """Link-3 base positions (N, 2) [m] for actuated coordinates qa (N, 2)."""
    f = base_frame(arm, qa[..., 0], qa[..., 1])
    return np.stack([f.px, f.py], axis=-1)


def jacobian(arm: Arm, qa: Array) -> Array:
    """Jacobian dp/dqa (N, 2, 2) of the link-3 base position [m/rad or 1]."""
    f = base_frame(arm, qa[..., 0], qa[..., 1])
    return np.stack([np.stack([f.j11, f.j12], -1), np.stack([f.j21, f.j22], -1)], -2)


def bias_acceleration(arm: Arm, qa: Array, qda: Array) -> Array:
    """Jdot(qa, qda) qda (N, 2) [m/s^2]: the base acceleration at zero joint acceleration."""
    f = base_frame(arm, qa[..., 0], qa[..., 1])
    return np.stack(frame_bias(arm, f, qda[..., 0], qda[..., 1]), axis=-1)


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
    """Closed-form inverse kinematics of the actuated pair for base positions p (N, 2) [m].

    The Jacobian determinant of each root comes from the same construction: for an RR pair
    det J = w1 w2 (a x R(phi) b), for RP -w1 (arm . v2), for PR w2 (v1 . u), for PP v1 x v2.
    """
    return _solve(arm, p, _BOTH_ROOTS)


def branch_positions(arm: Arm, p: Array, branch: int) -> tuple[Array, Array]:
    """The root (N, 2) of :func:`solve_positions` on ``branch`` (the sign of det J), and its
    conditioning (N,), computing that root alone.

    The construction fixes which root has which sign: the first root's determinant has the sign
    of w1 w2 for an RR pair (it is w1 w2 |a| |b| sin(spread), spread in [0, pi]), of -w1 for RP,
    of -w2 for PR; away from arm singularities, where both roots meet, the branch is that root.
    """
    t1, t2, _ = arm.twists
    w1, w2 = t1.omega, t2.omega
    if w1 and w2:
        first = math.copysign(1.0, w1 * w2)
    elif w1 or w2:
        first = -math.copysign(1.0, w1 or w2)
    else:
        first = float(branch)  # a PP pair has one root
    ik = _solve(arm, p, np.array([[1.0 if branch == first else -1.0]]))
    return ik.candidates[0], ik.conditioning[0]


_BOTH_ROOTS = np.array([[1.0], [-1.0]])


def _solve(arm: Arm, p: Array, signs: Array) -> InverseKinematics:
    """The roots taken with the signs (k, 1) of the square roots in their construction."""
    w1, w2 = arm.twists[0].omega, arm.twists[1].omega
    if w1 == 0.0 and w2 == 0.0:
        roots, reachable, det, conditioning = _solve_pp(arm, p, signs)
    elif w1 != 0.0 and w2 != 0.0:
        roots, reachable, det, conditioning = _solve_rr(arm, p, signs)
    elif w1 != 0.0:
        roots, reachable, det, conditioning = _solve_rp(arm, p, signs)
    else:
        roots, reachable, det, conditioning = _solve_pr(arm, p, signs)
    for k in range(2):
        if arm.joint_types[k] == "R":
            roots[..., k] = wrap_angle(roots[..., k])
    return InverseKinematics(roots, reachable, det, conditioning)


_Roots = tuple[Array, NDArray[np.bool_], Array, Array]
"""Roots (k, N, 2), reachable (N,), det J (k, N) and conditioning (k, N) of one pair kind."""


def _solve_pp(arm: Arm, p: Array, signs: Array) -> _Roots:
    """Two prismatic joints: one linear solve, the same root for both signs."""
    t1, t2, _ = arm.twists
    n = p.shape[0]
    A = np.column_stack([t1.v, t2.v])
    qa = np.linalg.solve(A, (p - arm.base_position_zero).T).T
    roots = np.stack([qa] * len(signs))
    det = np.full((len(signs), n), float(np.linalg.det(A)))
    return roots, np.ones(n, dtype=bool), det, np.abs(det)


def _solve_rr(arm: Arm, p: Array, signs: Array) -> _Roots:
    """Two revolute joints: the triangle of the two centres and the point (law of cosines)."""
    t1, t2, _ = arm.twists
    w1, w2 = t1.omega, t2.omega
    c1, c2 = _centre(t1), _centre(t2)
    (ax, ay), (bx, by) = (c2 - c1).tolist(), (arm.base_position_zero - c2).tolist()
    dx, dy = p[:, 0] - c1[0], p[:, 1] - c1[1]
    r2 = dx * dx + dy * dy
    length_a, length_b = math.hypot(ax, ay), math.hypot(bx, by)
    cos_arg = (r2 - length_a**2 - length_b**2) / (2.0 * length_a * length_b)
    reachable = np.abs(cos_arg) <= 1.0
    spread = np.arccos(np.clip(cos_arg, -1.0, 1.0))
    phi = math.atan2(ay, ax) - math.atan2(by, bx) + signs * spread
    c, s = np.cos(phi), np.sin(phi)
    rbx, rby = c * bx - s * by, s * bx + c * by  # R(phi) b
    q1 = (np.arctan2(dy, dx) - np.arctan2(ay + rby, ax + rbx)) / w1
    roots = np.stack([q1, phi / w2], axis=-1)
    cross = ax * rby - ay * rbx
    conditioning = np.abs(cross) / np.maximum(np.sqrt(r2) * length_b, 1e-300)
    return roots, reachable, w1 * w2 * cross, conditioning


def _solve_rp(arm: Arm, p: Array, signs: Array) -> _Roots:
    """Revolute then prismatic: the distance from joint 1's centre fixes the stroke q2."""
    t1, t2, _ = arm.twists
    w1 = t1.omega
    c1 = _centre(t1)
    b = arm.base_position_zero - c1
    dx, dy = p[:, 0] - c1[0], p[:, 1] - c1[1]
    r2 = dx * dx + dy * dy
    bv = float(b @ t2.v)
    disc = bv**2 - float(b @ b) + r2
    root = np.sqrt(np.maximum(disc, 0.0))
    along = signs * root  # arm . v2 = bv + q2
    q2 = along - bv
    arm_x, arm_y = b[0] + q2 * t2.v[0], b[1] + q2 * t2.v[1]
    q1 = (np.arctan2(dy, dx) - np.arctan2(arm_y, arm_x)) / w1
    conditioning = np.abs(along) / np.maximum(np.sqrt(r2), 1e-300)
    return np.stack([q1, q2], axis=-1), disc >= 0.0, -w1 * along, conditioning


def _solve_pr(arm: Arm, p: Array, signs: Array) -> _Roots:
    """Prismatic then revolute: the stroke q1 puts joint 2's centre at the link's distance."""
    t1, t2, _ = arm.twists
    w2 = t2.omega
    c2 = _centre(t2)
    (bx, by) = (arm.base_position_zero - c2).tolist()
    dx, dy = p[:, 0] - c2[0], p[:, 1] - c2[1]
    dv = dx * t1.v[0] + dy * t1.v[1]
    disc = dv**2 - (dx * dx + dy * dy) + bx * bx + by * by
    root = np.sqrt(np.maximum(disc, 0.0))
    q1 = dv + signs * root
    ux, uy = dx - q1 * t1.v[0], dy - q1 * t1.v[1]  # u = p - joint 2's moved centre
    phi = np.arctan2(uy, ux) - math.atan2(by, bx)
    along = dv - q1  # v1 . u
    conditioning = np.abs(along) / max(math.hypot(bx, by), 1e-300)
    return np.stack([q1, phi / w2], axis=-1), disc >= 0.0, w2 * along, conditioning


def actuated_rates(arm: Arm, qa: Array, pd: Array, pdd: Array) -> tuple[Array, Array]:
    """Actuated joint velocities and accelerations (N, 2) from base velocity and acceleration.

    qd = J^-1 pd and qdd = J^-1 (pdd - Jdot qd) by Cramer's rule on the 2x2 systems.
    """
    f = base_frame(arm, qa[..., 0], qa[..., 1])
    qd1, qd2 = solve_jacobian(f.j11, f.j12, f.j21, f.j22, pd[..., 0], pd[..., 1])
    qdd1, qdd2 = actuated_accelerations(arm, f, qd1, qd2, pdd[..., 0], pdd[..., 1])
    return np.stack([qd1, qd2], axis=-1), np.stack([qdd1, qdd2], axis=-1)


def joint_motion(
    arm: Arm,
    qa: Array,
    pd: Array,
    pdd: Array,
    theta: Array,
    thetad: Array,
    thetadd: Array,
) -> tuple[Array, Array, Array]:
    """Joint coordinates, velocities and accelerations (N, 3) of a passive-link motion.

    ``qa`` (N, 2) are the actuated coordinates already solved for the base positions, ``pd`` and
    ``pdd`` the base velocity and acceleration, theta and its rates the link's angle [rad].
    """
    qda, qdda = actuated_rates(arm, qa, pd, pdd)
    t1, t2, t3 = arm.twists
    out = []
    for actuated, link in ((qa, theta - arm.theta_zero), (qda, thetad), (qdda, thetadd)):
        joints = np.empty((len(actuated), 3))
        joints[:, :2] = actuated
        joints[:, 2] = (link - t1.omega * actuated[:, 0] - t2.omega * actuated[:, 1]) / t3.omega
        out.append(joints)
    return out[0], out[1], out[2]


class PointSolution(NamedTuple):
    """The actuated coordinates ``qa`` (2,) [rad or m] that put the link-3 base at a point, the
    ``branch`` (sign of det J) they lie on and their ``conditioning`` (see
    :data:`CONDITIONING_THRESHOLD`)."""

    qa: Array
    branch: int
    conditioning: float


def solve_point(
    arm: Arm, x: float, y: float, branch: int | None = None, where: str = "point"
) -> PointSolution:
    """The actuated pair's solution putting the link-3 base at (x, y) [m], checked.

    The point must be within reach, a solution within the joint limits (a revolute joint's limits
    compared modulo 2 pi, the returned angle being the turn within them), away from the arm's
    kinematic singularities, and on ``branch`` (None: +1 if it is within the limits, else -1).
    Each failure raises its error naming ``where``: a :class:`WorkspaceError` with the reason, an
    :class:`ArmSingularityError`, an :class:`InvalidBranchError`.
    """
    if branch not in (None, 1, -1):
        raise InvalidBranchError(branch)
    point = np.array([x, y], dtype=float)
    passive = arm.joint_names[2]
    ik = solve_positions(arm, point[None])
    if not ik.reachable[0]:
        raise WorkspaceError(where, point, "beyond the reach of the actuated joints", passive)
    roots, conditioning, signs = ik.candidates[:, 0], ik.conditioning[:, 0], np.sign(ik.det[:, 0])
    within = np.all(_joints_within_limits(arm, roots), axis=-1)
    if not within.any():
        raise WorkspaceError(where, point, _limit_reason(arm, roots[0]), passive)
    if conditioning[within].max() < CONDITIONING_THRESHOLD:
        raise ArmSingularityError(where, point, float(conditioning.max()), passive)
    for chosen in (1, -1) if branch is None else (branch,):
        usable = (signs == chosen) & within
        if usable.any():
            k = int(np.argmax(usable))
            qa = roots[k].copy()
            for j in range(2):
                if arm.joint_types[j] == "R":
                    qa[j] = preferred_turn(float(qa[j]), arm.lower_limits[j], arm.upper_limits[j])
            return PointSolution(qa, chosen, float(conditioning[k]))
    if branch is None:
        raise WorkspaceError(
            where, point, "no branch of the actuated pair is within the limits", passive
        )
    raise WorkspaceError(
        where, point, f"branch {branch:+d} is not available here; use the other branch", passive
    )


def _joints_within_limits(arm: Arm, qa: Array) -> NDArray[np.bool_]:
    """Which actuated coordinates (..., 2) lie within their limits, revolute ones modulo 2 pi."""
    lower, upper = arm.lower_limits[:2], arm.upper_limits[:2]
    shifted = qa.copy()
    for k in range(2):
        if arm.joint_types[k] == "R" and np.isfinite(lower[k]):
            shifted[..., k] = lower[k] + np.mod(qa[..., k] - lower[k], 2.0 * math.pi)
    return np.asarray((shifted >= lower - 1e-12) & (shifted <= upper + 1e-12))


def _limit_reason(arm: Arm, qa: Array) -> str:
    """Which joint of the root qa (2,) is outside its limits, for the error message."""
    outside = ~_joints_within_limits(arm, qa)
    for k in range(2):
        if outside[k]:
            name, lo, hi = arm.joint_names[k], arm.lower_limits[k], arm.upper_limits[k]
            return (
                f"joint '{name}' would be at {qa[k]:.4g}, outside its limits [{lo:.4g}, {hi:.4g}]"
            )
    return "no solution of the actuated pair lies within the joint limits"


def joint_positions(
    arm: Arm, x: float, y: float, theta: float, branch: int | None = None, where: str = "point"
) -> Array:
    """Joint coordinates (3,) putting the link-3 base at (x, y) [m] with link angle theta [rad].

    ``branch`` is the sign of the actuated Jacobian's determinant (None: see
    :func:`solve_point`, which checks the point and raises its errors naming ``where``); q3 is
    wrapped into [-pi, pi).
    """
    qa = solve_point(arm, x, y, branch, where).qa
    t1, t2, t3 = arm.twists
    q3 = (theta - arm.theta_zero - t1.omega * qa[0] - t2.omega * qa[1]) / t3.omega
    return np.array([qa[0], qa[1], wrap_angle(q3)])
