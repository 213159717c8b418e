"""Choosing the compensator's boundary values: the paper leaves xi_s, xi_g, eta_s, eta_g free.

:func:`optimize_compensator` picks them for a start, a goal and a duration, either to keep the plan
as far as possible from the singularity gamma = 0 (``objective="margin"``: maximize min |gamma|
over [0, T], which the planner computes exactly) or to lower the peak actuated torque while
staying at least ``margin`` away from it (``objective="torque"``). The search is a Nelder-Mead
simplex over (log |xi_s|, log |xi_g|, eta_s, eta_g) with the sign of gamma fixed, restarted from
the user's values; infeasible plans (out of the workspace, singular) are simply worse.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from contextlib import suppress
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from passive_arm.exceptions import (
    InvalidMarginError,
    OptimizationError,
    OverLimitError,
    PassiveArmError,
    SingularityError,
    UnknownObjectiveError,
)
from passive_arm.flat import LinkState, gamma
from passive_arm.model import Arm
from passive_arm.planner import DEFAULT_ETA, default_xi, plan_motion
from passive_arm.trajectory import Plan

Objective = Literal["margin", "torque"]
OBJECTIVES: tuple[Objective, ...] = ("margin", "torque")


@dataclass(frozen=True)
class OptimizedPlan:
    """The chosen plan, with what it improved: min |gamma| [m/s^2] and peak |tau| before/after
    (over 4001 samples)."""

    plan: Plan
    objective: str
    initial_min_gamma: float
    min_gamma: float
    initial_peak_torque: float
    peak_torque: float
    evaluations: int


def optimize_compensator(
    arm: Arm,
    start: LinkState,
    goal: LinkState,
    duration: float,
    *,
    xi: Sequence[float] | None = None,
    eta: Sequence[float] = DEFAULT_ETA,
    objective: Objective = "margin",
    margin: float = 0.05,
    branch: int | None = None,
    samples: int = 1001,
    max_evaluations: int = 400,
) -> OptimizedPlan:
    """The plan from ``start`` to ``goal`` in ``duration`` [s] with the best compensator values.

    ``xi`` (default: :func:`~passive_arm.planner.default_xi`) and ``eta`` are the starting guess
    (and fix the sign of gamma). With
    ``objective="torque"`` the peak |tau| over ``samples`` times is minimized among plans whose
    |gamma| stays above ``margin`` [m/s^2]; a :class:`SingularityError` says so when none does.
    Either way, plans whose torques exceed the URDF's effort limits are not considered.
    """
    if objective not in OBJECTIVES:
        raise UnknownObjectiveError(objective, OBJECTIVES)
    xi = default_xi(arm, start, goal) if xi is None else xi
    if not (math.isfinite(margin) and margin > 0.0):
        raise InvalidMarginError(margin)
    sign = math.copysign(1.0, float(gamma(float(xi[0]), float(start.thetad), arm.K)) or -1.0)
    search = _Search(arm, start, goal, duration, branch, sign, objective, margin, samples)
    gamma_s = abs(float(gamma(float(xi[0]), float(start.thetad), arm.K))) or 0.1
    gamma_g = abs(float(gamma(xi[1], goal.thetad, arm.K))) or 0.1
    x0 = np.array([math.log(gamma_s), math.log(gamma_g), float(eta[0]), float(eta[1])])
    initial = search.build(x0)
    scale = np.array([0.7, 0.7, 0.5, 0.5])
    best = _nelder_mead(search.cost, x0, scale=scale, budget=max_evaluations)
    plan = search.build(best)
    if plan is None or not math.isfinite(search.cost(best)):
        # nothing feasible was found: the planner's own error says why, if it is not the limits
        with suppress(OverLimitError):
            plan_motion(arm, start, goal, duration, xi, eta, branch)
        raise OptimizationError(
            "no compensator values were found whose plan keeps the actuated torques and joint "
            f"speeds within the URDF's effort limits {arm.effort_limits[:2].tolist()} and "
            f"velocity limits {arm.model.velocityLimit.tolist()}; allow a longer duration"
        )
    if objective == "torque" and abs(plan.min_gamma[1]) < margin:
        raise SingularityError(plan.min_gamma[0], abs(plan.min_gamma[1]), margin)
    return OptimizedPlan(
        plan=plan,
        objective=objective,
        initial_min_gamma=abs(initial.min_gamma[1]) if initial is not None else 0.0,
        min_gamma=abs(plan.min_gamma[1]),
        initial_peak_torque=float(np.max(search.peaks(initial, 4001)))
        if initial is not None
        else math.inf,
        peak_torque=float(np.max(search.peaks(plan, 4001))),
        evaluations=search.evaluations,
    )


@dataclass
class _Search:
    """The search space (log |gamma_s|, log |gamma_g|, eta_s, eta_g) of one task and its cost;
    ``evaluations`` counts the calls of :meth:`cost`."""

    arm: Arm
    start: LinkState
    goal: LinkState
    duration: float
    branch: int | None
    sign: float
    objective: Objective
    margin: float
    samples: int
    evaluations: int = 0

    def build(self, x: NDArray[np.float64]) -> Plan | None:
        """The plan of the point x, or None where the planner refuses it."""
        K, start, goal = self.arm.K, self.start, self.goal
        xi_pair = (self.sign * math.exp(x[0]) + K * start.thetad**2,
                   self.sign * math.exp(x[1]) + K * goal.thetad**2)  # fmt: skip
        try:
            return plan_motion(
                self.arm, start, goal, self.duration, xi_pair, (x[2], x[3]), self.branch
            )
        except PassiveArmError:
            return None

    def peaks(self, plan: Plan, count: int | None = None) -> NDArray[np.float64]:
        """Peak |tau| (2,) of the actuated joints over ``count`` samples (default: samples)."""
        times = plan.times(self.samples if count is None else count)
        return np.asarray(np.max(np.abs(plan.torques(times)[:, :2]), axis=0))

    def cost(self, x: NDArray[np.float64]) -> float:
        """-min |gamma| or the peak torque (penalized below the margin); inf if infeasible."""
        self.evaluations += 1
        plan = self.build(x)
        if plan is None:
            return math.inf
        peak = self.peaks(plan)
        if np.any(peak > self.arm.effort_limits[:2]):  # beyond the URDF's effort limits
            return math.inf
        margin_now = abs(plan.min_gamma[1])
        if self.objective == "margin":
            return -margin_now
        penalty = 1e3 * max(0.0, self.margin - margin_now) / self.margin
        return float(np.max(peak)) * (1.0 + penalty)


def _nelder_mead(
    f: Callable[[NDArray[np.float64]], float],
    x0: NDArray[np.float64],
    scale: NDArray[np.float64],
    budget: int,
) -> NDArray[np.float64]:
    """Minimize f from x0 with the standard Nelder-Mead simplex (reflect, expand, contract,
    shrink), within ``budget`` evaluations; infinite values mark infeasible points."""
    n = x0.size
    simplex = np.vstack([x0] + [x0 + scale[i] * np.eye(n)[i] for i in range(n)])
    values = np.array([f(x) for x in simplex])
    evaluations = n + 1
    while evaluations < budget:
        order = np.argsort(values)
        simplex, values = simplex[order], values[order]
        if np.isfinite(values[0]) and abs(values[-1] - values[0]) <= 1e-9 * (1 + abs(values[0])):
            break
        centroid = simplex[:-1].mean(axis=0)
        reflected = centroid + (centroid - simplex[-1])
        f_reflected = f(reflected)
        evaluations += 1
        if f_reflected < values[0]:
            expanded = centroid + 2.0 * (centroid - simplex[-1])
            f_expanded = f(expanded)
            evaluations += 1
            if f_expanded < f_reflected:
                simplex[-1], values[-1] = expanded, f_expanded
            else:
                simplex[-1], values[-1] = reflected, f_reflected
        elif f_reflected < values[-2]:
            simplex[-1], values[-1] = reflected, f_reflected
        else:
            contracted = centroid + 0.5 * (simplex[-1] - centroid)
            f_contracted = f(contracted)
            evaluations += 1
            if f_contracted < values[-1]:
                simplex[-1], values[-1] = contracted, f_contracted
            else:
                simplex[1:] = simplex[0] + 0.5 * (simplex[1:] - simplex[0])
                values[1:] = [f(x) for x in simplex[1:]]
                evaluations += n
    return np.asarray(simplex[int(np.argmin(values))])
