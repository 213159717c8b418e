"""The robust controller: it reaches the goal where the flat controller stops, its estimators find
the plant's K, friction and mass scale, and it refuses options it cannot use."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import (
    TRACKING_START,
    InvalidControllerOptionError,
    InvalidControllerSettingError,
    RobustController,
    kinematics,
    make_controller,
    make_plant,
    simulate,
)
from passive_arm.tracking import initial_joints


@pytest.fixture(scope="module")
def robust(plan) -> RobustController:
    controller = make_controller(plan, "robust", period=1e-3)
    assert isinstance(controller, RobustController)
    return controller


def _run(controller, plan, t_end, **plant_options):
    q0, qd0 = initial_joints(plan, TRACKING_START)
    plant = make_plant(plan.arm, **plant_options)
    return simulate(controller, q0, qd0, t_end, plant=plant, dt=1e-3)


def _model_cp_error(result, plan) -> float:
    """|goal CP - CP| at the end of the run, the CP of the controller's (nominal) model."""
    cp = kinematics.cp_position(plan.arm, result.q[-1:])[0]
    return float(np.linalg.norm(plan.flat([plan.duration])[0, 0] - cp))


@pytest.mark.parametrize("error", [{"mass_scale": 1.1}, {"K_scale": 1.05}])
def test_reaches_the_goal_where_the_flat_controller_stops(plan, robust, error) -> None:
    flat = _run(make_controller(plan, "flat"), plan, 2.0, **error)
    assert "singularity" in [e.kind for e in flat.events]
    result = _run(robust, plan, plan.duration, **error)
    kinds = [e.kind for e in result.events]
    assert "singularity" not in kinds and "diverged" not in kinds
    assert result.t[-1] == pytest.approx(plan.duration)
    assert _model_cp_error(result, plan) < 0.01


def test_estimators_find_the_plant(plan, robust) -> None:
    """K from the passive-link equation (D1), friction with D9's sign, mass scale from the
    energy balance (D8), within 3 % on a plant with all three errors."""
    result = _run(robust, plan, 6.0, mass_scale=1.1, K_scale=1.05, passive_damping=0.01)
    assert "singularity" not in [e.kind for e in result.events]
    found = robust.estimates
    true = (1.05 * plan.arm.K, 0.01, 1.1)
    for estimate, value in zip((found.K, found.damping, found.mass_scale), true, strict=True):
        assert abs(estimate / value - 1.0) < 0.03


def test_chosen_compensator_values_widen_the_margin(plan, robust) -> None:
    """The boundary values (xi_s, eta_s, xi_g, eta_g) keep |gamma| at least twice as far from
    the singularity as the plan's own, with lower torques."""
    from passive_arm import plan_motion

    xi_s, eta_s, xi_g, eta_g, kept = robust.boundary
    chosen = plan_motion(
        plan.arm, plan.start, plan.goal, plan.duration, (xi_s, xi_g), (eta_s, eta_g)
    )
    assert abs(chosen.min_gamma[1]) >= 1.9 * abs(plan.min_gamma[1])
    assert kept == pytest.approx(abs(chosen.min_gamma[1]), rel=1e-9)
    times = plan.times(2001)
    peak = np.abs(chosen.torques(times)[:, :2]).max(axis=0)
    assert np.all(peak < 0.8 * np.abs(plan.torques(times)[:, :2]).max(axis=0))


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"compensator": "best"}, "option compensator must be one of 'torque', 'margin', 'plan'"),
        ({"margin": -1.0}, "option margin must be a positive number, got -1.0"),
        ({"replan_period": 0.0}, "option replan_period must be a positive number or None"),
        ({"observer_bandwidth": float("nan")}, "option observer_bandwidth must be a positive"),
        ({"forgetting": 1.5}, r"option forgetting must be a number in \(0, 1\], got 1.5"),
        ({"rescue_margin": 0.1}, "option rescue_margin must be smaller than margin = 0.05"),
        ({"torque_limits": (80.0, -1.0)}, r"torque_limits must be two positive numbers \(\|tau1"),
    ],
)
def test_bad_options(plan, options, message) -> None:
    with pytest.raises(InvalidControllerSettingError, match=message):
        make_controller(plan, "robust", **options)


def test_unknown_option_lists_the_robust_options(plan) -> None:
    with pytest.raises(
        InvalidControllerOptionError, match=r"takes no option gain; .*replan_period"
    ):
        make_controller(plan, "robust", gain=2.0)


def test_a_replan_from_the_plan_is_the_rest_of_the_plan(plan) -> None:
    """A degree-7 polynomial restricted to [t, T] meets the same eight boundary conditions, so
    re-planning from a state on the plan, with the plan's compensator there, changes nothing."""
    from passive_arm import LinkState
    from passive_arm.controllers.replanning import Replanner

    t = 4.0
    link = plan.link(np.array([t]))
    start = LinkState(
        *(float(getattr(link, k)[0]) for k in ("x", "y", "theta", "xd", "yd", "thetad"))
    )
    replanner = Replanner(plan, (plan.xi[1], plan.eta[1]), 0.05, 1e-3)
    compensator = (float(link.xi[0]), float(link.eta[0]))
    rest = replanner.plan_from(plan.arm, start, t, compensator, replanner.goal)
    assert rest is not None
    for s in np.linspace(0.0, plan.duration - t, 7):
        assert np.allclose(rest.flat_at(s), plan.flat_at(t + s), rtol=1e-7, atol=1e-9)


def test_the_rescue_keeps_a_frictional_run_going(plan) -> None:
    """With a friction of 0.01 it does not estimate, gamma comes within the rescue margin in the
    link's first spin: the compensator is restarted and the run reaches the goal, never holding
    before T."""
    controller = make_controller(plan, "robust", estimate_link=False, safety=False)
    result = _run(controller, plan, plan.duration, passive_damping=0.01)
    kinds = [e.kind for e in result.events]
    assert "replan" in kinds and "singularity" not in kinds
    assert all(m == "track" for m, t in zip(result.mode, result.t, strict=True) if t < 10.0)
    assert _model_cp_error(result, plan) < 0.01
    # that run needs 745 N m on joint 1: within the URDF's 500 N m (the safety layer, the
    # default) it saturates but does not stop
    limited = _run(make_controller(plan, "robust", estimate_link=False), plan, plan.duration,
                   passive_damping=0.01)  # fmt: skip
    assert not {"singularity", "safe_stop", "diverged"} & {e.kind for e in limited.events}
    assert np.all(np.abs(limited.tau) <= plan.arm.effort_limits[:2])


def test_a_plan_shorter_than_the_estimation_window_is_refused(rrr) -> None:
    from passive_arm import InvalidControllerSettingError, LinkState, plan_motion

    short = plan_motion(
        rrr, LinkState(1.0, 1.0, 0.0), LinkState(1.0, 1.2, 0.5), 0.05, (-0.2, -0.2),
        allow_over_limits=True,
    )  # fmt: skip
    with pytest.raises(
        InvalidControllerSettingError,
        match=r"estimation_window must be at most the plan's duration, 0\.05 s, got 0\.1",
    ):
        make_controller(short, "robust", period=1e-3)


def test_a_K_estimate_no_rigid_link_has_is_not_adopted(plan, monkeypatch) -> None:
    """An estimate at or below d3 (the passive link's centre of mass) would need a negative I3:
    the controller keeps the nominal K instead of failing to build that model; a confident one
    above d3 is adopted."""
    from passive_arm.controllers.estimators import LinkEstimate
    from passive_arm.plants.errors import perturbed

    controller = make_controller(plan, "robust", period=1e-3, safety=False)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    controller.reset(q0, qd0)
    arm = plan.arm
    for K, adopted in ((0.9 * arm.d3, arm.K), (arm.d3, arm.K), (1.1 * arm.K, 1.1 * arm.K)):
        found = LinkEstimate(K, 0.0, 0.0, 1e-6, 1.0, 1.0, arm.m3 * arm.d3)
        monkeypatch.setattr(controller._link, "estimate", lambda found=found: found)
        scale = controller._estimated_scale()  # None: the current (nominal) model kept
        model = arm if scale is None else perturbed(arm, 1.0, scale)
        assert abs(model.K - adopted) <= 1e-9 * adopted
