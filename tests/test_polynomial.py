"""The paper's closed-form degree-7 coefficients solve the 8x8 boundary-value problem."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from passive_arm import polynomial

values = st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4).map(np.array)


@settings(max_examples=100, deadline=None)
@given(start=values, goal=values, duration=st.floats(0.5, 20.0))
def test_closed_form_equals_linear_solve(start, goal, duration) -> None:
    closed = polynomial.septic_coefficients(start, goal, duration)
    solved = np.linalg.solve(polynomial.boundary_matrix(duration), np.r_[start, goal])
    assert np.allclose(closed, solved, atol=1e-9 * (1.0 + np.abs(solved).max()))
    ends = polynomial.evaluate(closed, [0.0, duration], duration, 4)
    assert np.allclose(ends[0], start, atol=1e-9) and np.allclose(ends[1], goal, atol=1e-8)


def test_fourth_derivative_is_the_papers_open_loop_command() -> None:
    a = np.arange(1.0, 9.0)
    T = 4.0
    t = np.linspace(0.0, T, 7)
    lam = t / T
    v = (840 * a[7] * lam**3 + 360 * a[6] * lam**2 + 120 * a[5] * lam + 24 * a[4]) / T**4
    assert np.allclose(polynomial.evaluate(a, t, T, 5)[:, 4], v)


@settings(max_examples=50, deadline=None)
@given(a=st.lists(st.floats(-3.0, 3.0), min_size=8, max_size=8), duration=st.floats(0.5, 20.0))
def test_derivatives_match_numpys_polynomial(a, duration) -> None:
    """evaluate (one product with the derivative table) against numpy's Polynomial.deriv."""
    p = np.polynomial.Polynomial(np.array(a) / duration ** np.arange(8))  # in t, not lambda
    t = np.linspace(0.0, duration, 7)
    got = polynomial.evaluate(a, t, duration, 5)
    want = np.stack([p.deriv(k)(t) for k in range(5)], axis=1)
    assert np.allclose(got, want, rtol=1e-10, atol=1e-10 * np.abs(want).max())
