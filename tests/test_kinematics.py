"""The vectorized planar kinematics agree with Pinocchio's frame kinematics."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from passive_arm import BUNDLED_ROBOTS, ArmSingularityError, WorkspaceError
from passive_arm import kinematics as kin
from passive_arm.exceptions import InvalidBranchError

triple = st.lists(st.floats(-1.2, 1.2), min_size=3, max_size=3).map(np.array)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
@settings(max_examples=30, deadline=None)
@given(q=triple, qd=triple)
def test_closed_form_matches_pinocchio(arms, name, q, qd) -> None:
    arm = arms[name]
    base, theta = arm.link_pose(q)
    base_velocity, thetad = arm.link_velocity(q, qd)
    qa, qda = q[None, :2], qd[None, :2]
    assert np.allclose(kin.base_position(arm, qa)[0], base, atol=1e-12)
    assert np.angle(np.exp(1j * (kin.link_angle(arm, q[None])[0] - theta))) == pytest.approx(0.0)
    J = kin.jacobian(arm, qa)[0]
    assert np.allclose(J @ qd[:2], base_velocity, atol=1e-12)
    t1, t2, t3 = arm.twists
    assert thetad == pytest.approx(t1.omega * qd[0] + t2.omega * qd[1] + t3.omega * qd[2])
    # Jdot qd is the base acceleration at zero joint acceleration (Pinocchio's classical one)
    data = arm.model.createData()
    pin.forwardKinematics(arm.model, data, arm.configuration(q), qd, np.zeros(3))
    acc = pin.getClassicalAcceleration(
        arm.model, data, arm.passive_joint_id, pin.LOCAL_WORLD_ALIGNED
    ).linear
    bias = kin.bias_acceleration(arm, qa, qda)[0]
    assert np.allclose(bias, arm.plane.vector_to_plane(acc), atol=1e-12)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
@settings(max_examples=30, deadline=None)
@given(q=triple)
def test_inverse_kinematics_recovers_the_configuration(arms, name, q) -> None:
    arm = arms[name]
    J = kin.jacobian(arm, q[None, :2])[0]
    assume(abs(np.linalg.det(J)) > 1e-3 * np.prod(np.linalg.norm(J, axis=0)))  # not singular
    p = kin.base_position(arm, q[None, :2])
    ik = kin.solve_positions(arm, p)
    assert ik.reachable[0]
    for root in ik.candidates[:, 0]:
        assert np.allclose(kin.base_position(arm, root[None])[0], p[0], atol=1e-9)
    error = np.angle(np.exp(1j * (ik.candidates[:, 0] - q[:2])))
    error[:, [k for k in range(2) if arm.joint_types[k] == "P"]] = (ik.candidates[:, 0] - q[:2])[
        :, [k for k in range(2) if arm.joint_types[k] == "P"]
    ]
    assert np.min(np.max(np.abs(error), axis=1)) < 1e-7


def test_unreachable_point_is_flagged(rrr) -> None:
    ik = kin.solve_positions(rrr, np.array([[3.5, 0.0], [1.0, 1.0]]))
    assert ik.reachable.tolist() == [False, True]


def test_rates_invert_the_jacobian(arms) -> None:
    rng = np.random.default_rng(1)
    for arm in arms.values():
        qa = rng.uniform(0.2, 1.0, (50, 2))
        qda, qdda = rng.normal(size=(2, 50, 2))
        J = kin.jacobian(arm, qa)
        pd = np.einsum("nij,nj->ni", J, qda)
        pdd = np.einsum("nij,nj->ni", J, qdda) + kin.bias_acceleration(arm, qa, qda)
        got_qd, got_qdd = kin.actuated_rates(arm, qa, pd, pdd)
        assert np.allclose(got_qd, qda) and np.allclose(got_qdd, qdda)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_centre_of_percussion_from_frame_kinematics(arms, name) -> None:
    """cp_position: the point at K from the passive joint towards the link's centre of mass."""
    arm = arms[name]
    q = np.random.default_rng(2).uniform(-1.0, 1.0, (5, 3))
    for k in range(len(q)):
        base, theta = arm.link_pose(q[k])
        want = base + arm.K * np.array([np.cos(theta), np.sin(theta)])
        assert np.allclose(kin.cp_position(arm, q[k : k + 1])[0], want, atol=1e-12)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_inverse_kinematics_determinants_are_the_jacobians(arms, name) -> None:
    """The IK's closed-form det and conditioning equal those of the Jacobian at each root."""
    arm = arms[name]
    q = np.random.default_rng(4).uniform(-1.2, 1.2, (50, 2)) + np.array([0.3, 0.6])
    ik = kin.solve_positions(arm, kin.base_position(arm, q))
    for k in range(2):
        J = kin.jacobian(arm, ik.candidates[k])
        det = np.linalg.det(J)
        norms = np.linalg.norm(J[:, :, 0], axis=-1) * np.linalg.norm(J[:, :, 1], axis=-1)
        assert np.allclose(ik.det[k], det, atol=1e-10)
        assert np.allclose(ik.conditioning[k], np.abs(det) / norms, atol=1e-10)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_one_branch_alone_is_the_root_with_that_sign(arms, name) -> None:
    arm = arms[name]
    q = np.random.default_rng(6).uniform(-1.2, 1.2, (60, 2)) + np.array([0.3, 0.6])
    p = kin.base_position(arm, q)
    ik = kin.solve_positions(arm, p)
    for branch in (1, -1):
        qa, conditioning = kin.branch_positions(arm, p, branch)
        pick = np.where(np.sign(ik.det[0]) == branch, 0, 1)
        index = np.arange(len(p))
        assert np.allclose(qa, ik.candidates[pick, index], atol=1e-12)
        assert np.allclose(conditioning, ik.conditioning[pick, index], atol=1e-12)
        if arm.kind != "PPR":
            assert np.all(np.sign(np.linalg.det(kin.jacobian(arm, qa))) == branch)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_solve_point_is_a_root_on_its_branch(arms, name) -> None:
    arm = arms[name]
    solution = kin.solve_point(arm, 0.5, 1.0)
    assert np.allclose(kin.base_position(arm, solution.qa[None])[0], [0.5, 1.0], atol=1e-12)
    J = kin.jacobian(arm, solution.qa[None])[0]
    if arm.kind != "PPR":
        assert np.sign(np.linalg.det(J)) == solution.branch
    norms = np.prod(np.linalg.norm(J, axis=0))
    assert solution.conditioning == pytest.approx(abs(np.linalg.det(J)) / norms)
    assert np.all(solution.qa >= arm.lower_limits[:2]) and np.all(
        solution.qa <= arm.upper_limits[:2]
    )


def test_solve_point_prefers_the_positive_branch(rrr) -> None:
    assert kin.solve_point(rrr, 0.5, 1.0).branch == 1
    assert kin.solve_point(rrr, 0.5, 1.0, branch=-1).branch == -1
    with pytest.raises(InvalidBranchError, match="branch must be"):
        kin.solve_point(rrr, 0.5, 1.0, branch=0)


def test_solve_point_refuses_what_it_cannot_use(arms) -> None:
    rrr, ppr = arms["rrr"], arms["ppr"]
    with pytest.raises(
        WorkspaceError, match=r"^here: .*\(beyond the reach of the actuated joints\)"
    ):
        kin.solve_point(rrr, 3.5, 0.0, where="here")
    only = kin.solve_point(ppr, 0.5, 0.5).branch
    with pytest.raises(WorkspaceError, match=f"branch {-only:+d} is not available here"):
        kin.solve_point(ppr, 0.5, 0.5, branch=-only)
    with pytest.raises(WorkspaceError, match="joint 'joint1' would be at 3"):
        kin.solve_point(ppr, 3.0, 1.0)
    q2 = np.linspace(-1.0, 1.0, 100001)  # around the stretched arm, q2 = 0
    J = kin.jacobian(rrr, np.column_stack([np.zeros_like(q2), q2]))
    stretched = q2[np.argmin(np.abs(np.linalg.det(J)))]
    x, y = kin.base_position(rrr, np.array([[0.0, stretched]]))[0]
    with pytest.raises(ArmSingularityError, match="kinematic singularity"):
        kin.solve_point(rrr, x, y)


def test_solve_point_compares_revolute_limits_modulo_two_pi(rrr) -> None:
    """Limits [2 pi - 0.5, 2 pi + 1.5] on joint 1: the root q1 = -0.08 lies in them one turn up."""
    lower, upper = rrr.lower_limits.copy(), rrr.upper_limits.copy()
    lower[0], upper[0] = 2.0 * math.pi - 0.5, 2.0 * math.pi + 1.5
    shifted = dataclasses.replace(rrr, lower_limits=lower, upper_limits=upper)
    plain, turned = kin.solve_point(rrr, 0.5, 1.0), kin.solve_point(shifted, 0.5, 1.0)
    assert turned.qa[0] == pytest.approx(plain.qa[0] + 2.0 * math.pi)
    assert turned.qa[1] == plain.qa[1] and turned.branch == plain.branch
