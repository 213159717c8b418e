"""The time-varying LQR: its linearization is the derivative of ABA, its discrete model one period
of the plant to second order, and its gains take the paper's off-path start back to the plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from passive_arm import (
    BUNDLED_ROBOTS,
    REST_TO_REST,
    TRACKING_START,
    ControllerStateError,
    EventKind,
    InvalidMeasurementError,
    InvalidTimeStepError,
    InvalidWeightsError,
    LinkState,
    Mode,
    PlanTooShortError,
    TVLQRController,
    make_controller,
    make_plant,
    plan_motion,
    simulate,
    simulate_open_loop,
)
from passive_arm.controllers.base import MIN_PLAN_PERIODS
from passive_arm.controllers.tvlqr import discretize
from passive_arm.dynamics import forward_dynamics, inverse_dynamics, linearized_dynamics
from passive_arm.kinematics import wrap_angle
from passive_arm.tracking import initial_joints


@pytest.fixture(scope="module")
def controller(plan):
    return make_controller(plan, "tvlqr")


@pytest.fixture(scope="module")
def short_plan(rrr):
    return plan_motion(
        rrr, LinkState(1.0, 1.0, 0.0), LinkState(1.0, 1.2, 0.5), 1.0, (-0.2, -0.2),
        allow_over_limits=True,  # a fast motion: the controller's mechanics, not the URDF's limits
    )  # fmt: skip


def _state_error(plan, result) -> np.ndarray:
    """|x - x_plan| along a run, revolute position errors wrapped [rad, rad/s]."""
    reference = plan.sample(np.minimum(result.t, plan.duration)).joints
    error = np.hstack((wrap_angle(result.q - reference.q), result.qd - reference.qd))
    return np.asarray(np.linalg.norm(error, axis=1))


def test_error_from_the_papers_off_path_start_decays(plan, controller) -> None:
    q0, qd0 = initial_joints(plan, TRACKING_START)
    result = simulate(controller, q0, qd0, plan.duration)
    error = _state_error(plan, result)
    per_second = error[:-1].reshape(10, -1).max(axis=1)
    assert np.all(np.diff(per_second) < 0.0)  # the worst error of each second shrinks
    assert error[-1] < 0.1 * error[0]
    assert result.error_at(plan.duration) < 0.8 * result.error_at(0.0)  # the CP error too
    assert [(e.kind, e.time) for e in result.events] == [(EventKind.END_OF_PLAN, plan.duration)]
    assert controller.mode == Mode.HOLD and controller.compensator is None


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_linearization_is_the_derivative_of_aba(arms, name) -> None:
    arm = arms[name]
    rng = np.random.default_rng(3)
    q, qd, tau = rng.uniform(-1.0, 1.0, (3, 4, 3))
    model = linearized_dynamics(arm, q, qd, tau)
    eps = 1e-6
    for k in range(len(q)):
        columns = []
        for i in range(8):
            step = np.zeros(9)  # (q, qd, tau): the actuated torques are entries 6 and 7
            step[i] = eps
            plus = forward_dynamics(arm, q[k] + step[:3], qd[k] + step[3:6], tau[k] + step[6:])
            minus = forward_dynamics(arm, q[k] - step[:3], qd[k] - step[3:6], tau[k] - step[6:])
            columns.append((plus - minus) / (2.0 * eps))
        numeric = np.array(columns).T
        assert np.allclose(model.A[k, 3:], numeric[:, :6], rtol=1e-6, atol=1e-6)
        assert np.allclose(model.B[k, 3:], numeric[:, 6:], rtol=1e-6, atol=1e-6)
        assert np.array_equal(model.A[k, :3], np.hstack((np.zeros((3, 3)), np.eye(3))))
        assert not np.any(model.B[k, :3])


def _flow_jacobian(arm, x: np.ndarray, u: np.ndarray, h: float) -> np.ndarray:
    """d x(h) / d (x(0), u) (6, 8) of the plant under torques u held over h [s], by central
    differences of a fine RK4 run."""
    eps = 1e-5

    def flow(z: np.ndarray) -> np.ndarray:
        _, q, qd = simulate_open_loop(arm, z[:3], z[3:6], lambda t, q, qd: z[6:], h, h / 50)
        return np.concatenate((q[-1], qd[-1]))

    z = np.concatenate((x, u))
    return np.array([(flow(z + d) - flow(z - d)) / (2 * eps) for d in np.eye(8) * eps]).T


def test_discrete_model_is_one_period_of_the_plant_to_second_order(plan) -> None:
    """Linearized mid-period under the plan's torque there, held: the local error of [A_d B_d]
    shrinks like h^3 (8 times per halving); Euler's at the knot only like h^2."""
    ours, euler = [], []
    for h in (0.02, 0.01, 0.005):
        knot, middle = plan.sample([3.0]), plan.sample([3.0 + 0.5 * h])
        x = np.concatenate((knot.joints.q[0], knot.joints.qd[0]))
        exact = _flow_jacobian(plan.arm, x, middle.tau[0, :2], h)
        model = linearized_dynamics(plan.arm, middle.joints.q, middle.joints.qd, middle.tau)
        step = discretize(model, h)
        ours.append(np.abs(np.hstack((step.A[0], step.B[0])) - exact).max())
        start = linearized_dynamics(plan.arm, knot.joints.q, knot.joints.qd, middle.tau)
        forward = np.hstack((np.eye(6) + start.A[0] * h, start.B[0] * h))
        euler.append(np.abs(forward - exact).max())
    ratios = np.array(ours[:-1]) / np.array(ours[1:])
    assert np.all((ratios > 7.0) & (ratios < 9.0)), ratios
    assert ours[-1] < 0.01 * euler[-1]


def test_on_the_plan_update_is_the_torque_mid_period_and_wraps_angles(plan, controller) -> None:
    sample = plan.sample([2.0])
    q, qd = sample.joints.q[0], sample.joints.qd[0]
    controller.reset(q, qd)
    middle = plan.torques([2.0 + 0.5 * controller.period])[0, :2]
    assert np.allclose(controller.update(2.0, q, qd), middle, atol=1e-12)
    off = q + np.array([0.01, -0.02, 0.03])
    turned = off + 2.0 * math.pi * np.array([1.0, -1.0, 3.0])
    # the law at one time (evaluate: no period passes, the clock is not stepped)
    assert np.allclose(controller.evaluate(2.0, turned, qd), controller.evaluate(2.0, off, qd))
    assert controller.events == [] and controller.mode == Mode.TRACK


def test_after_the_plan_it_holds_the_goal_at_rest_with_the_last_gain(plan, controller) -> None:
    goal = plan.sample([plan.duration]).joints
    q, rest = goal.q[0], np.zeros(3)
    static = inverse_dynamics(plan.arm, q, rest, rest)[0, :2]  # not the plan's torque at T
    controller.reset(q, rest)
    assert np.allclose(controller.update(plan.duration, q, rest), static, atol=1e-12)
    off = q + np.array([0.01, 0.0, 0.0])
    tau = controller.update(plan.duration + 1.0, off, rest)
    assert np.allclose(tau, static - controller.gains[-1][:, 0] * 0.01, atol=1e-12)
    assert [e.kind for e in controller.events] == [EventKind.END_OF_PLAN]
    assert controller.mode == Mode.HOLD
    controller.reset(q, rest)
    assert controller.events == [] and controller.mode == Mode.TRACK


def test_the_hold_keeps_the_arm_near_the_goal(plan, controller) -> None:
    """At rest the arm holds still: the torques after T are those of rest at the goal, which
    the plan's torques at T (an acceleration along link 3, xi_g) are not."""
    q0, qd0 = initial_joints(plan, TRACKING_START)
    result = simulate(controller, q0, qd0, plan.duration + 2.0)
    after = result.t >= plan.duration
    drift = np.linalg.norm(result.cp[after] - result.cp[after][0], axis=1).max()
    assert drift < 0.1 * result.error_at(0.0)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_from_the_plans_start_the_loop_stays_on_the_plan_to_second_order(arms, name) -> None:
    """Held over a period, the plan's torques at mid-period leave the plan by O(h^3) a period:
    the CP error of the whole run is O(h^2), 4 times smaller per halving of the period."""
    plan = REST_TO_REST.plan(arms[name])
    q0, qd0 = initial_joints(plan, plan.start)
    errors = []
    for period in (0.02, 0.01):
        result = simulate(make_controller(plan, "tvlqr", period), q0, qd0, 5.0, dt=period / 10)
        errors.append(np.linalg.norm(result.cp_error, axis=1).max())
    assert 3.5 < errors[0] / errors[1] < 4.6, errors


def test_with_a_heavier_arm_it_tracks_without_stopping(rrr, plan) -> None:
    q0, qd0 = initial_joints(plan, TRACKING_START)
    controller = make_controller(plan, "tvlqr", period=1e-3)
    result = simulate(controller, q0, qd0, plan.duration, plant=make_plant(rrr, mass_scale=1.1))
    assert [e.kind for e in result.events] == [EventKind.END_OF_PLAN]
    assert all(mode == Mode.TRACK for mode in result.mode[:-1])
    assert result.error_at(plan.duration) < 0.8 * result.error_at(0.0)
    assert "xi" not in result.channels and result.channels == {}  # no compensator


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"Q": -np.eye(6)}, r"Q must be a symmetric positive semi-definite \(6, 6\) matrix, got "
         "smallest eigenvalue -1;"),
        ({"Q": np.eye(5)}, r"Q must be .* matrix, got shape \(5, 5\)"),
        ({"Q": np.eye(6) + np.eye(6, k=1)}, "Q must be .*, got an asymmetry of 1;"),
        ({"Q": [["a"] * 6] * 6}, "Q must be .*, got no array of numbers"),
        ({"R": np.diag([1.0, 0.0])}, r"R must be a symmetric positive definite \(2, 2\) matrix, "
         "got smallest eigenvalue 0;"),
        ({"R": np.diag([1.0, np.nan])}, "R must be .*, got entries that are not finite"),
        ({"R": np.eye(3)}, r"R must be .*, got shape \(3, 3\)"),
        ({"final_weight": np.eye(2)}, r"final_weight must be .*, got shape \(2, 2\)"),
        ({"final_weight": -1.0}, "final_weight must be a finite number >= 0, got -1.0"),
        ({"position_weight": np.nan}, "position_weight must be a finite number >= 0, got nan"),
        ({"velocity_weight": -2.0}, "velocity_weight must be a finite number >= 0, got -2.0"),
        ({"torque_weight": 0.0}, "torque_weight must be a finite number > 0, got 0.0"),
        ({"torque_weight": "0.1"}, "torque_weight must be a finite number > 0, got '0.1'"),
    ],
)  # fmt: skip
def test_bad_weights(short_plan, options, message) -> None:
    with pytest.raises(InvalidWeightsError, match=message) as caught:
        make_controller(short_plan, "tvlqr", period=0.01, **options)
    assert caught.value.name in ("Q", "R", *options)
    assert "give diagonal weights (position_weight, velocity_weight >= 0" in str(caught.value)


def test_semi_definite_state_weight_is_accepted(short_plan) -> None:
    Q = np.diag([1.0, 1.0, 0.0, 1.0, 1.0, 0.0])
    controller = TVLQRController(short_plan, 0.01, Q=Q, R=np.eye(2), final_weight=10.0)
    assert np.array_equal(controller.weights.Q, Q)
    assert np.array_equal(controller.weights.final, 10.0 * np.eye(6))
    assert controller.gains.shape == (101, 2, 6) and np.all(np.isfinite(controller.gains))


def test_too_short_plan_and_bad_periods(short_plan) -> None:
    with pytest.raises(
        PlanTooShortError,
        match=r"the plan lasts 1 s, fewer than 10 control periods of 0.2 s; use a period of at "
        r"most 0.1 s or plan a longer motion",
    ) as caught:
        make_controller(short_plan, "tvlqr", period=0.2)
    assert (caught.value.duration, caught.value.period, caught.value.minimum) == (1.0, 0.2, 10)
    shortest = make_controller(short_plan, "tvlqr", period=short_plan.duration / MIN_PLAN_PERIODS)
    assert len(shortest.gains) == MIN_PLAN_PERIODS + 1
    for period in (0.0, -1e-3, math.nan):
        with pytest.raises(InvalidTimeStepError, match="control period must be a positive number"):
            make_controller(short_plan, "tvlqr", period=period)


def test_order_and_measurements(short_plan) -> None:
    controller = make_controller(short_plan, "tvlqr", period=0.01)
    q, qd = initial_joints(short_plan, short_plan.start)
    with pytest.raises(ControllerStateError, match="call reset"):
        controller.update(0.0, q, qd)
    with pytest.raises(InvalidMeasurementError, match="measured q must be three numbers"):
        controller.reset([0.0, 1.0], qd)
    controller.reset(q, qd)
    with pytest.raises(InvalidMeasurementError, match="measured qd must be three numbers"):
        controller.update(0.0, q, np.zeros(4))
