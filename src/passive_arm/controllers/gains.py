"""The gain row of eq. (14): the CP error dynamics of the flat tracking law, from poles or given."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from passive_arm.exceptions import InvalidGainsError, shown
from passive_arm.flat import Real

Array = NDArray[np.float64]

DEFAULT_POLES: tuple[float, float, float, float] = (-2.0, -2.0, -2.0, -2.0)
"""The paper's poles [1/s]: (s + 2)^4, the gain row [8 24 32 16] (docs/errata.md, E6)."""


@dataclass(frozen=True)
class Gains:
    """Gain row F = [f3 f2 f1 f0] of eq. (14), the same for both CP coordinates.

    It multiplies the errors of the third, second, first and zeroth derivative (docs/errata.md,
    E6).
    """

    F: Array

    def __post_init__(self) -> None:
        """Refuse a gain row that is not four finite numbers making the error dynamics stable
        (s^4 + f3 s^3 + f2 s^2 + f1 s + f0 with every root in the open left half-plane)."""
        try:
            F = np.asarray(self.F, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InvalidGainsError(
                f"the gain row F must be four numbers, got {self.F!r}"
            ) from None
        if F.shape != (4,) or not np.all(np.isfinite(F)):
            raise InvalidGainsError(f"the gain row F must be four finite numbers, got {shown(F)}")
        if np.any(np.roots(np.r_[1.0, F]).real >= 0.0):
            raise InvalidGainsError(
                f"the gain row F = {shown(F)} leaves an error-dynamics pole with real part >= 0; "
                "give gains of a stable s^4 + f3 s^3 + f2 s^2 + f1 s + f0, e.g. Gains.from_poles"
            )
        object.__setattr__(self, "F", F)

    @classmethod
    def from_poles(cls, poles: Sequence[float]) -> Gains:
        """Gains placing the error dynamics' four real poles (all < 0) [1/s]."""
        try:
            p = np.asarray(poles, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InvalidGainsError(f"give one or four finite poles, got {shown(poles)}") from None
        if p.size == 1:
            p = np.repeat(p, 4)
        if p.size != 4 or not np.all(np.isfinite(p)):
            raise InvalidGainsError(f"give one or four finite poles, got {shown(p)}")
        if np.any(p >= 0.0):
            raise InvalidGainsError(
                f"poles must lie in the open left half-plane (negative), got {shown(p)}; "
                "e.g. -2 for the paper's gains [8 24 32 16]"
            )
        coefficients = np.poly(p)  # s^4 + f3 s^3 + f2 s^2 + f1 s + f0
        return cls(F=np.asarray(coefficients[1:], dtype=float))

    def law(self, desired: Sequence[float], measured: Sequence[Real]) -> Real:
        """Eq. (14) for one coordinate: desired derivatives 0..4 against measured 0..3.

        Floats or arrays alike (the single controller and the batch use it).
        """
        f3, f2, f1, f0 = self._coefficients
        d0, d1, d2, d3, d4 = desired
        y0, y1, y2, y3 = measured
        return d4 + f3 * (d3 - y3) + f2 * (d2 - y2) + f1 * (d1 - y1) + f0 * (d0 - y0)

    @cached_property
    def _coefficients(self) -> tuple[float, float, float, float]:
        f3, f2, f1, f0 = self.F.tolist()
        return f3, f2, f1, f0
