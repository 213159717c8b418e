"""Plans that cannot be trusted are refused: lost arithmetic, the URDF's limits, true peaks."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from passive_arm import REST_TO_REST, plan_motion, summarize
from passive_arm.cli import main
from passive_arm.exceptions import OverLimitError, OverLimitWarning, UntrustedPlanError
from passive_arm.model import Arm
from passive_arm.tasks import MOTION_TO_REST

START, GOAL, XI, ETA = REST_TO_REST.start, REST_TO_REST.goal, REST_TO_REST.xi, REST_TO_REST.eta


@pytest.mark.parametrize("duration", [1e-300, 1e-6, 1e308])
def test_durations_beyond_the_planners_arithmetic_are_refused(rrr: Arm, duration: float) -> None:
    with pytest.raises(
        UntrustedPlanError, match=re.escape(f"the plan for T = {duration:g} s cannot be")
    ):
        plan_motion(rrr, START, GOAL, duration, XI, ETA, allow_over_limits=True)


@pytest.mark.parametrize("duration", ["1e-300", "1e-6", "1e308"])
def test_the_cli_refuses_them_in_one_line(
    duration: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plan", "--duration", duration, "--allow-over-limits"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot be trusted" in err


def test_a_plan_over_the_urdf_limits_names_the_joint_time_value_and_limit(rrr: Arm) -> None:
    with pytest.raises(OverLimitError) as caught:
        plan_motion(rrr, START, GOAL, 3.0, XI, ETA)
    first = caught.value.violations[0]
    assert first.joint == "joint1" and first.quantity == "torque" and first.limit == 500.0
    assert first.value > 500.0 and 0.0 <= first.time <= 3.0
    assert all(v.time >= first.time for v in caught.value.violations)
    message = str(caught.value)
    assert f"joint 'joint1' reaches a torque of {first.value:.4g} N m at t = " in message
    assert "beyond its URDF effort limit 500 N m" in message and "allow_over_limits" in message
    # the plan really exceeds the limit where the error says
    with pytest.warns(OverLimitWarning):
        kept = plan_motion(rrr, START, GOAL, 3.0, XI, ETA, allow_over_limits=True)
    tau = kept.torques([first.time])
    assert abs(tau[0, 0]) == pytest.approx(first.value)


def test_allow_over_limits_keeps_the_plan_with_a_warning(rrr: Arm) -> None:
    with pytest.warns(OverLimitWarning, match="plan kept over the URDF's limits: joint 'joint1'"):
        plan = plan_motion(rrr, START, GOAL, 3.0, XI, ETA, allow_over_limits=True)
    assert plan.duration == 3.0


def test_the_cli_refuses_over_limits_unless_allowed(
    tmp_path: object, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plan", "--duration", "3"]) == 2
    assert "beyond its URDF effort limit 500 N m" in capsys.readouterr().err
    assert main(["plan", "--duration", "3", "--allow-over-limits"]) == 0
    captured = capsys.readouterr()
    assert "warning: plan kept over the URDF's limits" in captured.err
    assert "peak |tau| of joint1" in captured.out


def test_the_papers_examples_are_within_the_bundled_limits(rrr: Arm) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for task in (REST_TO_REST, MOTION_TO_REST):
            task.plan(rrr)


def test_the_summary_peaks_are_the_plans_not_the_samples(rrr: Arm) -> None:
    plan = REST_TO_REST.plan(rrr)
    coarse = plan.sample(plan.times(5))
    summary = summarize(plan, coarse)
    dense = np.abs(plan.torques(plan.times(200_001))[:, :2]).max(axis=0)
    assert np.all(summary.peak_torques >= np.abs(coarse.tau[:, :2]).max(axis=0))
    assert summary.peak_torques == pytest.approx(dense, rel=1e-6)
    assert np.all(summary.peak_torques >= dense * (1 - 1e-9))
