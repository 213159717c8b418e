"""The time-varying LQR: its linearization is the derivative of ABA, its discrete model one period
of the plant to second order, its terminal cost takes the paper's off-path start to the goal, and
its hold is the LQR at rest there."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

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
    load_arm,
    make_controller,
    make_plant,
    plan_motion,
    simulate,
    simulate_open_loop,
)
from passive_arm.controllers.base import MIN_PLAN_PERIODS
from passive_arm.controllers.tvlqr import (
    LQRWeights,
    discretize,
    goal_hold,
    link_jacobian,
    stabilizing_riccati,
)
from passive_arm.dynamics import forward_dynamics, inverse_dynamics, linearized_dynamics
from passive_arm.kinematics import cp_position, link_angle, wrap_angle
from passive_arm.tasks import preset_task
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


@pytest.fixture(scope="module")
def off_path_run(plan, controller):
    """The paper's tracking case on the exact model at 1 kHz, run on for 2 s of hold after T."""
    q0, qd0 = initial_joints(plan, TRACKING_START)
    return simulate(controller, q0, qd0, plan.duration + 2.0)


def _pose(arm, q: np.ndarray) -> np.ndarray:
    """The passive link's pose (CP, K theta) (N, 3) [m]."""
    return np.column_stack((cp_position(arm, q), arm.K * link_angle(arm, q)))


def test_from_the_papers_off_path_start_it_ends_within_a_millimetre_of_the_goal(
    plan, off_path_run
) -> None:
    """Issue 19's goal: the CP within 1 mm of the goal at T, from 7.6 cm off, and the link's
    whole pose (CP and K theta) too."""
    result = off_path_run
    assert result.error_at(0.0) > 0.07
    assert result.error_at(plan.duration) <= 1e-3
    k = int(np.argmin(np.abs(result.t - plan.duration)))
    goal = plan.sample([plan.duration]).joints.q
    pose_error = _pose(plan.arm, result.q[k : k + 1]) - _pose(plan.arm, goal)
    pose_error[0, 2] = plan.arm.K * wrap_angle(pose_error[0, 2] / plan.arm.K)
    assert np.linalg.norm(pose_error) <= 1e-3
    assert [(e.kind, e.time) for e in result.events] == [(EventKind.END_OF_PLAN, plan.duration)]
    assert all(mode == Mode.TRACK for mode in np.array(result.mode)[result.t < plan.duration])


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


def test_the_hold_keeps_the_arm_near_the_goal(plan, off_path_run) -> None:
    """At rest the arm holds still: the torques after T are those of rest at the goal, which
    the plan's torques at T (an acceleration along link 3, xi_g) are not; what moves the CP is
    the passive joint's momentum left at T, which no feedback at rest changes (D17)."""
    result = off_path_run
    after = result.t >= plan.duration
    drift = np.linalg.norm(result.cp[after] - result.cp[after][0], axis=1).max()
    assert drift < 0.1 * result.error_at(0.0)
    assert np.all(np.asarray(result.mode)[after] == Mode.HOLD)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_link_jacobian_is_the_derivative_of_the_cp_and_of_k_theta(arms, name) -> None:
    arm, eps = arms[name], 1e-6
    for q in np.random.default_rng(5).uniform(-1.0, 1.0, (3, 3)):
        steps = np.eye(3) * eps
        numeric = np.array(
            [_pose(arm, (q + d)[None])[0] - _pose(arm, (q - d)[None])[0] for d in steps]
        )
        assert np.allclose(link_jacobian(arm, q), numeric.T / (2.0 * eps), atol=1e-8)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_the_passive_momentum_is_the_cps_velocity_across_the_link(arms, name) -> None:
    """M_3 qd = omega_3 m3 d3 n . c_dot (M_3 the passive joint's row of CRBA's M): the momentum
    that no torque changes at rest in a horizontal plane is the CP's velocity across the link."""
    arm = arms[name]
    for q in np.random.default_rng(6).uniform(-1.0, 1.0, (3, 3)):
        theta = float(link_angle(arm, q))
        normal = np.array([-math.sin(theta), math.cos(theta)])
        across = arm.twists[2].omega * arm.m3 * arm.d3 * normal @ link_jacobian(arm, q)[:2]
        assert np.allclose(arm.mass_matrix(q)[2], across, atol=1e-12)


def test_at_rest_the_hold_leaves_the_passive_momentum_alone(plan, controller) -> None:
    """The goal's discrete model keeps (0, M_3) x (the momentum) and no input reaches it; the hold
    gain weighs the actuated joints only and makes their closed loop stable (D17)."""
    q_goal = plan.sample([plan.duration]).joints.q[0]
    _, (A, B) = goal_hold(plan.arm, q_goal, controller.period)
    momentum = np.concatenate((np.zeros(3), plan.arm.mass_matrix(q_goal)[2]))
    assert np.allclose(momentum @ A[0], momentum, atol=1e-12)
    assert np.allclose(momentum @ B[0], 0.0, atol=1e-12)
    gain = controller.gains[-1]
    assert not np.any(gain[:, [2, 5]])
    actuated = np.ix_([0, 1, 3, 4], [0, 1, 3, 4])
    assert np.abs(np.linalg.eigvals((A[0] - B[0] @ gain)[actuated])).max() < 1.0


@pytest.mark.filterwarnings("ignore::passive_arm.exceptions.URDFDynamicsWarning")
def test_with_gravity_in_the_plane_the_hold_steers_the_hanging_link_too() -> None:
    arm = load_arm("ur5")
    plan = preset_task(arm).plan(arm)
    h = 0.01
    controller = make_controller(plan, "tvlqr", h)
    _, (A, B) = goal_hold(arm, plan.sample([plan.duration]).joints.q[0], h)
    gain = controller.gains[-1]
    assert np.all(np.abs(gain[:, [2, 5]]).max(axis=0) > 0.0)
    assert np.abs(np.linalg.eigvals(A[0] - B[0] @ gain)).max() < 1.0
    # the goal is an equilibrium the hold stabilizes: its cost-to-go is the whole terminal cost
    P, Q = controller.final_cost, h * controller.weights.Q
    assert controller.weights.goal == controller.weights.goal_rate == 0.0
    riccati = Q + A[0].T @ P @ A[0] - A[0].T @ P @ B[0] @ gain
    assert np.allclose(riccati, P, rtol=1e-9, atol=1e-9 * np.abs(P).max())


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_stabilizing_riccati_solves_the_algebraic_equation(seed: int) -> None:
    rng = np.random.default_rng(seed)
    A, B = rng.normal(size=(4, 4)), rng.normal(size=(4, 2))
    L, N = rng.normal(size=(4, 4)), rng.normal(size=(2, 2))
    Q, R = L @ L.T + 1e-3 * np.eye(4), N @ N.T + 1e-2 * np.eye(2)
    P = stabilizing_riccati(A, B, Q, R)
    assert P is not None
    gain = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    residual = Q + A.T @ P @ A - A.T @ P @ B @ gain - P
    assert np.abs(residual).max() <= 1e-8 * np.abs(P).max()
    assert np.abs(np.linalg.eigvals(A - B @ gain)).max() < 1.0


def test_stabilizing_riccati_refuses_a_mode_out_of_reach() -> None:
    B = np.array([[0.0], [1.0]])
    assert stabilizing_riccati(np.diag([1.5, 0.5]), B, np.eye(2), np.eye(1)) is None  # unstable
    assert stabilizing_riccati(np.eye(2), B, np.diag([0.0, 1.0]), np.eye(1)) is None  # marginal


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
        ({"goal_weight": -1.0}, "goal_weight must be a finite number >= 0, got -1.0"),
        ({"goal_rate_weight": math.inf}, "goal_rate_weight must be a finite number >= 0, got inf"),
        ({"Q": np.diag([0.0, 0.0, 1.0, 1.0, 1.0, 1.0])}, r"Q must be a weight under which an LQR "
         r"can hold the goal at rest, got no stabilizing gain for the states \['q1', 'q2', 'qd1', "
         r"'qd2'\] at the goal"),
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
    q_goal = short_plan.sample([short_plan.duration]).joints.q[0]
    pose = link_jacobian(short_plan.arm, q_goal)
    goal = controller.weights.goal * pose.T @ pose
    assert np.allclose(controller.final_cost[:3, :3], 10.0 * np.eye(3) + goal)
    with pytest.raises(InvalidWeightsError, match="goal_weight must be a finite number >= 0"):
        LQRWeights(Q, np.eye(2), goal=-1.0)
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
