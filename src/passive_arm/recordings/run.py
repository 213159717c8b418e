"""A recorded run of the arm: what a log of a real arm (or of a simulation) holds.

A log has times, the three joints' positions (encoders) and the two actuated joints' torques (the
commanded ones, or a drive's current times its torque constant); some logs also hold velocities,
and passive-arm's own tracking runs hold the CP actual and reference. :func:`recorded_run` checks
all of it once (shapes, finite values, strictly increasing time), so that whatever reads a run
(the identification, the file writers) can rely on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.exceptions import (
    InvalidShapeError,
    NonFiniteRecordingError,
    NonMonotonicTimeError,
    RunTooShortError,
)

Array = NDArray[np.float64]

DEFAULT_JOINT_NAMES = ("q1", "q2", "q3")
"""Joint names of a run whose file names none (the plain CSV layout)."""


@dataclass(frozen=True)
class RecordedRun:
    """A run sampled at times ``t`` (N,) [s]: joint positions ``q`` (N, 3) [rad or m] (q1, q2
    actuated, q3 passive), actuated torques ``tau`` (N, 2) [N m or N]; where the log has them,
    velocities ``qd`` (N, 3) and the CP ``cp`` and its reference ``cp_reference`` (N, 2) [m].
    ``joint_names`` are the URDF names of the three joints; ``source`` says where the run comes
    from (a file name), for messages. Make one with :func:`recorded_run`, which checks it."""

    t: Array
    q: Array
    tau: Array
    joint_names: tuple[str, str, str] = DEFAULT_JOINT_NAMES
    qd: Array | None = field(default=None, repr=False)
    cp: Array | None = field(default=None, repr=False)
    cp_reference: Array | None = field(default=None, repr=False)
    source: str = ""

    @property
    def samples(self) -> int:
        """The number of samples N."""
        return int(self.t.size)

    @property
    def duration(self) -> float:
        """Time from the first sample to the last [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def period(self) -> float:
        """The mean sampling period [s]."""
        return self.duration / (self.samples - 1)


def recorded_run(
    t: ArrayLike,
    q: ArrayLike,
    tau: ArrayLike,
    joint_names: tuple[str, str, str] = DEFAULT_JOINT_NAMES,
    qd: ArrayLike | None = None,
    cp: ArrayLike | None = None,
    cp_reference: ArrayLike | None = None,
    source: str = "",
) -> RecordedRun:
    """A :class:`RecordedRun` of the given arrays, checked: ``t`` (N,) with N >= 2 strictly
    increasing, ``q`` (N, 3), ``tau`` (N, 2), the optional ``qd`` (N, 3), ``cp`` and
    ``cp_reference`` (N, 2), every value finite. The arrays are copied and made read-only.

    Raises :class:`~passive_arm.exceptions.InvalidShapeError`,
    :class:`~passive_arm.exceptions.NonFiniteRecordingError` (naming the column and the sample),
    :class:`~passive_arm.exceptions.NonMonotonicTimeError` or
    :class:`~passive_arm.exceptions.RunTooShortError`.
    """
    times = _column_block("t", t, None, source)
    n = times.size
    if n < 2:
        raise RunTooShortError(source, f"it has {n} sample{'s' * (n != 1)}", "a run needs two")
    arrays = {
        "q": _column_block("q", q, (n, 3), source),
        "tau": _column_block("tau", tau, (n, 2), source),
        "qd": None if qd is None else _column_block("qd", qd, (n, 3), source),
        "cp": None if cp is None else _column_block("cp", cp, (n, 2), source),
        "cp_reference": (
            None
            if cp_reference is None
            else _column_block("cp_reference", cp_reference, (n, 2), source)
        ),
    }
    _check_finite(source, times, {"t": times, **{k: v for k, v in arrays.items() if v is not None}})
    steps = np.diff(times)
    if np.any(steps <= 0.0):
        k = int(np.argmax(steps <= 0.0))
        raise NonMonotonicTimeError(source, k + 1, float(times[k]), float(times[k + 1]))
    names = tuple(str(name) for name in joint_names)
    if len(names) != 3:
        raise InvalidShapeError(
            "joint_names", joint_names, "(3,)", (len(names),), "the three joints' URDF names"
        )
    return RecordedRun(
        t=times,
        joint_names=(names[0], names[1], names[2]),
        source=source,
        **arrays,  # type: ignore[arg-type]
    )


def _column_block(name: str, value: ArrayLike, shape: tuple[int, int] | None, source: str) -> Array:
    """``value`` as a read-only float array of ``shape`` ((N,) for the times)."""
    expected = "(N,)" if shape is None else str(shape)
    meaning = (
        "the times [s]" if shape is None else f"one row per sample of the run ({source or 'run'})"
    )
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidShapeError(name, value, expected, None, meaning) from None
    if (shape is None and array.ndim != 1) or (shape is not None and array.shape != shape):
        raise InvalidShapeError(name, value, expected, array.shape, meaning)
    array.setflags(write=False)
    return array


def _check_finite(source: str, times: Array, arrays: dict[str, Array]) -> None:
    """Refuse the first value that is not finite, naming its column as a CSV does (q2, tau1,
    cp_x_ref, ...) and its sample."""
    for name, array in arrays.items():
        bad = ~np.isfinite(array)
        if not bad.any():
            continue
        row = int(np.argmax(bad.any(axis=-1) if array.ndim == 2 else bad))
        label = name
        if array.ndim == 2:
            column = int(np.argmax(bad[row]))
            if name == "cp":
                label = f"cp_{'xy'[column]}"
            elif name == "cp_reference":
                label = f"cp_{'xy'[column]}_ref"
            else:
                label = f"{name}{column + 1}"
        time = float(times[row]) if name != "t" and np.isfinite(times[row]) else None
        raise NonFiniteRecordingError(source, label, row, time)


UNIFORM_TOLERANCE = 1e-3
"""Largest deviation of a sampling period from the mean, relative to it, of a run taken as
uniformly sampled."""


def uniformly_sampled(run: RecordedRun) -> RecordedRun:
    """``run`` itself if its samples are evenly spaced (within :data:`UNIFORM_TOLERANCE`), else
    the run linearly interpolated at its mean period from its first time (a real log's times
    jitter; filters and differences need an even grid)."""
    steps = np.diff(run.t)
    if np.max(np.abs(steps - run.period)) <= UNIFORM_TOLERANCE * run.period:
        return run
    times = run.t[0] + np.arange(run.samples) * run.period
    times[-1] = run.t[-1]

    def resampled(values: Array) -> Array:
        return np.column_stack([np.interp(times, run.t, column) for column in values.T])

    def optional(values: Array | None) -> Array | None:
        return None if values is None else resampled(values)

    return recorded_run(
        times,
        resampled(run.q),
        resampled(run.tau),
        run.joint_names,
        optional(run.qd),
        optional(run.cp),
        optional(run.cp_reference),
        f"{run.source} (resampled)",
    )
