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

from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from passive_arm import kinematics, polynomial
from passive_arm.exceptions import PassiveArmError
from passive_arm.flat import LinkState, flat_outputs
from passive_arm.model import Arm
from passive_arm.optimize import optimize_compensator
from passive_arm.planner import gamma_sign, minimum_gamma
from passive_arm.trajectory import FLAT_ORDERS, Plan

Array = NDArray[np.float64]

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
CHECKS = 129
"""Samples on which a re-plan's reach and conditioning are checked."""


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


def margin(plan: Plan | Replan) -> float:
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
    ) -> Replan | None:
        """The re-plan with the widest margin among the candidates tried, None if none exists."""
        found: Replan | None = None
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
    ) -> Replan | None:
        """The reference from ``start`` at time t [s] with ``compensator`` (xi, eta) to the
        plan's goal with ``goal`` (xi_g, eta_g) (:func:`replan`), None where none exists."""
        plan = self.plan
        xi, eta = (compensator[0], goal[0]), (compensator[1], goal[1])
        return replan(arm, start, plan.goal, plan.duration - t, xi, eta, plan, self.floor)


@dataclass(frozen=True)
class Replan:
    """A re-planned reference: the CP's degree-7 polynomials ``coefficients`` (2, 8) over
    ``duration`` [s] from the measured state to the plan's goal, with the compensator values
    ``xi``, ``eta`` at its ends, the sign of gamma and ``min_gamma`` (t, gamma). It is what the
    law tracks (:meth:`flat_at`): the joint trajectory a :class:`~passive_arm.trajectory.Plan`
    samples on its grid is not built (the re-plans are made inside the control loop)."""

    coefficients: Array = field(repr=False)
    duration: float
    xi: tuple[float, float]
    eta: tuple[float, float]
    sign: float
    min_gamma: tuple[float, float]

    @cached_property
    def _rows(self) -> Array:
        table = polynomial.derivative_table(self.coefficients, self.duration, FLAT_ORDERS)
        return table.reshape(polynomial.DEGREE + 1, -1)

    def flat_at(self, t: float) -> Array:
        """CP derivatives 0..4 (5, 2) at one time t [s], clamped to [0, T]."""
        return polynomial.flat_at(self._rows, self.duration, t)


def replan(
    arm: Arm,
    start: LinkState,
    goal: LinkState,
    duration: float,
    xi: tuple[float, float],
    eta: tuple[float, float],
    plan: Plan,
    floor: float,
) -> Replan | None:
    """The polynomials from ``start`` to ``goal`` in ``duration`` [s] with compensator values
    ``xi``, ``eta`` (Section 4), where they keep gamma of ``plan``'s sign with min |gamma| >=
    ``floor`` [m/s^2] and the link-3 base within reach on ``plan``'s branch with the actuated
    Jacobian's conditioning >= :data:`CONDITIONING_MARGIN` on :data:`CHECKS` samples; None
    otherwise. The planner's other checks (the URDF's effort and velocity limits) are left to
    the safety layer, which acts on what is commanded."""
    if not duration > 0.0:
        return None
    try:
        sign = gamma_sign(arm, start, goal, xi[0], xi[1])
    except PassiveArmError:
        return None
    flags_s = flat_outputs(start.as_array(), xi[0], eta[0], arm.K, arm.gravity)
    flags_g = flat_outputs(goal.as_array(), xi[1], eta[1], arm.K, arm.gravity)
    with np.errstate(all="ignore"):
        try:
            coefficients = polynomial.septic_coefficients(flags_s.T, flags_g.T, duration)
            t_min, gamma_min = minimum_gamma(coefficients, duration, arm.gravity)
        except (ZeroDivisionError, OverflowError, np.linalg.LinAlgError):
            return None
        if sign != plan.sign or not (np.all(np.isfinite(coefficients)) and gamma_min >= floor):
            return None
        times = np.linspace(0.0, duration, CHECKS)
        flat = polynomial.evaluate(coefficients, times, duration, 3)
        w = flat[:, 2] - arm.gravity  # y_ddot - g = gamma (cos theta, sin theta) (D5)
        theta = np.arctan2(sign * w[:, 1], sign * w[:, 0])
        base = flat[:, 0] - arm.K * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        _, conditioning = kinematics.branch_positions(arm, base, plan.branch)
    if not np.all(conditioning >= CONDITIONING_MARGIN):  # NaN where out of reach
        return None
    return Replan(coefficients, duration, xi, eta, sign, (t_min, sign * gamma_min))
