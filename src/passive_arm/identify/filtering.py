"""Velocities and accelerations from recorded positions, by a zero-phase filter (D15).

A recorded run is offline, so it can be filtered without lag. The filter multiplies each
frequency f of the signal by the real gain 1 / (1 + (f / fc)^(2n)): the squared magnitude of an
n-th order Butterworth low-pass, which is what running that filter forward and backward gives,
applied here in the frequency domain (numpy's FFT) with no phase at all. Flat below the cutoff
fc (1 - (f/fc)^(2n)), it falls by 2n x 6 dB per octave above. The signal is first extended at
each end by its odd reflection (so that the FFT's wrap-around sees no jump), and the filter's
edge effects are trimmed afterwards (:meth:`ZeroPhaseFilter.settling`). The derivatives of the
smoothed positions are then taken by fourth-order central differences. The same filter, applied
to both sides of the linear torque equation (the torques and every regressor column), keeps the
equation exact while removing what lies above fc (torque noise, encoder steps); the rows are
then decimated to the rate the filter leaves.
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
        x = np.array(values, dtype=float)
        if self.cutoff is None:
            return x
        if self.cutoff >= 0.5 * rate:
            raise InvalidNumberError(
                "the filter's cutoff", self.cutoff, f"Hz, below the run's Nyquist {0.5 * rate:g} Hz"
            )
        n = x.shape[0]
        pad = min(n - 1, self.settling(rate))
        after = min(n - 1, _fast_length(n + 2 * pad) - n - pad)  # an FFT size of small primes
        head = 2.0 * x[:1] - x[pad:0:-1]
        tail = 2.0 * x[-1:] - x[-2 : -after - 2 : -1]
        extended = np.concatenate([head, x, tail])
        frequencies = np.fft.rfftfreq(extended.shape[0], 1.0 / rate)
        gain = 1.0 / (1.0 + (frequencies / self.cutoff) ** (2 * self.order))
        spectrum = np.fft.rfft(extended, axis=0) * gain.reshape(-1, *([1] * (x.ndim - 1)))
        return np.asarray(np.fft.irfft(spectrum, n=extended.shape[0], axis=0)[pad : pad + n])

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


def _fast_length(n: int) -> int:
    """The least 2^a 3^b 5^c >= n (an FFT of such a length is fast)."""
    best = 1 << (n - 1).bit_length()
    power5 = 1
    while power5 < best:
        power35 = power5
        while power35 < best:
            size = power35 << max(0, (n - 1) // power35).bit_length()
            best = min(best, size)
            power35 *= 3
        power5 *= 5
    return best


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
