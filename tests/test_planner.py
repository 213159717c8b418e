"""Planning (Section 4): the invariants of the paper's notes on its examples, on random tasks and
on all four bundled arms, and a clear error for every bad request."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from passive_arm import (
    BUNDLED_ROBOTS,
    MOTION_TO_REST,
    PAPER_TASKS,
    REST_TO_REST,
    ArmSingularityError,
    CompensatorSignError,
    InvalidDurationError,
    InvalidSamplesError,
    LinkState,
    NonFiniteInputError,
    PassiveArmError,
    SingularityError,
    WorkspaceError,
    plan_motion,
)
from passive_arm import kinematics as kin
from passive_arm.exceptions import InvalidBranchError, InvalidPairError, InvalidTimesError

PASSIVE_TORQUE_BOUND = 1e-8  # N m


def _angle_difference(a: float, b: float) -> float:
    return float(np.angle(np.exp(1j * (a - b))))


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
@pytest.mark.parametrize("task", PAPER_TASKS, ids=lambda t: t.name)
def test_paper_examples_have_zero_passive_torque(arms, name, task) -> None:
    plan = task.plan(arms[name])
    sample = plan.sample(plan.times(2001))
    assert np.max(np.abs(sample.tau[:, 2])) < PASSIVE_TORQUE_BOUND
    assert np.max(np.abs(sample.tau[:, :2])) > 1.0  # the actuated joints do work


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
@pytest.mark.parametrize("task", PAPER_TASKS, ids=lambda t: t.name)
def test_boundary_conditions(arms, name, task) -> None:
    plan = task.plan(arms[name])
    link = plan.link([0.0, task.duration])
    for k, (state, xi, eta) in enumerate(
        [(task.start, task.xi[0], task.eta[0]), (task.goal, task.xi[1], task.eta[1])]
    ):
        got = [
            link.x[k],
            link.y[k],
            link.xd[k],
            link.yd[k],
            link.thetad[k],
            link.xi[k],
            link.eta[k],
        ]
        want = [state.x, state.y, state.xd, state.yd, state.thetad, xi, eta]
        assert np.allclose(got, want, atol=1e-9)
        assert abs(_angle_difference(link.theta[k], state.theta)) < 1e-9
    assert link.theta[0] == pytest.approx(task.start.theta, abs=1e-9)
    # joint-space ends: the arm sits where the link-3 base and theta say
    joints = plan.joints([0.0, task.duration])
    for k in range(2):
        base, theta = plan.arm.link_pose(joints.q[k])
        assert np.allclose(base, [link.x[k], link.y[k]], atol=1e-9)
        assert abs(_angle_difference(theta, link.theta[k])) < 1e-9
        velocity, thetad = plan.arm.link_velocity(joints.q[k], joints.qd[k])
        assert np.allclose(velocity, [link.xd[k], link.yd[k]], atol=1e-9)
        assert thetad == pytest.approx(link.thetad[k], abs=1e-9)


def test_rest_to_rest_singularity_index_and_torque_peak_near_six_seconds(rrr) -> None:
    """Section 4: the link spins about its CP near t = 6 s, |gamma| dips and the torques peak."""
    plan = REST_TO_REST.plan(rrr)
    t_min, gamma_min = plan.min_gamma
    assert 5.5 < t_min < 6.5
    sample = plan.sample(plan.times(2001))
    assert abs(gamma_min) == pytest.approx(np.min(np.abs(sample.link.gamma)), rel=1e-3)
    assert np.all(np.abs(sample.link.gamma) >= abs(gamma_min) - 1e-12)
    assert np.all(np.sign(sample.link.gamma) == np.sign(REST_TO_REST.xi[0]))
    peaks = sample.t[np.argmax(np.abs(sample.tau[:, :2]), axis=0)]
    assert np.all(np.abs(peaks - 6.0) < 0.5)
    fast = sample.t[np.argmax(np.abs(sample.link.thetad))]
    assert abs(fast - t_min) < 0.3


def test_rrr_default_branch_has_positive_elbow_and_the_other_branch_works(rrr) -> None:
    plan = REST_TO_REST.plan(rrr)
    assert plan.joints([0.0]).q[0, 1] > 0.0
    other = REST_TO_REST.plan(rrr, branch=-1)
    sample = other.sample(other.times(501))
    assert sample.joints.q[0, 1] < 0.0
    assert np.all(sample.joints.q[:, 1] < 0.0)
    assert np.max(np.abs(sample.tau[:, 2])) < PASSIVE_TORQUE_BOUND


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_joint_motion_is_continuous_and_consistent(arms, name) -> None:
    """q, qd, qdd are derivatives of each other (no jump in any unwrapped angle)."""
    plan = REST_TO_REST.plan(arms[name])
    t = plan.times(20001)
    joints = plan.joints(t)
    link = plan.link(t)
    dt = t[1] - t[0]
    assert np.allclose(np.gradient(joints.q, dt, axis=0)[1:-1], joints.qd[1:-1], atol=2e-3)
    assert np.allclose(np.gradient(joints.qd, dt, axis=0)[1:-1], joints.qdd[1:-1], atol=2e-2)
    assert np.allclose(np.gradient(link.theta, dt)[1:-1], link.thetad[1:-1], atol=2e-3)


def test_evaluation_does_not_depend_on_the_sampling(rrr) -> None:
    plan = REST_TO_REST.plan(rrr)
    t = np.array([7.3, 0.0, 5.97, 10.0, 2.5])
    together = plan.sample(t)
    for k, tk in enumerate(t):
        alone = plan.sample([tk])
        assert np.allclose(alone.joints.q[0], together.joints.q[k])
        assert alone.link.theta[0] == pytest.approx(together.link.theta[k])
        assert np.allclose(alone.tau[0], together.tau[k])
        assert np.allclose(plan.flat_at(tk), together.flat[k], rtol=1e-12, atol=1e-12)
    # many samples are evaluated in blocks: the same numbers as one at a time
    many = np.linspace(0.0, plan.duration, 3 * 4096 + 5)
    whole = plan.sample(many)
    for k in (0, 4095, 4096, 8200, len(many) - 1):
        alone = plan.sample(many[k : k + 1])
        assert np.allclose(alone.joints.q[0], whole.joints.q[k], rtol=0, atol=1e-12)
        assert np.allclose(alone.flat[0], whole.flat[k], rtol=0, atol=1e-12)
        assert alone.link.theta[0] == pytest.approx(whole.link.theta[k], abs=1e-12)
        assert np.allclose(alone.tau[0], whole.tau[k], rtol=0, atol=1e-9)
    assert np.array_equal(plan.joints(many).qdd, whole.joints.qdd)
    assert np.array_equal(plan.link(many).alpha2, whole.link.alpha2)
    # the controller's one-time reference is held at the ends outside [0, T]
    assert np.array_equal(plan.flat_at(-1.0), plan.flat_at(0.0))
    assert np.array_equal(plan.flat_at(plan.duration + 3.0), plan.flat_at(plan.duration))


@pytest.mark.filterwarnings("ignore::passive_arm.exceptions.OverLimitWarning")
@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
@settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow],
)
@given(
    xs=st.floats(0.4, 1.8),
    ys=st.floats(0.8, 1.9),
    ths=st.floats(-math.pi, math.pi),
    xg=st.floats(0.4, 1.8),
    yg=st.floats(0.8, 1.9),
    thg=st.floats(-math.pi, math.pi),
    rate=st.floats(-0.5, 0.5),
    xi=st.floats(0.05, 1.0),
    xi_sign=st.sampled_from([-1.0, 1.0]),
    eta=st.floats(-0.2, 0.2),
    duration=st.floats(3.0, 15.0),
)
def test_random_reachable_tasks_have_zero_passive_torque(
    arms, name, xs, ys, ths, xg, yg, thg, rate, xi, xi_sign, eta, duration
) -> None:
    arm = arms[name]
    start = LinkState(xs, ys, ths, 0.05 * rate, -0.05 * rate, rate)
    goal = LinkState(xg, yg, thg)
    try:
        plan = plan_motion(
            arm, start, goal, duration, (xi_sign * xi, xi_sign * xi), (eta, -eta),
            allow_over_limits=True,
        )  # fmt: skip
    except (SingularityError, WorkspaceError, ArmSingularityError, CompensatorSignError):
        assume(False)
        return
    sample = plan.sample(plan.times(801))
    scale = max(1.0, float(np.max(np.abs(sample.tau[:, :2]))))
    assert np.max(np.abs(sample.tau[:, 2])) < PASSIVE_TORQUE_BOUND * scale
    link = plan.link([duration])
    assert link.x[0] == pytest.approx(xg, abs=1e-9) and link.y[0] == pytest.approx(yg, abs=1e-9)
    assert abs(_angle_difference(link.theta[0], thg)) < 1e-9


# --- bad requests --------------------------------------------------------------------------


def test_non_positive_duration(rrr) -> None:
    for duration in (0.0, -1.0):
        with pytest.raises(InvalidDurationError, match="duration T must be positive"):
            plan_motion(rrr, REST_TO_REST.start, REST_TO_REST.goal, duration)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_numbers(rrr, bad) -> None:
    with pytest.raises(NonFiniteInputError, match="start state must be finite numbers"):
        plan_motion(rrr, LinkState(bad, 1.0, 0.0), REST_TO_REST.goal, 10.0)
    with pytest.raises(NonFiniteInputError, match="duration must be finite"):
        plan_motion(rrr, REST_TO_REST.start, REST_TO_REST.goal, bad)
    with pytest.raises(NonFiniteInputError, match="xi must be finite"):
        plan_motion(rrr, REST_TO_REST.start, REST_TO_REST.goal, 10.0, xi=(bad, -0.1))


def test_start_and_goal_outside_the_workspace(arms) -> None:
    with pytest.raises(
        WorkspaceError, match=r"^start: the passive joint 'joint3' at \(3.5, 0\) m .* is outside"
    ):
        plan_motion(arms["rrr"], LinkState(3.5, 0.0, 0.0), REST_TO_REST.goal, 10.0)
    with pytest.raises(WorkspaceError, match=r"^goal: .*joint 'joint1' would be at 3"):
        plan_motion(arms["ppr"], REST_TO_REST.start, LinkState(3.0, 1.0, 0.0), 10.0)


def test_path_leaving_the_workspace_names_the_time(arms) -> None:
    """Start and goal inside the PPR strokes, but the swing of a short plan leaves them."""
    start, goal = LinkState(0.1, 0.1, 0.0), LinkState(2.4, 0.1, 3.0)
    with pytest.raises(WorkspaceError, match=r"^at t = [0-9.]+ s: .*outside its limits"):
        plan_motion(arms["ppr"], start, goal, 3.0, xi=(1.0, 1.0))


def test_path_through_an_arm_singularity(rrr) -> None:
    """Start and goal inside the reach, but the motion overshoots the stretched arm."""
    start, goal = LinkState(2.1, 2.1, 0.0, 0.5, 0.5, 0.0), LinkState(2.1, 2.1, 0.0)
    with pytest.raises((ArmSingularityError, WorkspaceError), match=r"^at t = "):
        plan_motion(rrr, start, goal, 4.0)


@pytest.mark.parametrize("xi", [(0.0, -0.1), (-0.1, 0.0), (-0.1, 0.1), (0.2, -0.3)])
def test_compensator_values_of_opposite_sign_or_zero(rrr, xi) -> None:
    with pytest.raises(CompensatorSignError, match="both must be nonzero and of the same sign"):
        plan_motion(rrr, REST_TO_REST.start, REST_TO_REST.goal, 10.0, xi=xi)


def test_pure_translation_crosses_gamma_zero(rrr) -> None:
    """Section 4: a pure translation along the link needs xi to change sign: refused."""
    with pytest.raises(SingularityError, match=r"gamma = 0 at t = [0-9.]+ s") as info:
        plan_motion(rrr, LinkState(0.5, 1.0, 0.0), LinkState(1.5, 1.0, 0.0), 10.0)
    assert 0.0 < info.value.time < 10.0
    assert info.value.gamma < 1e-3
    assert "split the motion in two phases" in str(info.value)


def test_too_few_samples(rrr) -> None:
    plan = MOTION_TO_REST.plan(rrr)
    with pytest.raises(InvalidSamplesError, match="samples must be at least 2"):
        plan.times(1)


def test_times_outside_the_plan(rrr) -> None:
    plan = MOTION_TO_REST.plan(rrr)
    with pytest.raises(ValueError, match=r"times must lie in \[0, T\]"):
        plan.sample([11.0])
    with pytest.raises(InvalidTimesError, match=r"^times must be finite numbers, got \[nan"):
        plan.joints([0.0, math.nan])


def test_bad_branch_and_pair(rrr) -> None:
    start, goal = REST_TO_REST.start, REST_TO_REST.goal
    with pytest.raises(InvalidBranchError, match=r"^branch must be \+1, -1 or None \(automatic\)"):
        plan_motion(rrr, start, goal, 10.0, branch=2)
    with pytest.raises(InvalidPairError, match=r"^eta must be a pair \(start, goal\), got \[0.0\]"):
        plan_motion(rrr, start, goal, 10.0, eta=(0.0,))


def test_every_error_is_a_passive_arm_error() -> None:
    for error in (
        CompensatorSignError,
        SingularityError,
        WorkspaceError,
        InvalidSamplesError,
        InvalidTimesError,
        InvalidBranchError,
        InvalidPairError,
    ):
        assert issubclass(error, PassiveArmError) and issubclass(error, ValueError)


def test_inverse_kinematics_branch_is_the_jacobian_sign(arms) -> None:
    for arm in arms.values():
        plan = REST_TO_REST.plan(arm)
        q = plan.joints(plan.times(101)).q
        det = np.linalg.det(kin.jacobian(arm, q[:, :2]))
        assert np.all(np.sign(det) == plan.branch)


def test_raw_motion_is_the_plans_motion_before_the_plan(rrr) -> None:
    """The planner's building block needs only the polynomials: it agrees with the finished plan
    up to whole turns of theta."""
    from passive_arm.trajectory import raw_motion

    plan = MOTION_TO_REST.plan(rrr)
    t = plan.times(301)
    raw = raw_motion(rrr, plan.coefficients, plan.duration, plan.sign, t)
    link = plan.link(t)
    assert np.array_equal(raw.flags, plan.flat(t))
    assert np.array_equal(raw.link.x, link.x) and np.array_equal(raw.link.y, link.y)
    turns = (link.theta - raw.link.theta) / (2.0 * math.pi)
    assert np.allclose(turns, np.round(turns), atol=1e-12)
