"""Automatic compensator choice: better than the paper's values, and never below its margin."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import MOTION_TO_REST, REST_TO_REST, LinkState, SingularityError
from passive_arm.exceptions import InvalidMarginError
from passive_arm.optimize import optimize_compensator


@pytest.mark.parametrize("task", [REST_TO_REST, MOTION_TO_REST], ids=lambda t: t.name)
def test_margin_objective_widens_the_margin(rrr, task) -> None:
    found = optimize_compensator(
        rrr, task.start, task.goal, task.duration, xi=task.xi, eta=task.eta
    )
    paper = task.plan(rrr)
    assert found.initial_min_gamma == pytest.approx(abs(paper.min_gamma[1]))
    assert found.min_gamma > 2.0 * found.initial_min_gamma
    _check_plan(found.plan, task)


@pytest.mark.parametrize("margin", [0.03, 0.06])
def test_torque_objective_keeps_its_margin(rrr, margin) -> None:
    task = REST_TO_REST
    found = optimize_compensator(
        rrr,
        task.start,
        task.goal,
        task.duration,
        xi=task.xi,
        eta=task.eta,
        objective="torque",
        margin=margin,
    )
    assert found.min_gamma >= margin
    sample = found.plan.sample(found.plan.times(2001))
    assert np.min(np.abs(sample.link.gamma)) >= margin * (1 - 1e-9)
    assert found.peak_torque < found.initial_peak_torque
    _check_plan(found.plan, task)


def _check_plan(plan, task) -> None:
    sample = plan.sample(plan.times(1001))
    assert np.max(np.abs(sample.tau[:, 2])) < 1e-8
    link = plan.link([0.0, task.duration])
    assert np.allclose([link.x, link.y], [[task.start.x, task.goal.x], [task.start.y, task.goal.y]])
    assert np.allclose(link.xi, plan.xi) and np.allclose(link.eta, plan.eta)


def test_pure_translation_has_no_plan_with_a_margin(rrr) -> None:
    """One segment cannot translate the link along itself: gamma must change sign."""
    start, goal = LinkState(0.5, 1.0, 0.0), LinkState(1.5, 1.0, 0.0)
    with pytest.raises(SingularityError, match="split the motion in two phases"):
        optimize_compensator(rrr, start, goal, 10.0, objective="torque", margin=0.05)


def test_bad_margin(rrr) -> None:
    with pytest.raises(InvalidMarginError, match="positive number of m/s"):
        optimize_compensator(rrr, REST_TO_REST.start, REST_TO_REST.goal, 10.0, margin=0.0)


def test_no_plan_within_the_effort_limits(rrr) -> None:
    """In 1 s the rest-to-rest task needs far more than the URDF's 500 and 300 N m."""
    from passive_arm.exceptions import OptimizationError

    with pytest.raises(OptimizationError, match="within the URDF's effort limits"):
        optimize_compensator(
            rrr, REST_TO_REST.start, REST_TO_REST.goal, 1.0, objective="torque", max_evaluations=60
        )


def test_unknown_objective(rrr) -> None:
    from passive_arm.exceptions import UnknownObjectiveError

    with pytest.raises(
        UnknownObjectiveError, match=r"^unknown objective 'speed'; choose 'margin' or 'torque'$"
    ):
        optimize_compensator(rrr, REST_TO_REST.start, REST_TO_REST.goal, 10.0, objective="speed")
