"""Recorded runs as CSV: the plain layout of a log and passive-arm's own tracking CSV.

The plain layout is ``t,q1,q2,q3,[qd1,qd2,qd3,]tau1,tau2`` (SI units, radians; q1, q2 actuated, q3
passive, in chain order). A tracking CSV (:data:`~passive_arm.simulation.TRACK_COLUMNS`) has
those columns and more (the CP, gamma, the compensator); the columns are found by name, in any
order, and others are ignored.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np

from passive_arm.exceptions import RecordingColumnsError, RecordingFormatError, RunTooShortError
from passive_arm.export import path_of, write_csv
from passive_arm.recordings.run import DEFAULT_JOINT_NAMES, RecordedRun, recorded_run

REQUIRED = ("t", "q1", "q2", "q3", "tau1", "tau2")
"""The columns every run's CSV has."""
OPTIONAL = {
    "qd": ("qd1", "qd2", "qd3"),
    "cp": ("cp_x", "cp_y"),
    "cp_reference": ("cp_x_ref", "cp_y_ref"),
}
"""Groups of columns a run's CSV may have, each all or none."""


def read_run_csv(
    path: str | Path, joint_names: tuple[str, str, str] = DEFAULT_JOINT_NAMES
) -> RecordedRun:
    """The run in the CSV file ``path`` (plain layout or a tracking CSV); its joints are called
    ``joint_names`` (a CSV names them q1, q2, q3).

    Raises :class:`~passive_arm.exceptions.RecordingColumnsError` for a header without the
    columns of :data:`REQUIRED`, :class:`~passive_arm.exceptions.RecordingFormatError` for a
    value that is not a number, and the errors of
    :func:`~passive_arm.recordings.run.recorded_run`.
    """
    source = str(path_of(path))
    try:
        with open(source, encoding="utf-8") as handle:
            header = [name.strip() for name in handle.readline().strip().split(",")]
            missing = [name for name in REQUIRED if name not in header]
            if missing:
                raise RecordingColumnsError(source, missing, [n for n in header if n])
            table = _numbers(handle, source, len(header))
    except OSError as error:
        raise RecordingFormatError(
            source, f"cannot be read ({error.strerror or error})", "check the path"
        ) from None
    if table.shape[0] == 0:
        raise RunTooShortError(source, "it has a header and no samples", "a run needs two")

    def columns(names: tuple[str, ...]) -> np.ndarray:
        return table[:, [header.index(name) for name in names]]

    optional = {}
    for key, names in OPTIONAL.items():
        present = [name in header for name in names]
        if any(present) and not all(present):
            raise RecordingColumnsError(
                source, [n for n, p in zip(names, present, strict=True) if not p], header
            )
        optional[key] = columns(names) if all(present) else None
    return recorded_run(
        columns(("t",))[:, 0],
        columns(("q1", "q2", "q3")),
        columns(("tau1", "tau2")),
        joint_names,
        source=source,
        **optional,
    )


def _numbers(handle: Iterable[str], source: str, width: int) -> np.ndarray:
    """The CSV's rows after the header as an array (N, width); a row that is not ``width``
    numbers is refused with its line number."""
    rows = []
    for line_number, line in enumerate(handle, start=2):
        text = line.strip()
        if not text:
            continue
        fields = text.split(",")
        try:
            if len(fields) != width:
                raise ValueError
            rows.append([float(field) for field in fields])
        except ValueError:
            raise RecordingFormatError(
                source,
                f"line {line_number} is not {width} numbers: {text[:60]!r}",
                "write one number per column on every line",
            ) from None
    return np.array(rows, dtype=float).reshape(-1, width)


def run_columns(run: RecordedRun) -> tuple[str, ...]:
    """The CSV columns of ``run``: the plain layout plus the optional groups it has."""
    columns = [*REQUIRED[:4]]
    if run.qd is not None:
        columns += OPTIONAL["qd"]
    columns += REQUIRED[4:]
    for key in ("cp", "cp_reference"):
        if getattr(run, key) is not None:
            columns += OPTIONAL[key]
    return tuple(columns)


def write_run_csv(run: RecordedRun, path: str | Path) -> Path:
    """Write ``run`` as CSV in the plain layout (with its velocities and CP where it has them),
    full double precision, atomically (``"-"``: standard output); :func:`read_run_csv` reads it
    back exactly."""
    blocks = [run.t[:, None], run.q]
    if run.qd is not None:
        blocks.append(run.qd)
    blocks.append(run.tau)
    blocks += [block for block in (run.cp, run.cp_reference) if block is not None]
    return write_csv(path, run_columns(run), np.hstack(blocks))
