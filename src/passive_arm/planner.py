"""State-to-state motion planning through the centre of percussion (Section 4 of the paper).

:func:`plan_motion` turns a start and a goal state of the passive link, a duration T and the
compensator boundary values (xi, eta) into a :class:`~passive_arm.trajectory.Plan`: two degree-7
polynomials for the CP, checked for the singularity gamma = 0, for the workspace, the joint limits
and the arm's kinematic singularities before it is returned.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
from numpy.polynomial import Polynomial

from passive_arm import kinematics, polynomial
from passive_arm._numbers import check_finite, link_state, pair, real
from passive_arm.angles import continuous_angles, preferred_turn, wrap_angle
from passive_arm.exceptions import (
    ArmSingularityError,
    CompensatorSignError,
    InvalidBranchError,
    InvalidDurationError,
    OverLimitError,
    OverLimitWarning,
    SingularityError,
    UntrustedPlanError,
    WorkspaceError,
    describe_violations,
)
from passive_arm.flat import LinkState, flat_outputs, gamma
from passive_arm.limits import limit_violations
from passive_arm.model import Arm
from passive_arm.trajectory import Plan, PlanSample, RawMotion, Reference, raw_motion, select_branch

DEFAULT_XI: tuple[float, float] = (-0.1, -0.1)
"""The paper's xi_s, xi_g [m/s^2]: the default without gravity in the plane (see default_xi)."""
DEFAULT_ETA: tuple[float, float] = (0.0, 0.0)
GAMMA_THRESHOLD = 1e-3
"""Smallest |gamma| [m/s^2] a plan may reach: theta_dot and the torques grow like 1/gamma."""

_GRID_INTERVALS = 1024
_GRID_REFINEMENTS = 4
_MAX_SPLIT = 64
_MAX_ANGLE_STEP = math.pi / 8.0


def plan_motion(
    arm: Arm,
    start: LinkState | Sequence[float],
    goal: LinkState | Sequence[float],
    duration: float,
    xi: Sequence[float] | None = None,
    eta: Sequence[float] = DEFAULT_ETA,
    branch: int | None = None,
    gamma_threshold: float = GAMMA_THRESHOLD,
    allow_over_limits: bool = False,
) -> Plan:
    """Plan a motion of ``arm`` from ``start`` at t = 0 to ``goal`` at t = ``duration`` [s].

    ``xi`` = (xi_s, xi_g) [m/s^2] and ``eta`` = (eta_s, eta_g) [m/s^3] are the compensator values at
    both ends (Section 4); ``xi=None`` takes :func:`default_xi`. ``branch`` (+1 or -1) is the sign
    of the actuated Jacobian's determinant along the motion; ``None`` picks the solution within
    the joint limits at the start, preferring +1 (for ``rrr``: q2 > 0). Raises a
    :class:`~passive_arm.exceptions.PassiveArmError` subclass
    naming the time and the remedy when the plan would be singular or leave the workspace.
    ``start`` and ``goal`` may also be 3 numbers (x, y, theta) at rest or 6 with the rates.

    The plan is checked on its grid: its boundary conditions and zero passive torque must hold
    to rounding (else :class:`~passive_arm.exceptions.UntrustedPlanError`), and its torques and
    joint speeds must stay within the URDF's effort and velocity limits (else
    :class:`~passive_arm.exceptions.OverLimitError`; with ``allow_over_limits`` an
    :class:`~passive_arm.exceptions.OverLimitWarning`).
    """
    start, goal = link_state("start", start), link_state("goal", goal)
    duration = real("duration", duration, "s")
    gamma_threshold = real("gamma_threshold", gamma_threshold, "m/s^2")
    xi_s, xi_g = default_xi(arm, start, goal) if xi is None else pair("xi", xi)
    eta_s, eta_g = pair("eta", eta)
    _check_request(start, goal, duration, branch)
    sign = _gamma_sign(arm, start, goal, xi_s, xi_g)
    branch = kinematics.solve_point(arm, start.x, start.y, branch, "start").branch
    kinematics.solve_point(arm, goal.x, goal.y, None, "goal")

    flags_s = flat_outputs(start.as_array(), xi_s, eta_s, arm.K, arm.gravity)
    flags_g = flat_outputs(goal.as_array(), xi_g, eta_g, arm.K, arm.gravity)
    try:
        coefficients = polynomial.septic_coefficients(flags_s.T, flags_g.T, duration)
        t_min, gamma_min = _minimum_gamma(coefficients, duration, arm.gravity)
    except (ZeroDivisionError, OverflowError, np.linalg.LinAlgError) as error:
        raise UntrustedPlanError(duration, f"its polynomials overflow ({error})") from None
    if not (np.all(np.isfinite(coefficients)) and math.isfinite(gamma_min)):
        raise UntrustedPlanError(duration, "its polynomials are not finite numbers")
    if gamma_min < gamma_threshold:
        raise SingularityError(t_min, gamma_min, gamma_threshold)

    reference = _reference(arm, coefficients, float(duration), sign, branch, start.theta)
    plan = Plan(
        arm=arm,
        start=start,
        goal=goal,
        duration=float(duration),
        xi=(xi_s, xi_g),
        eta=(eta_s, eta_g),
        coefficients=coefficients,
        sign=sign,
        branch=branch,
        min_gamma=(t_min, sign * gamma_min),
        reference=reference,
    )
    sample = plan.sample(reference.times)
    _check_arithmetic(plan, sample)
    _check_passive_limits(plan, sample)
    violations = limit_violations(arm, sample.t, sample.joints.qd, sample.tau)
    if violations and not allow_over_limits:
        raise OverLimitError(violations)
    if violations:
        warnings.warn(
            OverLimitWarning(
                f"plan kept over the URDF's limits: {describe_violations(violations)}"
            ),
            stacklevel=2,
        )
    return plan


def default_xi(
    arm: Arm, start: LinkState | Sequence[float], goal: LinkState | Sequence[float]
) -> tuple[float, float]:
    """The compensator's xi_s, xi_g [m/s^2] when none are given (docs/derivations.md, D5).

    Without gravity in the plane, the paper's (-0.1, -0.1). With it, -e.g at each end, e the
    link's direction: the base then starts and ends without acceleration along the link, and for
    a link hanging (or standing) at rest the centre of percussion starts and ends without
    acceleration, y_ddot = gamma e + g = 0, where the paper's small value would let it fall at
    nearly g. Raises :class:`~passive_arm.exceptions.CompensatorSignError` saying what to pass when
    these values do not give gamma = xi - K thetad^2 one sign at both ends (a link across
    gravity at one end).
    """
    start, goal = link_state("start", start), link_state("goal", goal)
    if not np.any(arm.gravity):
        return DEFAULT_XI
    xi_s, xi_g = (
        0.0 - float(np.array([math.cos(s.theta), math.sin(s.theta)]) @ arm.gravity)
        for s in (start, goal)
    )
    hint = (
        f"and with gravity in the plane the default xi = -e.g (zero base acceleration along the "
        f"link, with which a hanging or standing link's CP does not accelerate) is {xi_s:.4g} at "
        f"the start and {xi_g:.4g} at the goal [m/s^2]; pass xi (--xi XI_S XI_G) of one sign, "
        "e.g. the value of the end where the link hangs or stands for both, or split the motion "
        "in two phases"
    )
    _gamma_sign(arm, start, goal, xi_s, xi_g, GAMMA_THRESHOLD, hint)
    return xi_s, xi_g


def _check_request(start: LinkState, goal: LinkState, duration: float, branch: int | None) -> None:
    """Finite states and duration, T > 0, and a branch that exists."""
    check_finite("start state", start.as_array())
    check_finite("goal state", goal.as_array())
    check_finite("duration", np.array([duration]))
    if duration <= 0.0:
        raise InvalidDurationError(duration)
    if branch not in (None, 1, -1):
        raise InvalidBranchError(branch)


def _gamma_sign(
    arm: Arm,
    start: LinkState,
    goal: LinkState,
    xi_s: float,
    xi_g: float,
    minimum: float = 0.0,
    hint: str | None = None,
) -> float:
    """The sign of gamma = xi - K thetad^2 (eq. (8)), which must be the same at both ends, with
    |gamma| above ``minimum`` [m/s^2] (else :class:`CompensatorSignError` with ``hint``)."""
    gamma_s = gamma(float(xi_s), float(start.thetad), arm.K)
    gamma_g = float(gamma(xi_g, goal.thetad, arm.K))
    if min(abs(gamma_s), abs(gamma_g)) <= minimum or (gamma_s > 0.0) != (gamma_g > 0.0):
        raise CompensatorSignError(gamma_s, gamma_g, minimum, hint)
    return 1.0 if gamma_s > 0.0 else -1.0


def _minimum_gamma(
    coefficients: np.ndarray, duration: float, gravity: np.ndarray
) -> tuple[float, float]:
    """Exact minimum over [0, T] of |gamma| = |y_ddot - g| and where it is reached."""
    D2 = polynomial.derivative_matrix(2, duration)
    w = [Polynomial(coefficients[i] @ D2.T) - gravity[i] for i in (0, 1)]
    squared = w[0] ** 2 + w[1] ** 2
    slope = squared.deriv()
    scale = float(np.max(np.abs(slope.coef))) if slope.coef.size else 0.0
    slope = slope.trim(1e-14 * scale) if scale > 0.0 else Polynomial([0.0])
    roots = slope.roots() if slope.degree() > 0 else np.array([], dtype=complex)
    lam = np.concatenate([[0.0, 1.0], roots[np.abs(roots.imag) < 1e-9].real])
    lam = lam[(lam >= 0.0) & (lam <= 1.0)]
    values = squared(lam)
    k = int(np.argmin(values))
    return float(lam[k] * duration), float(np.sqrt(max(values[k], 0.0)))


def _reference(
    arm: Arm,
    coefficients: np.ndarray,
    duration: float,
    sign: float,
    branch: int,
    theta_start: float,
) -> Reference:
    """A grid fine enough that no continuous angle moves by more than pi/8 between neighbours,
    for the CP polynomials ``coefficients`` over ``duration`` with gamma of ``sign``.

    It fixes the winding of theta and of the revolute joints at any time, and is where the
    workspace, the joint limits and the arm's singularities are checked.
    """

    def checked(t: np.ndarray) -> tuple[RawMotion, np.ndarray, np.ndarray]:
        raw = raw_motion(arm, coefficients, duration, sign, t)
        return raw, *_checked_motion(raw, branch, t, arm.joint_names[2])

    t = np.linspace(0.0, duration, _GRID_INTERVALS + 1)
    revolute = [True] + [arm.joint_types[k] == "R" for k in range(2)]
    for _ in range(_GRID_REFINEMENTS):
        raw, qa, points = checked(t)
        pd = np.column_stack([raw.link.xd, raw.link.yd])
        qda, _ = kinematics.actuated_rates(arm, qa, pd, raw.link.base_acceleration)
        rates = np.abs(np.column_stack([raw.link.thetad, qda]))[:, revolute].max(axis=1)
        bound = np.maximum(rates[:-1], rates[1:]) * np.diff(t) / _MAX_ANGLE_STEP
        if np.all(bound <= 1.0):
            break
        pieces = np.minimum(np.ceil(bound), _MAX_SPLIT).astype(int)
        t = np.concatenate(
            [
                np.linspace(a, b, m, endpoint=False)
                for a, b, m in zip(t[:-1], t[1:], pieces, strict=True)
            ]
            + [t[-1:]]
        )
    else:
        raw, qa, points = checked(t)
    theta = continuous_angles(raw.link.theta, theta_start)
    qa = qa.copy()
    for k in range(2):
        if arm.joint_types[k] == "R":
            start = preferred_turn(qa[0, k], arm.lower_limits[k], arm.upper_limits[k])
            qa[:, k] = continuous_angles(qa[:, k], start)
    outside = (qa < arm.lower_limits[:2] - 1e-12) | (qa > arm.upper_limits[:2] + 1e-12)
    if outside.any():
        i, k = np.argwhere(outside)[0]
        raise WorkspaceError(
            f"at t = {t[i]:.4g} s",
            points[i],
            f"joint '{arm.joint_names[k]}' reaches {qa[i, k]:.4g}, outside its limits "
            f"[{arm.lower_limits[k]:.4g}, {arm.upper_limits[k]:.4g}]",
            arm.joint_names[2],
        )
    return Reference(times=t, theta=theta, qa=qa)


def _checked_motion(
    raw: RawMotion, branch: int, t: np.ndarray, passive: str
) -> tuple[np.ndarray, np.ndarray]:
    """The roots (N, 2) on ``branch`` of a motion on the grid t and its base positions (N, 2),
    refused where the base is out of reach or the arm is singular."""
    points = np.column_stack([raw.link.x, raw.link.y])
    bad = ~raw.ik.reachable
    if bad.any():
        k = int(np.argmax(bad))
        raise WorkspaceError(
            f"at t = {t[k]:.4g} s", points[k], "beyond the reach of the actuated joints", passive
        )
    qa, conditioning = select_branch(raw.ik, branch)
    bad = conditioning < kinematics.CONDITIONING_THRESHOLD
    if bad.any():
        k = int(np.argmax(bad))
        raise ArmSingularityError(
            f"at t = {t[k]:.4g} s", points[k], float(conditioning[k]), passive
        )
    return qa, points


ARITHMETIC_TOLERANCE = 1e-6
"""Largest error of a plan's boundary conditions (relative, or absolute in SI units for values
below 1) and of its passive torque (relative to the actuated ones) on its check grid."""

_BOUNDARY = ("x", "y", "theta", "xd", "yd", "thetad", "xi", "eta")


def _check_arithmetic(plan: Plan, sample: PlanSample) -> None:
    """The boundary conditions (link state, xi and eta at t = 0 and T, as the plan evaluates
    them) and the zero passive torque must hold to ARITHMETIC_TOLERANCE: outside that, rounding
    has eaten the closed form (e.g. T of microseconds, where xi is a tiny difference of huge CP
    accelerations)."""
    link = sample.link
    for name in _BOUNDARY:
        values = np.asarray(getattr(link, name), dtype=float)[[0, -1]]
        if name in ("xi", "eta"):
            wanted = np.array(getattr(plan, name), dtype=float)
        else:
            wanted = np.array([getattr(plan.start, name), getattr(plan.goal, name)], dtype=float)
        difference = values - wanted
        error = np.abs(wrap_angle(difference) if name == "theta" else difference)
        allowed = ARITHMETIC_TOLERANCE * np.maximum(np.abs(wanted), 1.0)
        bad = ~(error <= allowed)
        if bad.any():
            end = int(np.argmax(bad))
            raise UntrustedPlanError(
                plan.duration,
                f"it reaches {name} = {values[end]:.4g} at the {('start', 'goal')[end]} instead "
                f"of {wanted[end]:.4g}",
            )
    tau = np.abs(sample.tau)
    passive, actuated = float(np.max(tau[:, 2])), float(np.max(tau[:, :2]))
    if not math.isfinite(passive) or passive > ARITHMETIC_TOLERANCE * actuated + 1e-9:
        raise UntrustedPlanError(
            plan.duration,
            f"its passive torque reaches {passive:.3g} N m against actuated torques of "
            f"{actuated:.3g}",
        )


def _check_passive_limits(plan: Plan, sample: PlanSample) -> None:
    """A passive joint with stops (revolute, not continuous) must stay between them."""
    arm = plan.arm
    lo, hi = arm.lower_limits[2], arm.upper_limits[2]
    if not (np.isfinite(lo) or np.isfinite(hi)):
        return
    grid = sample.t
    q3 = sample.joints.q[:, 2]
    outside = (q3 < lo - 1e-12) | (q3 > hi + 1e-12)
    if outside.any():
        k = int(np.argmax(outside))
        link = plan.link(grid[k : k + 1])
        raise WorkspaceError(
            f"at t = {grid[k]:.4g} s",
            (float(link.x[0]), float(link.y[0])),
            f"the passive joint '{arm.joint_names[2]}' reaches {q3[k]:.4g}, outside its limits "
            f"[{lo:.4g}, {hi:.4g}]",
            arm.joint_names[2],
        )
