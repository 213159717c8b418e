"""Flat maps of Section 3: forward and inverse round-trip, gamma^2 = |y_ddot - g|^2, eq. (12)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from passive_arm.flat import (
    MATH_TRIG,
    cp_derivatives,
    flat_outputs,
    fourth_derivative,
    gamma,
    link_components,
    link_from_flat,
)

K = 2.0 / 3.0
finite = st.floats(-2.0, 2.0)
states = st.tuples(finite, finite, st.floats(-np.pi, np.pi), finite, finite, finite).map(np.array)
gravities = st.sampled_from([(0.0, 0.0), (0.0, -9.81), (3.0, -4.0)])


@settings(max_examples=200, deadline=None)
@given(state=states, xi=finite, eta=finite, alpha=st.tuples(finite, finite), g=gravities)
def test_round_trip(state, xi, eta, alpha, g) -> None:
    gam = gamma(xi, state[5], K)
    if abs(gam) < 1e-3:
        return  # the singularity: the inverse map does not exist
    flags = flat_outputs(state, xi, eta, K, g)
    assert np.sum((flags[2] - g) ** 2) == pytest.approx(gam**2)
    y4 = fourth_derivative(state, xi, eta, alpha, K)
    link = link_from_flat(np.vstack([flags, y4]), K, float(np.sign(gam)), g)
    assert link.gamma == pytest.approx(gam)  # gamma = sign |y_ddot - g|, from the flat outputs
    assert np.angle(np.exp(1j * (link.theta - state[2]))) == pytest.approx(0.0, abs=1e-9)
    got = [link.x, link.y, link.xd, link.yd, link.thetad, link.xi, link.eta]
    want = [state[0], state[1], state[3], state[4], state[5], xi, eta]
    assert np.allclose(got, want, atol=1e-8 / min(1.0, abs(gam)))
    assert link.alpha1 == pytest.approx(alpha[0], abs=1e-7 / min(1.0, abs(gam)))
    assert link.alpha2 == pytest.approx(alpha[1], abs=1e-7 / min(1.0, gam**2))
    assert link.thetadd == pytest.approx(-alpha[1] / K, abs=1e-7 / min(1.0, gam**2))


def test_inversion_control_of_eq_12_gives_y4_equal_v() -> None:
    """Eq. (12): alpha from v through the inverse map makes y^(4) = v, eq. (13)."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        state = rng.normal(size=6)
        xi, eta = -1.0 + 0.1 * rng.normal(), rng.normal()
        v = rng.normal(size=2)
        flags = flat_outputs(state, xi, eta, K)
        link = link_from_flat(np.vstack([flags, v]), K, float(np.sign(gamma(xi, state[5], K))))
        y4 = fourth_derivative(state, xi, eta, (link.alpha1, link.alpha2), K)
        assert np.allclose(y4, v)


def test_base_acceleration_is_eq_6() -> None:
    state = np.array([0.3, 0.2, 0.7, 0.1, -0.2, 0.4])
    flags = flat_outputs(state, -0.5, 0.2, K)
    link = link_from_flat(np.vstack([flags, [0.3, -0.1]]), K, -1.0)
    c, s = np.cos(0.7), np.sin(0.7)
    R = np.array([[c, -s], [s, c]])
    assert np.allclose(link.base_acceleration, R @ [link.xi, link.alpha2])
    # the passive link's equation (3) holds: K thetadd = s a_x - c a_y
    a = link.base_acceleration
    assert K * link.thetadd == pytest.approx(s * a[0] - c * a[1])


@settings(max_examples=50, deadline=None)
@given(state=states, xi=st.floats(-3.0, -0.2), eta=finite, v=st.tuples(finite, finite))
def test_float_formulas_equal_the_array_ones(state, xi, eta, v) -> None:
    """The controller runs the component formulas on floats with the math module: same numbers."""
    g = (0.3, -9.81)
    flags = flat_outputs(state, xi, eta, 0.7, g)
    x, y, theta, xd, yd, thetad = state.tolist()
    c, s = math.cos(theta), math.sin(theta)
    values = cp_derivatives(x, y, c, s, xd, yd, thetad, xi, eta, 0.7, *g)
    assert np.allclose(np.reshape(values, (4, 2)), flags, rtol=1e-13, atol=1e-13)
    full = np.vstack([flags, v])
    sign = float(np.sign(xi - 0.7 * thetad**2))  # gamma < 0 here: xi < 0
    link = link_from_flat(full, 0.7, sign, g)
    floats = link_components(full.ravel().tolist(), 0.7, sign, *g, MATH_TRIG)
    arrays = [link.x, link.y, link.theta, link.xd, link.yd, link.thetad, link.xi, link.eta,
              link.gamma, link.alpha1, link.alpha2, *link.base_acceleration]  # fmt: skip
    assert np.allclose(floats, arrays, rtol=1e-12, atol=1e-12)
