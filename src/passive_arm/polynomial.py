"""Degree-7 polynomials joining two sets of boundary derivatives 0..3 (Section 4 of the paper).

``y(t) = sum_{j=0}^{7} a_j lambda^j`` with lambda = t/T (the sum starts at j = 0,
docs/errata.md, E5).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

DEGREE = 7


def septic_coefficients(start: ArrayLike, goal: ArrayLike, duration: float) -> Array:
    """Coefficients a_0..a_7 (..., 8) from derivatives 0..3 at t = 0 and t = T (..., 4).

    The closed form printed in Section 4 of the paper.
    """
    s = np.asarray(start, dtype=float)
    g = np.asarray(goal, dtype=float)
    T = float(duration)
    ys, yds, ydds, y3s = (s[..., k] for k in range(4))
    yg, ydg, yddg, y3g = (g[..., k] for k in range(4))
    dy = yg - ys
    a0 = ys
    a1 = yds * T
    a2 = 0.5 * ydds * T**2
    a3 = y3s * T**3 / 6.0
    a4 = (
        35.0 * dy
        - (20.0 * yds + 15.0 * ydg) * T
        - (5.0 * ydds - 2.5 * yddg) * T**2
        - (2.0 / 3.0 * y3s + y3g / 6.0) * T**3
    )
    a5 = (
        -84.0 * dy
        + (45.0 * yds + 39.0 * ydg) * T
        + (10.0 * ydds - 7.0 * yddg) * T**2
        + (y3s + 0.5 * y3g) * T**3
    )
    a6 = (
        70.0 * dy
        - (36.0 * yds + 34.0 * ydg) * T
        - (7.5 * ydds - 6.5 * yddg) * T**2
        - (2.0 / 3.0 * y3s + 0.5 * y3g) * T**3
    )
    a7 = -20.0 * dy + 10.0 * (yds + ydg) * T + 2.0 * (ydds - yddg) * T**2 + (y3s + y3g) * T**3 / 6.0
    return np.stack([a0, a1, a2, a3, a4, a5, a6, a7], axis=-1)


@lru_cache(maxsize=64)
def derivative_matrix(order: int, duration: float) -> Array:
    """Matrix D (8 - order, 8): the order-th time derivative's coefficients in lambda are D @ a.

    Cached: treat the result as read-only.
    """
    rows = DEGREE + 1 - order
    D = np.zeros((max(rows, 0), DEGREE + 1))
    for j in range(order, DEGREE + 1):
        D[j - order, j] = math.perm(j, order) / duration**order
    D.setflags(write=False)
    return D


def derivative_table(coefficients: ArrayLike, duration: float, orders: int) -> Array:
    """Table C (8, orders, ...): derivative k at lambda is sum_j lambda^j C[j, k].

    Built once per polynomial, it turns the evaluation of all derivatives at N times into one
    product of the (N, 8) powers of lambda with C.
    """
    a = np.asarray(coefficients, dtype=float)
    table = np.zeros((DEGREE + 1, orders, *a.shape[:-1]))
    for k in range(orders):
        D = derivative_matrix(k, duration)
        table[: D.shape[0], k] = np.moveaxis(a @ D.T, -1, 0)
    return table


def powers(times: ArrayLike, duration: float) -> Array:
    """lambda^0..lambda^7 (N, 8) of lambda = t / T."""
    lam = np.asarray(times, dtype=float).reshape(-1) / duration
    out = np.empty((lam.size, DEGREE + 1))
    out[:, 0] = 1.0
    for j in range(1, DEGREE + 1):
        np.multiply(out[:, j - 1], lam, out=out[:, j])
    return out


def evaluate(coefficients: ArrayLike, times: ArrayLike, duration: float, orders: int) -> Array:
    """Derivatives 0..orders-1 at the given times: shape (N, orders) + coefficients.shape[:-1]."""
    return evaluate_table(derivative_table(coefficients, duration, orders), times, duration)


def evaluate_table(table: Array, times: ArrayLike, duration: float) -> Array:
    """The derivatives a :func:`derivative_table` holds, at times: shape (N, *table.shape[1:])."""
    rows = powers(times, duration) @ table.reshape(DEGREE + 1, -1)
    return rows.reshape(-1, *table.shape[1:])


def boundary_matrix(duration: float) -> Array:
    """The 8x8 matrix mapping a_0..a_7 to derivatives 0..3 at t = 0, then at t = T."""
    rows = []
    for lam in (0.0, 1.0):
        for k in range(4):
            D = derivative_matrix(k, duration)
            rows.append((lam ** np.arange(D.shape[0])) @ D)
    return np.array(rows)


def flat_at(rows: Array, duration: float, t: float) -> Array:
    """The derivatives (orders, 2) at one time t [s], clamped to [0, T], of the derivative
    table ``rows`` (DEGREE + 1, orders * 2) of :func:`derivative_table`: a dot product on plain
    floats, cheap enough for a controller's every step."""
    lam = min(max(float(t), 0.0), duration) / duration
    p = [1.0] * (DEGREE + 1)
    for j in range(1, DEGREE + 1):
        p[j] = p[j - 1] * lam
    return np.asarray(np.dot(p, rows).reshape(-1, 2))
