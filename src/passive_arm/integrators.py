"""Fixed-step RK4 and adaptive Dormand-Prince 5(4), for the simulation loops.

The state is a list: of floats for one arm (a handful of numbers, for which plain Python
arithmetic is several times faster than numpy's per-call overhead; benchmarks/README.md, the
single-run rows) or of arrays for a batch of runs, so the same RK4 serves both.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from passive_arm.exceptions import UnknownChoiceError

Array = NDArray[np.float64]
Integrator = Literal["rk4", "rk45"]
Rates = Callable[[float, list[Any]], list[Any]]


def rk4_step(rates: Rates, t: float, x: list[Any], h: float) -> list[Any]:
    """One classical RK4 step of length h [s] of x' = rates(t, x), for a list of floats or of
    arrays."""
    half = 0.5 * h
    k1 = rates(t, x)
    # zip(strict=False): the stages have the state's length, no need to check at every step
    k2 = rates(t + half, [a + half * b for a, b in zip(x, k1, strict=False)])
    k3 = rates(t + half, [a + half * b for a, b in zip(x, k2, strict=False)])
    k4 = rates(t + h, [a + h * b for a, b in zip(x, k3, strict=False)])
    sixth = h / 6.0
    return [
        a + sixth * (b1 + 2.0 * (b2 + b3) + b4)
        for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4, strict=False)
    ]


INTEGRATORS: tuple[str, ...] = ("rk4", "rk45")


def check_integrator(method: str) -> None:
    """Refuse an integrator name that is not one of :data:`INTEGRATORS`."""
    if method not in INTEGRATORS:
        raise UnknownChoiceError("integrator", method, INTEGRATORS)


def advance(rates: Rates, t: float, x: list[float], h: float, method: Integrator) -> list[float]:
    """One output step of length h: an RK4 step, or adaptive Dormand-Prince 5(4) over h."""
    if method == "rk4":
        return rk4_step(rates, t, x, h)
    return list(dormand_prince(rates, t, np.array(x), t + h).tolist())


_DP_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_DP_A = [
    [],
    [1 / 5],
    [3 / 40, 9 / 40],
    [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
]
_DP_B5 = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
_DP_B4 = np.array([5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])


def dormand_prince(
    rates: Rates,
    t0: float,
    x0: Array,
    t1: float,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> Array:
    """Adaptive Dormand-Prince 5(4) from t0 to t1 (local extrapolation, standard step control)."""
    t, x, h = t0, x0.copy(), t1 - t0
    while t < t1 - 1e-15:
        h = min(h, t1 - t)
        k = np.empty((7, x.size))
        for i in range(7):
            increment = sum((a * k[j] for j, a in enumerate(_DP_A[i])), np.zeros_like(x))
            k[i] = rates(t + _DP_C[i] * h, (x + h * increment).tolist())
        x5 = x + h * (_DP_B5 @ k)
        error = h * ((_DP_B5 - _DP_B4) @ k)
        scale = atol + rtol * np.maximum(np.abs(x), np.abs(x5))
        norm = float(np.sqrt(np.mean((error / scale) ** 2)))
        if norm <= 1.0:
            t, x = t + h, x5
        h *= min(5.0, max(0.2, 0.9 * norm ** (-0.2))) if norm > 0.0 else 5.0
    return x
