"""The baselines are real solutions of the arm's dynamics: no passive torque, boundary conditions
met; and the comparison table has every planner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from passive_arm import MOTION_TO_REST, REST_TO_REST, LinkState
from passive_arm.baselines.arai import arai_plan
from passive_arm.baselines.compare import HEADER, compare
from passive_arm.baselines.flatsys import flatsys_plan
from passive_arm.exceptions import BaselineTaskError


def _ends(motion, task) -> None:
    link = motion.link
    assert np.allclose(link.p[0], [task.start.x, task.start.y], atol=1e-7)
    assert np.allclose(link.p[-1], [task.goal.x, task.goal.y], atol=1e-7)
    assert math.remainder(link.theta[-1] - task.goal.theta, 2 * math.pi) == pytest.approx(
        0, abs=1e-7
    )
    assert np.allclose(link.pd[-1], 0.0, atol=1e-7) and abs(link.thetad[-1]) < 1e-7


def test_arai_maneuvers_need_no_passive_torque(rrr) -> None:
    motion = arai_plan(rrr, REST_TO_REST.start, REST_TO_REST.goal, 10.0)
    assert np.max(np.abs(motion.tau[:, 2])) < 1e-8
    assert motion.link.stops == 2
    _ends(motion, REST_TO_REST)
    # during the rotation the CP stays still
    cp = motion.link.p + rrr.K * np.column_stack(
        [np.cos(motion.link.theta), np.sin(motion.link.theta)]
    )
    turning = np.abs(motion.link.thetad) > 1e-6
    assert np.ptp(cp[turning], axis=0).max() < 1e-9


def test_arai_needs_rest_states(rrr) -> None:
    with pytest.raises(ValueError, match="from rest to rest"):
        arai_plan(rrr, MOTION_TO_REST.start, MOTION_TO_REST.goal, 10.0)
    with pytest.raises(ValueError, match="parallel"):
        arai_plan(rrr, LinkState(0.5, 1.0, 0.0), LinkState(1.5, 1.5, 0.0), 10.0)
    with pytest.raises(BaselineTaskError, match=r"^Arai et al. \(3 phases\): its maneuvers go"):
        arai_plan(rrr, MOTION_TO_REST.start, MOTION_TO_REST.goal, 10.0)


@pytest.mark.parametrize("task", [REST_TO_REST, MOTION_TO_REST], ids=lambda t: t.name)
def test_flatsys_plan_is_exact(rrr, task) -> None:
    motion = flatsys_plan(rrr, task.start, task.goal, task.duration, task.xi, task.eta, samples=801)
    assert np.max(np.abs(motion.tau[:, 2])) < 1e-8
    _ends(motion, task)


def test_crocoddyl_reaches_the_goal_within_the_limits(rrr) -> None:
    from passive_arm.baselines.crocoddyl_ocp import crocoddyl_plan

    motion = crocoddyl_plan(rrr, REST_TO_REST.start, REST_TO_REST.goal, 10.0)
    link = motion.link
    assert np.allclose(link.p[-1], [REST_TO_REST.goal.x, REST_TO_REST.goal.y], atol=1e-3)
    assert math.remainder(link.theta[-1] - REST_TO_REST.goal.theta, 2 * math.pi) == pytest.approx(
        0.0, abs=1e-3
    )
    assert np.all(np.abs(motion.tau[:, :2]) <= rrr.effort_limits[:2])
    # the knots obey the arm's dynamics: what their finite-difference accelerations would ask of
    # the passive joint is small against the actuated torques
    assert np.max(np.abs(motion.tau[:, 2])) < 0.05 * np.max(np.abs(motion.tau[:, :2]))


def test_comparison_table(rrr) -> None:
    rows = compare(rrr, REST_TO_REST, samples=201)
    planners = [r.planner for r in rows]
    assert len(planners) == 6 and "Arai et al. (3 phases)" in planners
    assert any(p.startswith("Crocoddyl") for p in planners)
    assert all(r.passive_torque < 1e-8 for r in rows if not r.planner.startswith("Crocoddyl"))
    assert HEADER.count("|") > 8 and rows[0].markdown_row().startswith("| rest_to_rest |")
