"""What a controller is given, checked: the control time and the measured joints of one run (floats)
or of a batch (arrays), refused with the package's errors."""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.exceptions import (
    InvalidControlTimeError,
    InvalidMeasurementError,
    NonFiniteInputError,
)

Array = NDArray[np.float64]


def control_time(t: object) -> float:
    """The control time [s] as a float, refused unless it is a finite number >= 0."""
    if type(t) is float and t >= 0.0 and t != math.inf:  # the simulator's (NaN fails >= 0)
        return t
    if isinstance(t, bool) or not isinstance(t, numbers.Real):
        raise InvalidControlTimeError(t)
    value = float(t)
    if not (math.isfinite(value) and value >= 0.0):
        raise InvalidControlTimeError(t)
    return value


def measured_joints(
    q: ArrayLike, qd: ArrayLike, finite: bool = True
) -> tuple[list[float], list[float]]:
    """The measured joint positions and velocities as three floats each, refused with the
    package's error when they are not three numbers each, or (``finite``) not finite."""
    if isinstance(q, list) and isinstance(qd, list) and len(q) == len(qd) == 3:  # simulator
        values = q + qd
        if all(type(v) is float for v in values) and math.isfinite(sum(values)):
            return q, qd
    out = []
    for name, value in (("q", q), ("qd", qd)):
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidMeasurementError(name, value) from None
        if array.shape != (3,):
            raise InvalidMeasurementError(name, value)
        floats: list[float] = array.tolist()
        out.append(floats)
    if finite and not np.all(np.isfinite(out)):
        raise NonFiniteInputError("the measured joint positions and velocities", out)
    return out[0], out[1]


def measured_batch(q: ArrayLike, qd: ArrayLike, runs: int | None = None) -> tuple[Array, Array]:
    """The measured joints of B runs as float arrays (B, 3) each (``runs`` B if known), refused
    with the package's error otherwise; a batch keeps non-finite rows (runs that blew up)."""
    out = []
    for name, value in (("q", q), ("qd", qd)):
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidMeasurementError(name, value) from None
        if array.ndim != 2 or array.shape[1] != 3 or (runs is not None and len(array) != runs):
            raise InvalidMeasurementError(name, value)
        out.append(array)
    return out[0], out[1]
