"""Closed-loop tracking: sampled-data error against the control period, the hold mode after the
plan, the singularity guard, robustness scenarios and bad input."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from passive_arm import (
    REST_TO_REST,
    InitialStateError,
    InvalidGainsError,
    InvalidTimeStepError,
    LinkState,
    WorkspaceError,
    plan_motion,
)
from passive_arm.controllers import compensator_step
from passive_arm.plants import make_plant, perturbed
from passive_arm.results import BASE_COLUMNS
from passive_arm.robustness import robustness_scenarios
from passive_arm.tasks import TRACKING_START
from passive_arm.tracking import initial_joints, track


def test_sampled_data_error_shrinks_with_the_control_period(plan) -> None:
    """Starting on the plan, only the zero-order hold makes an error: first order in the period."""
    errors = []
    for period in (4e-3, 2e-3, 1e-3):
        result = track(plan, dt=1e-3, control_period=period, t_end=3.0)
        errors.append(np.max(np.linalg.norm(result.cp_error, axis=1)))
    continuous = track(plan, dt=2e-3, t_end=1.0)
    assert np.max(np.linalg.norm(continuous.cp_error, axis=1)) < 1e-9
    assert errors[0] > errors[1] > errors[2] > 0.0
    for coarse, fine in itertools.pairwise(errors):
        assert 1.5 < coarse / fine < 3.0


def test_compensator_step_integrates_the_held_inputs() -> None:
    """Between samples eta' = alpha1 and xi' = eta - 2 thetad alpha2 with held inputs: RK4 is
    exact (quadratic in time), Euler misses the alpha1 h^2 / 2 term; arrays step like floats."""
    thetad, alpha1, alpha2 = 0.5, 0.3, -0.2
    h, xi, eta = 0.01, -0.1, 0.05
    exact_eta = eta + 0.3 * h
    exact_xi = xi + (eta - 2 * 0.5 * -0.2) * h + 0.5 * 0.3 * h**2
    step = compensator_step(xi, eta, thetad, alpha1, alpha2, h, "rk4")
    assert step == pytest.approx((exact_xi, exact_eta))
    euler = compensator_step(xi, eta, thetad, alpha1, alpha2, h, "euler")
    assert euler[0] == pytest.approx(exact_xi - 0.5 * 0.3 * h**2) and euler[1] == exact_eta
    arrays = compensator_step(np.full(3, xi), np.full(3, eta), thetad, alpha1, alpha2, h)
    assert np.allclose(arrays[0], exact_xi) and np.allclose(arrays[1], exact_eta)


def test_hold_mode_keeps_the_arm_at_rest_after_the_plan(rrr) -> None:
    short = plan_motion(rrr, LinkState(1.0, 1.0, 0.0), LinkState(1.0, 1.2, 0.5), 3.0, (-0.2, -0.2))
    result = track(short, dt=2e-3, t_end=4.0)
    assert [(e.kind, e.time) for e in result.events] == [("end_of_plan", 3.0)]
    after = result.t >= 3.0
    assert set(np.array(result.mode)[after]) == {"hold"}
    # tracking leaves ~1e-7 at T; the hold brakes the base and adds nothing
    assert np.max(np.abs(result.qd[after])) < 1e-5
    assert result.error_at(4.0) < 1e-5


def test_singularity_guard_holds_instead_of_dividing(rrr, plan) -> None:
    """With 10 % heavier links than modelled, gamma reaches zero: an event, a hold, no NaN."""
    plant = make_plant(rrr, mass_scale=1.1)
    result = track(plan, TRACKING_START, dt=2e-3, t_end=1.5, plant=plant)
    assert [e.kind for e in result.events] == ["singularity"]
    assert np.all(np.isfinite(result.q))
    k = int(np.searchsorted(result.t, result.events[0].time))
    assert set(result.mode[k:]) == {"hold"} and set(result.mode[:k]) == {"track"}
    # gamma keeps its sign while tracking, and is near zero where the guard acted
    gamma = result.channel("gamma")
    assert np.all(gamma[:k] * plan.sign > 0.0)
    assert abs(gamma[k]) < 0.05


def test_robustness_scenarios_stay_bounded_or_report(rrr, plan) -> None:
    """(s+2)^4 takes a pure position error down to 0.15 of itself in 3 s: exact and noisy
    measurements must get below 0.25; the others must shrink the error or report why not."""
    peaks = np.abs(plan.torques(plan.times(501))[:, :2]).max(axis=0)
    for scenario in robustness_scenarios(rrr, peaks):
        settings = {"dt": 2e-3, "control_period": 2e-3, "t_end": 3.0}
        result = track(plan, TRACKING_START, plant=scenario.plant, **settings)
        assert np.all(np.isfinite(result.q)), scenario.name
        kinds = {e.kind for e in result.events}
        if scenario.name in ("exact", "noise"):
            assert not kinds, scenario.name
            assert result.error_at(3.0) < 0.25 * result.error_at(0.0), scenario.name
        else:
            bounded = result.error_at(result.t[-1]) < result.error_at(0.0)
            assert bounded or kinds & {"singularity", "diverged"}, scenario.name


def test_perturbed_arm_changes_what_it_says(rrr) -> None:
    heavy = perturbed(rrr, mass_scale=1.1, K_scale=1.05)
    assert heavy.m3 == pytest.approx(1.1 * rrr.m3)
    assert pytest.approx(1.05 * rrr.K) == heavy.K
    q = np.array([0.3, 1.0, -0.5])
    M, M_heavy = rrr.mass_matrix(q), heavy.mass_matrix(q)
    assert M_heavy[0, 0] > 1.05 * M[0, 0]


def test_tracking_csv(plan, tmp_path) -> None:
    result = track(plan, dt=5e-3, t_end=0.1)
    path = tmp_path / "track.csv"
    result.write_csv(str(path))
    lines = path.read_text().splitlines()
    assert (
        lines[0]
        == ",".join((*BASE_COLUMNS, "gamma", "xi", "eta"))
        == ("t,q1,q2,q3,qd1,qd2,qd3,tau1,tau2,cp_x,cp_y,cp_x_ref,cp_y_ref,gamma,xi,eta")
    )
    assert len(lines) == 1 + 21


def test_initial_state_outside_the_workspace(plan) -> None:
    with pytest.raises(
        WorkspaceError,
        match=r"^initial state: the passive joint 'joint3' at \(4, 0\) m in the plane frame",
    ):
        track(plan, LinkState(4.0, 0.0, 0.0))


def test_initial_joints_follow_the_planners_limit_rule(rrr) -> None:
    """Joint 1 limited to [2 pi - 0.5, 2 pi + 1.5]: the plan and the initial joints agree on the
    turn, rather than the tracking set-up refusing a start the planner accepted."""
    lower, upper = rrr.lower_limits.copy(), rrr.upper_limits.copy()
    lower[0], upper[0] = 2.0 * math.pi - 0.5, 2.0 * math.pi + 1.5
    plan = REST_TO_REST.plan(dataclasses.replace(rrr, lower_limits=lower, upper_limits=upper))
    q0, qd0 = initial_joints(plan, plan.start)
    assert np.allclose(q0, plan.joints([0.0]).q[0], atol=1e-12) and np.allclose(qd0, 0.0)
    assert lower[0] <= initial_joints(plan, TRACKING_START)[0][0] <= upper[0]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dt": 0.0}, "dt must be a positive number of seconds, got 0.0"),
        ({"dt": -1e-3}, "dt must be a positive number of seconds"),
        ({"control_period": -1.0}, "control period must be a positive number of seconds"),
        ({"control_period": 1e-4}, "control period (at least dt = 0.001 s"),
        ({"t_end": 0.0}, "t_end must be a positive number of seconds"),
    ],
)
def test_bad_steps(plan, kwargs, message) -> None:
    with pytest.raises(InvalidTimeStepError) as info:
        track(plan, **kwargs)
    assert message in str(info.value)


@pytest.mark.parametrize("poles", [[0.0], [1.0], [-1.0, -2.0, 0.5, -1.0]])
def test_unstable_poles(plan, poles) -> None:
    with pytest.raises(InvalidGainsError, match="open left half-plane"):
        track(plan, poles=poles)


@pytest.mark.parametrize("xi0", [0.0, 0.1, -1e-4])
def test_initial_xi_at_the_singularity(plan, xi0) -> None:
    with pytest.raises(InitialStateError, match="must have the plan's sign"):
        track(plan, xi0=xi0)
