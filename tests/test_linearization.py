"""Exact partial feedback linearization (Section 2.1): through ABA the torques give the wanted
base acceleration with zero passive torque; for the 3R arm they equal the paper's Schur form."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from passive_arm import BUNDLED_ROBOTS, forward_dynamics, linearizing_torques
from passive_arm import kinematics as kin
from passive_arm.linearization import base_jacobian, measure
from passive_arm.ur5 import load_ur5_subarm

triple = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)
pair = st.lists(st.floats(-5.0, 5.0), min_size=2, max_size=2).map(np.array)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
@settings(max_examples=30, deadline=None)
@given(q=triple, qd=triple, a=pair)
def test_torques_produce_the_wanted_acceleration(arms, name, q, qd, a) -> None:
    arm = arms[name]
    q = q + np.array([0.3, 0.6, 0.0])  # away from the stretched 3R arm
    result = linearizing_torques(arm, q, qd, a)
    qdd = forward_dynamics(arm, q, qd, np.r_[result.tau, 0.0])
    assert np.allclose(qdd, result.qdd, atol=1e-9)
    J, bias = base_jacobian(arm, q, qd)
    assert np.allclose(J @ qdd + bias, a, atol=1e-9)
    # and the passive link obeys eq. (3): K thetadd = s a_x - c a_y
    theta = kin.link_angle(arm, q[None])[0]
    t1, t2, t3 = arm.twists
    thetadd = t1.omega * qdd[0] + t2.omega * qdd[1] + t3.omega * qdd[2]
    assert arm.K * thetadd == pytest.approx(np.sin(theta) * a[0] - np.cos(theta) * a[1], abs=1e-9)


def test_rrr_matches_the_paper_schur_complement(rrr) -> None:
    """Independent check: eq. (2) in (x, y, theta) coordinates with the reduced inertia B_a-hat."""
    rng = np.random.default_rng(0)
    m3, d3, I3 = 1.0, 0.5, 1.0 / 12.0
    for _ in range(20):
        q = rng.uniform(-1.0, 1.0, 3) + np.array([0.0, 0.8, 0.0])
        qd = rng.normal(size=3)
        a = rng.normal(size=2)
        tau = linearizing_torques(rrr, q, qd, a).tau
        # joint torques map to Cartesian forces at the link-3 base through J_a^-T
        J = kin.jacobian(rrr, q[None, :2])[0]
        F = np.linalg.solve(J.T, tau)
        theta = q.sum()
        s, c = np.sin(theta), np.cos(theta)
        M = rrr.mass_matrix(q)
        h = rrr.nonlinear_effects(q, qd)
        # eq. (2): the model in (x, y, theta), X_dot = T q_dot, B = T^-T M T^-1
        T = np.zeros((3, 3))
        T[:2, :2] = J
        T[2] = [1.0, 1.0, 1.0]
        Tinv = np.linalg.inv(T)
        B = Tinv.T @ M @ Tinv
        b33 = I3 + m3 * d3**2
        assert B[2, 2] == pytest.approx(b33)
        assert B[:2, 2] == pytest.approx([-m3 * d3 * s, m3 * d3 * c])
        B_hat = B[:2, :2] - m3**2 * d3**2 / b33 * np.array([[s * s, -s * c], [-s * c, c * c]])
        bias = kin.bias_acceleration(rrr, q[None, :2], qd[None, :2])[0]
        c = Tinv.T @ (h - M @ Tinv @ np.r_[bias, 0.0])
        assert c[2] == pytest.approx(0.0, abs=1e-12), "third Coriolis component vanishes"
        # F = c_a + B_a-hat a, with B_a-hat the Schur complement of b33 (Section 2.1)
        assert np.allclose(F, c[:2] + B_hat @ a, atol=1e-9)


@pytest.mark.parametrize("name", [*BUNDLED_ROBOTS, "ur5"])
def test_one_pinocchio_pass_equals_the_separate_calls(arms, name) -> None:
    """measure() (one computeAllTerms pass, plane by SE3) against frame kinematics, the PoE
    Jacobian, CRBA and RNEA called one by one; the UR5 sub-arm's plane is not the world's xy."""
    arm = load_ur5_subarm(gravity=True) if name == "ur5" else arms[name]
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd = rng.uniform(-1.0, 1.0, 3) + np.array([0.3, 0.6, 0.0]), rng.normal(size=3)
        m = measure(arm, q, qd)
        base, theta = arm.link_pose(q)
        velocity, thetad = arm.link_velocity(q, qd)
        assert np.allclose(m.link[:2], base, atol=1e-12)
        assert np.exp(1j * m.link[2]) == pytest.approx(np.exp(1j * theta), abs=1e-12)
        assert np.allclose(m.link[3:], [*velocity, thetad], atol=1e-12)
        assert np.allclose(m.J[:, :2], kin.jacobian(arm, q[None, :2])[0], atol=1e-12)
        assert np.allclose(m.bias, kin.bias_acceleration(arm, q[None, :2], qd[None, :2])[0])
        assert np.allclose(m.M, arm.mass_matrix(q), atol=1e-12)
        assert np.allclose(m.h, arm.nonlinear_effects(q, qd), atol=1e-12)
