"""Re-planning for the robust controller: compensator values with margin, and plans from the
measured state to the plan's goal.

The paper's rest-to-rest plan keeps |gamma| >= 0.025 m/s^2 only (at t = 5.96 s,
docs/derivations.md D6) while xi reaches about 10 m/s^2 there, so a 1 % error of the base
acceleration crosses the singularity. Measured without a margin: every failure (friction, torque
limits, 14 of 50 random plants) stopped at 5.96-6.82 s, in that spin.
:func:`boundary_values` therefore picks the compensator's boundary values with
:func:`~passive_arm.optimize.optimize_compensator`; with the default objective (least peak torque
at min |gamma| >= 0.05 m/s^2) the paper's case gets twice the margin and a third of the peak
torques (32 and 7.4 N m instead of 107 and 23).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from typing import Literal, NamedTuple

from passive_arm import kinematics
from passive_arm.exceptions import OverLimitWarning, PassiveArmError
from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.optimize import optimize_compensator
from passive_arm.planner import plan_motion
from passive_arm.trajectory import Plan

CompensatorChoice = Literal["torque", "margin", "plan"]
COMPENSATOR_CHOICES: tuple[str, ...] = ("torque", "margin", "plan")

ETA_STEPS: tuple[float, ...] = (-0.5, 0.5, -1.0, 1.0)
"""Offsets [m/s^3] on eta_g that a thin re-plan tries. Measured: also scaling gamma_g (x0.5 to
x4) made the friction 0.01 case diverge after its rescue (wider but more violent plans), and
with no search at all the combination case diverged at 8.4 s."""
CONDITIONING_MARGIN = 0.2
"""Smallest conditioning of the actuated Jacobian a re-plan may reach (the planner refuses only
1e-3). Measured: on one random plant the re-planned arm stretched to q2 = 0.14 rad near the goal
and the torques grew from 27 to 15 700 N m in 0.1 s; with this margin that run reaches the goal
with 46 N m. The paper's and the optimized plans keep it above 0.48."""
THIN = 0.8
"""A re-plan whose min |gamma| is below THIN times the wanted margin tries other goal values."""


DEFAULT_MARGIN = 0.05
"""The robust controller's default min |gamma| [m/s^2] of its compensator values."""


class Boundary(NamedTuple):
    """Compensator boundary values (xi_s [m/s^2], eta_s [m/s^3], xi_g, eta_g) and the min
    |gamma| [m/s^2] of the plan they give."""

    xi_s: float
    eta_s: float
    xi_g: float
    eta_g: float
    margin: float


def margin(plan: Plan) -> float:
    """The plan's min |gamma| [m/s^2]."""
    return abs(plan.min_gamma[1])


def boundary_values(plan: Plan, choice: CompensatorChoice, wanted: float) -> Boundary:
    """The compensator's boundary values for the plan's start, goal and duration: the plan's own
    (``choice="plan"``), or those of :func:`~passive_arm.optimize.optimize_compensator` with
    objective ``choice`` and margin ``wanted`` [m/s^2], unless they keep less margin."""
    own = Boundary(plan.xi[0], plan.eta[0], plan.xi[1], plan.eta[1], margin(plan))
    if choice == "plan":
        return own
    try:
        best = optimize_compensator(
            plan.arm, plan.start, plan.goal, plan.duration, xi=plan.xi, eta=plan.eta,
            objective=choice, margin=wanted, branch=plan.branch,
        ).plan  # fmt: skip
    except PassiveArmError:
        return own
    if margin(best) <= own.margin:
        return own
    return Boundary(best.xi[0], best.eta[0], best.xi[1], best.eta[1], margin(best))


class Replanner:
    """Plans from a measured link state and compensator to ``plan``'s goal at its end time.

    The goal values (xi_g, eta_g) are remembered: if the plan from them keeps min |gamma|
    below :data:`THIN` times ``wanted`` [m/s^2], the values :data:`ETA_STEPS` away are tried
    and the first that restores it (else the widest) is kept for the next re-plans. On the plan
    itself the re-plan is the remaining plan (a degree-7 polynomial restricted to [t, T] meets
    the same eight boundary conditions), so re-planning costs nothing in accuracy.
    """

    def __init__(self, plan: Plan, goal: tuple[float, float], wanted: float, floor: float):
        self.plan, self.goal, self.wanted, self.floor = plan, goal, wanted, floor

    def best(
        self, arm: Arm, start: LinkState, t: float, compensator: tuple[float, float]
    ) -> Plan | None:
        """The plan with the widest margin among the candidates tried, None if none exists."""
        found: Plan | None = None
        for goal in self.candidates():
            plan = self.plan_from(arm, start, t, compensator, goal)
            if plan is not None and (found is None or margin(plan) > margin(found)):
                found, self.goal = plan, goal
            if found is not None and margin(found) >= THIN * self.wanted:
                break
        return found

    def candidates(self) -> Iterator[tuple[float, float]]:
        """The current goal values (xi_g, eta_g), then eta_g moved by :data:`ETA_STEPS`."""
        xi_g, eta_g = self.goal
        yield xi_g, eta_g
        for shift in ETA_STEPS:
            yield xi_g, eta_g + shift

    def plan_from(
        self,
        arm: Arm,
        start: LinkState,
        t: float,
        compensator: tuple[float, float],
        goal: tuple[float, float],
    ) -> Plan | None:
        """The plan from ``start`` at time t [s] with ``compensator`` (xi, eta) to the goal
        with ``goal`` (xi_g, eta_g), or None where none exists (singular, out of reach)."""
        plan = self.plan
        try:
            # a re-plan is the controller's own reference, not a plan handed to a user: the
            # URDF's effort and velocity limits are not checked here (the controller's
            # torque_limits and the plant's limits act on what is commanded)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", OverLimitWarning)
                found = plan_motion(
                    arm, start, plan.goal, plan.duration - t, (compensator[0], goal[0]),
                    (compensator[1], goal[1]), plan.branch, self.floor, allow_over_limits=True,
                )  # fmt: skip
        except PassiveArmError:
            return None
        if found.sign != plan.sign or conditioning(found) < CONDITIONING_MARGIN:
            return None
        return found


def conditioning(plan: Plan) -> float:
    """The smallest conditioning of the actuated Jacobian (|det J| over the product of its
    columns' norms) on the plan's reference grid."""
    points = kinematics.base_position(plan.arm, plan.reference.qa)
    return float(kinematics.branch_positions(plan.arm, points, plan.branch)[1].min())
