"""Velocities and accelerations from recorded positions, by a zero-phase filter (D13).

A recorded run is offline, so it can be filtered forward and backward: a Butterworth low-pass run
both ways (``scipy.signal.sosfiltfilt``) has zero phase, so the smoothed positions do not lag, and
a squared magnitude (gain 1/(1 + (f/fc)^(2n)) per pass), flat below the cutoff fc. The
derivatives of the smoothed positions are then taken by fourth-order central differences. The
same filter, applied to both sides of the linear torque equation (the torques and every
regressor column), keeps the equation exact while removing what lies above fc (torque noise,
encoder steps); the rows are then decimated to the rate the filter leaves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from passive_arm._numbers import real, whole_number
from passive_arm.exceptions import InvalidNumberError

Array = NDArray[np.float64]

DEFAULT_CUTOFF = 10.0
"""Cutoff of the default filter [Hz]: several times an excitation motion's highest harmonic, far
below a 1 kHz log's Nyquist frequency."""


@dataclass(frozen=True)
class ZeroPhaseFilter:
    """A Butterworth low-pass of ``order`` at ``cutoff`` [Hz], run forward and backward; a cutoff
    of None leaves the positions as they are (for exact, noise-free runs)."""

    cutoff: float | None = DEFAULT_CUTOFF
    order: int = 4

    def __post_init__(self) -> None:
        if self.cutoff is not None:
            cutoff = real("the filter's cutoff", self.cutoff, "Hz")
            if not (math.isfinite(cutoff) and cutoff > 0.0):
                raise InvalidNumberError("the filter's cutoff", self.cutoff, "Hz, above 0")
        whole_number("the filter's order", self.order, 1, 10)

    def apply(self, values: Array, rate: float) -> Array:
        """``values`` (N, ...) sampled at ``rate`` [Hz], filtered along the first axis."""
        if self.cutoff is None:
            return np.array(values, dtype=float)
        from scipy.signal import butter, sosfiltfilt

        if self.cutoff >= 0.5 * rate:
            raise InvalidNumberError(
                "the filter's cutoff", self.cutoff, f"Hz, below the run's Nyquist {0.5 * rate:g} Hz"
            )
        sections = butter(self.order, self.cutoff, output="sos", fs=rate)
        return np.asarray(sosfiltfilt(sections, values, axis=0))

    def settling(self, rate: float) -> int:
        """Samples at each end of a run where the filter's start and end transients remain
        (three periods of the cutoff), plus the differences' two."""
        if self.cutoff is None:
            return 2
        return 2 + math.ceil(3.0 * rate / self.cutoff)

    def decimation(self, rate: float) -> int:
        """Keep every this-many-th filtered row: four rows per period of the cutoff, so that
        the kept rows still resolve everything the filter passes."""
        if self.cutoff is None:
            return 1
        return max(1, math.floor(rate / (4.0 * self.cutoff)))


def central_derivatives(values: Array, step: float) -> tuple[Array, Array]:
    """First and second derivatives (N, ...) of samples ``values`` (N, ...) spaced by ``step``
    [s], by fourth-order central differences (error O(step^4)); the two samples at each end,
    where the stencil does not fit, by second-order ones."""
    x = np.asarray(values, dtype=float)
    first = np.gradient(x, step, axis=0, edge_order=2)
    second = np.gradient(first, step, axis=0, edge_order=2)
    inner = slice(2, -2)
    first[inner] = (x[:-4] - 8.0 * x[1:-3] + 8.0 * x[3:-1] - x[4:]) / (12.0 * step)
    second[inner] = (-x[:-4] + 16.0 * x[1:-3] - 30.0 * x[2:-2] + 16.0 * x[3:-1] - x[4:]) / (
        12.0 * step**2
    )
    return first, second
