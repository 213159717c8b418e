"""The flat law with passive friction (docs/derivations.md, D11): its CP derivatives hold along
a frictional plant's motion, and without friction it is the paper's law."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from passive_arm import PinocchioPlant, simulate_open_loop
from passive_arm.linearization import measure
from passive_arm.plants import PlantErrors


def test_cp_derivatives_with_friction_follow_d10(rrr) -> None:
    """Along an open-loop motion with b = 0.05 N m s/rad, by finite differences:
    K thetadd = delta - alpha2, y'' - g = gamma e + delta n and
    y^(3) = (eta - 3 thetad delta) e + (gamma thetad + delta') n, which the friction-free
    y^(3) = eta e + gamma thetad n misses by far more."""
    b, h = 0.05, 1e-4
    plant = PinocchioPlant(rrr, PlantErrors(passive_damping=b))

    def torques(t, q, qd):
        return np.array([20.0 * np.sin(2.0 * t) + 5.0, 4.0 * np.cos(3.0 * t)])

    q0, qd0 = np.array([0.3, 1.2, 0.4]), np.array([0.2, -0.3, 0.5])
    _, Q, QD = simulate_open_loop(plant, q0, qd0, torques, 0.3, dt=h)
    data = rrr.model.createData()
    link = np.array([measure(rrr, Q[k], QD[k], data)[:6] for k in range(len(Q))])
    x, y, th, xd, yd, thd = link.T
    K = rrr.K
    e, n = np.stack([np.cos(th), np.sin(th)], 1), np.stack([-np.sin(th), np.cos(th)], 1)
    cp = np.stack([x, y], 1) + K * e

    def D(f):
        return np.gradient(f, h, axis=0)

    a = D(np.stack([xd, yd], 1))
    xi, alpha2 = (a * e).sum(1), (a * n).sum(1)
    delta = -rrr.twists[2].omega * b * QD[:, 2] / (rrr.m3 * rrr.d3)
    gamma, eta = xi - K * thd**2, D(xi) + 2.0 * thd * alpha2
    inner = slice(20, -20)
    assert np.abs(K * D(thd) - (delta - alpha2))[inner].max() < 1e-5
    y2 = gamma[:, None] * e + delta[:, None] * n
    assert np.abs(D(D(cp)) - y2)[inner].max() < 1e-4
    y3 = (eta - 3.0 * thd * delta)[:, None] * e + (gamma * thd + D(delta))[:, None] * n
    error = np.abs(D(D(D(cp))) - y3)[inner].max()
    assert error < 1e-3 * np.abs(y3).max()
    without = eta[:, None] * e + (gamma * thd)[:, None] * n
    assert np.abs(D(D(D(cp))) - without)[inner].max() > 10.0 * error


@settings(max_examples=50, deadline=None)
@given(
    theta=st.floats(-3.0, 3.0),
    rates=st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3),
    xi=st.floats(-3.0, -0.05),
    eta=st.floats(-1.0, 1.0),
)
def test_the_law_without_friction_is_the_inverse_flat_map(plan, theta, rates, xi, eta) -> None:
    """With delta = 0, flat_law's inversion is the paper's: the inverse flat map (Section 3,
    docs/errata.md E2-E4) of the measured CP derivatives 0..3 and y^(4) = v (eq. (12), D7)."""
    from passive_arm.controllers import DEFAULT_POLES, Gains, LinkMeasurement, flat_law
    from passive_arm.flat import cp_derivatives, gamma, link_from_flat

    gains, K = Gains.from_poles(DEFAULT_POLES), plan.arm.K
    c, s = np.cos(theta), np.sin(theta)
    desired = plan.flat_at(3.0)
    link = LinkMeasurement(0.7, 1.1, c, s, rates[0], rates[1], rates[2])
    g = gamma(xi, rates[2], K)
    ours = flat_law(gains, desired.T.tolist(), link, xi, eta, g, K, (0.0, 0.0))
    flags = np.array(cp_derivatives(0.7, 1.1, c, s, rates[0], rates[1], rates[2], xi, eta, K))
    v = [gains.law(desired[:, i].tolist(), flags[i::2].tolist()) for i in range(2)]
    paper = link_from_flat(np.vstack([flags.reshape(4, 2), v]), K, -1.0)
    expected = (*paper.base_acceleration, paper.alpha1, paper.alpha2)
    assert np.allclose(ours[:4], expected, rtol=1e-9, atol=1e-9)
    assert np.allclose(ours[4:], desired[0] - flags[:2], rtol=1e-12)
