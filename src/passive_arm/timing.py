"""The shortest duration T that respects joint torque and velocity limits.

A plan's torques and joint speeds grow as T shrinks (roughly like 1/T^2 and 1/T), but not
monotonically: a shorter T can also move the singularity gamma = 0 into the motion. So
:func:`shortest_duration` scans T upwards on a geometric grid until a plan is feasible, then
bisects between the last infeasible and the first feasible duration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from passive_arm.exceptions import InfeasibleTimingError, PassiveArmError, TimingOptionsError, shown
from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.planner import DEFAULT_ETA, default_xi, plan_motion
from passive_arm.trajectory import Plan


@dataclass(frozen=True)
class TimedPlan:
    """The plan with the shortest feasible duration, and the peaks it reaches at its samples."""

    plan: Plan
    peak_torque: np.ndarray
    peak_velocity: np.ndarray
    evaluations: int


def check_limits(
    plan: Plan, torque_limit: ArrayLike | None, velocity_limit: ArrayLike | None, samples: int
) -> tuple[bool, np.ndarray, np.ndarray]:
    """Whether the plan's actuated torques and all joint speeds stay within the limits."""
    sample = plan.sample(plan.times(samples))
    torque = np.max(np.abs(sample.tau[:, :2]), axis=0)
    velocity = np.max(np.abs(sample.joints.qd), axis=0)
    ok = True
    if torque_limit is not None:
        ok &= bool(np.all(torque <= np.broadcast_to(np.asarray(torque_limit, float), (2,))))
    if velocity_limit is not None:
        ok &= bool(np.all(velocity <= np.broadcast_to(np.asarray(velocity_limit, float), (3,))))
    return ok, torque, velocity


def check_timing_limits(torque_limit: object, velocity_limit: object) -> None:
    """Refuse limits that are not positive finite numbers: the torque limit one or two (tau1,
    tau2) [N m or N], the velocity limit one or three [rad/s or m/s] (TimingOptionsError)."""
    for limit, sizes in ((torque_limit, (1, 2)), (velocity_limit, (1, 3))):
        if limit is None:
            continue
        try:
            values = np.asarray(limit, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            values = np.array([np.nan])
        if values.size not in sizes or not np.all(np.isfinite(values) & (values > 0.0)):
            raise TimingOptionsError(
                f"limits must be positive numbers ({' or '.join(map(str, sizes))}), got "
                f"{shown(limit)}"
            )


def shortest_duration(
    arm: Arm,
    start: LinkState,
    goal: LinkState,
    *,
    torque_limit: ArrayLike | None = None,
    velocity_limit: ArrayLike | None = None,
    xi: Sequence[float] | None = None,
    eta: Sequence[float] = DEFAULT_ETA,
    shortest: float = 0.2,
    longest: float = 120.0,
    step: float = 0.02,
    tolerance: float = 0.002,
    samples: int = 1001,
) -> TimedPlan:
    """The shortest T in [shortest, longest] [s] whose plan meets the limits at every sample.

    ``torque_limit`` (2,) [N m or N] bounds |tau| of the actuated joints, ``velocity_limit`` (3,)
    [rad/s or m/s] |qd| of all joints (a scalar applies to each). T is found to ``tolerance``
    (relative); the grid's relative ``step`` bounds how narrow a feasible window it may miss.
    """
    if torque_limit is None and velocity_limit is None:
        raise TimingOptionsError("give a torque limit, a velocity limit or both")
    xi = default_xi(arm, start, goal) if xi is None else xi
    check_timing_limits(torque_limit, velocity_limit)
    count = {"n": 0}

    def feasible(duration: float) -> TimedPlan | None:
        count["n"] += 1
        try:
            plan = plan_motion(arm, start, goal, duration, xi, eta)
        except PassiveArmError:
            return None
        ok, torque, velocity = check_limits(plan, torque_limit, velocity_limit, samples)
        return TimedPlan(plan, torque, velocity, count["n"]) if ok else None

    durations = np.exp(np.arange(np.log(shortest), np.log(longest) + step, step))
    previous = None
    for duration in durations:
        found = feasible(float(duration))
        if found is not None:
            break
        previous = float(duration)
    else:
        raise InfeasibleTimingError(longest, "every duration tried breaks a limit or is singular")
    if previous is None:
        return found
    low, high = previous, found.plan.duration
    while high / low - 1.0 > tolerance:
        middle = float(np.sqrt(low * high))
        candidate = feasible(middle)
        if candidate is None:
            low = middle
        else:
            high, found = middle, candidate
    return TimedPlan(found.plan, found.peak_torque, found.peak_velocity, count["n"])


def time_scaled(plan: Plan, duration: float) -> Plan:
    """The same CP path run in ``duration`` [s] instead of ``plan.duration``: a pure timing law.

    With k = plan.duration / duration, every CP derivative of order n scales by k^n, so the
    compensator ends scale with it (xi by k^2, eta by k^3) and so do the boundary velocities.
    Without gravity in the plane, torques scale exactly by k^2 and joint speeds by k.
    """
    if not (np.isfinite(duration) and duration > 0.0):
        raise TimingOptionsError(
            f"duration must be a positive number of seconds, got {shown(duration)}"
        )
    k = plan.duration / duration

    def faster(state: LinkState) -> LinkState:
        return LinkState(
            state.x, state.y, state.theta, k * state.xd, k * state.yd, k * state.thetad
        )

    xi = (k**2 * plan.xi[0], k**2 * plan.xi[1])
    eta = (k**3 * plan.eta[0], k**3 * plan.eta[1])
    return plan_motion(
        plan.arm, faster(plan.start), faster(plan.goal), duration, xi, eta, plan.branch
    )


def scale_to_limits(
    plan: Plan,
    torque_limit: ArrayLike | None = None,
    velocity_limit: ArrayLike | None = None,
    samples: int = 4001,
) -> TimedPlan:
    """The shortest uniform re-timing of ``plan``'s path that meets the limits (no gravity).

    Torques scale with k^2 and speeds with k, so the binding limit gives k in closed form; the
    result is checked on ``samples`` times. Separating the path from its timing this way keeps
    the CP path, and the ratio of gamma to its own peak, unchanged.
    """
    if np.linalg.norm(plan.arm.gravity) > 0.0:
        raise TimingOptionsError(
            "uniform time scaling is exact only without gravity in the plane of motion; use "
            "shortest_duration() for this arm"
        )
    if torque_limit is None and velocity_limit is None:
        raise TimingOptionsError("give a torque limit, a velocity limit or both")
    _, torque, velocity = check_limits(plan, None, None, samples)
    ratios = []
    if torque_limit is not None:
        limit = np.broadcast_to(np.asarray(torque_limit, dtype=float), (2,))
        if not np.all(limit > 0.0):
            raise TimingOptionsError(f"limits must be positive numbers, got {shown(torque_limit)}")
        ratios.append(np.sqrt(np.max(torque / limit)))
    if velocity_limit is not None:
        limit = np.broadcast_to(np.asarray(velocity_limit, dtype=float), (3,))
        if not np.all(limit > 0.0):
            raise TimingOptionsError(
                f"limits must be positive numbers, got {shown(velocity_limit)}"
            )
        ratios.append(np.max(velocity / limit))
    k = 1.0 / max(ratios)  # the speed-up factor that makes the binding limit tight
    scaled = time_scaled(plan, plan.duration / k)
    ok, torque, velocity = check_limits(scaled, torque_limit, velocity_limit, samples)
    if not ok:  # rounding at the binding limit: back off by a hair
        scaled = time_scaled(plan, plan.duration / k * (1.0 + 1e-9))
        ok, torque, velocity = check_limits(scaled, torque_limit, velocity_limit, samples)
    return TimedPlan(scaled, torque, velocity, 1)
