"""Writing results to files: every file is written beside its target and renamed into place.

:func:`atomic_write` is the one way the package writes a file (CSV, HTML, PNG): a failure (disk
full, Ctrl-C) leaves an existing file as it was and no partial file; a device or a named pipe is
written directly (:mod:`passive_arm.outputs` says which targets are which, and checks them).
Plans stream to CSV in blocks of :data:`CSV_BLOCK` samples, so memory stays bounded whatever the
number of samples.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import IO, Any

import numpy as np

from passive_arm._numbers import FRACTION, callback
from passive_arm.exceptions import InvalidShapeError, InvalidTypeError, OutputPathError
from passive_arm.outputs import STDOUT as STDOUT  # re-exported: export's names before outputs
from passive_arm.outputs import OutputTarget, check_output_folder, output_target
from passive_arm.outputs import check_output_path as check_output_path
from passive_arm.outputs import path_of as path_of
from passive_arm.trajectory import Plan, PlanSample, check_samples

PLAN_COLUMNS: tuple[str, ...] = (
    "t", "x", "y", "theta", "xd", "yd", "thetad", "cp_x", "cp_y", "gamma", "xi", "eta",
    "q1", "q2", "q3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3", "tau1", "tau2", "tau3",
)  # fmt: skip
"""Columns of a plan CSV, SI units and radians; q1, q2 actuated in chain order, q3 passive."""

CSV_BLOCK = 16384
"""Samples of a plan evaluated and written together by :func:`stream_plan_csv`."""


@contextmanager
def atomic_write(path: str | Path, binary: bool = False) -> Iterator[IO[Any]]:
    """A file open for writing beside ``path``, renamed to ``path`` when the block ends without
    error; on any error (an OSError becomes :class:`OutputPathError`) it is removed and an
    existing ``path`` is left as it was. A symbolic link is followed (its target is replaced, the
    link kept); a device or a named pipe (:mod:`passive_arm.outputs`) is written directly, and an
    error there (a full device) is raised the same way."""
    target = output_target(path)
    if target.stream:
        with _direct(target, binary) as handle:
            yield handle
        return
    try:
        descriptor, temporary = tempfile.mkstemp(
            dir=target.real.parent, prefix=f".{target.real.name}.", suffix=".part"
        )
    except OSError as error:
        raise OutputPathError(target.path, error.strerror or str(error)) from None
    try:
        exists = target.real.exists()
        os.chmod(temporary, target.real.stat().st_mode & 0o7777 if exists else _default_mode())
        with _opened(descriptor, binary) as handle:
            yield handle
        os.replace(temporary, target.real)
    except OSError as error:
        _remove(temporary)
        raise OutputPathError(target.path, error.strerror or str(error)) from None
    except BaseException:
        _remove(temporary)
        raise


@contextmanager
def _direct(target: OutputTarget, binary: bool) -> Iterator[IO[Any]]:
    """A device or a named pipe opened for writing (a pipe waits for its reader)."""
    try:
        descriptor = os.open(target.real, os.O_WRONLY)
        with _opened(descriptor, binary) as handle:
            yield handle
    except OSError as error:
        raise OutputPathError(target.path, error.strerror or str(error)) from None


def _opened(descriptor: int, binary: bool) -> IO[Any]:
    if binary:
        return os.fdopen(descriptor, "wb")
    return os.fdopen(descriptor, "w", encoding="utf-8", newline="")


@contextmanager
def staged_folder(folder: str | Path) -> Iterator[Path]:
    """A temporary folder inside ``folder`` (created if needed) whose files are renamed into
    ``folder`` when the block ends without error; on any error it is removed and ``folder``'s
    files are left as they were."""
    target = check_output_folder(folder)
    try:
        target.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(dir=target, prefix=".partial-"))
    except OSError as error:
        raise OutputPathError(target, error.strerror or str(error)) from None
    try:
        yield stage
        for path in sorted(stage.iterdir()):
            os.replace(path, target / path.name)
        stage.rmdir()
    except OSError as error:
        shutil.rmtree(stage, ignore_errors=True)
        raise OutputPathError(target, error.strerror or str(error)) from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise


def _default_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _remove(temporary: str) -> None:
    with suppress(OSError):
        os.unlink(temporary)


def plan_table(sample: PlanSample) -> np.ndarray:
    """The columns of :data:`PLAN_COLUMNS` as an array (N, 24)."""
    link, joints = sample.link, sample.joints
    columns = [sample.t, link.x, link.y, link.theta, link.xd, link.yd, link.thetad]
    columns += [sample.flat[:, 0, 0], sample.flat[:, 0, 1], link.gamma, link.xi, link.eta]
    columns += [joints.q, joints.qd, joints.qdd, sample.tau]
    return np.column_stack(columns)


def _write_rows(handle: IO[str], table: np.ndarray) -> None:
    np.savetxt(handle, table + 0.0, delimiter=",", fmt="%.17g")


def write_csv(path: str | Path, columns: tuple[str, ...], table: np.ndarray) -> Path:
    """Write ``table`` with a header line to ``path`` (full double precision), atomically;
    ``"-"`` writes to standard output."""
    table = np.asarray(table, dtype=float)
    if table.ndim != 2 or table.shape[1] != len(columns):
        meaning = f"one row per sample and one column per name of {columns}"
        raise InvalidShapeError("table", table, f"(N, {len(columns)})", table.shape, meaning)
    if str(path) == STDOUT:
        sys.stdout.write(",".join(columns) + "\n")
        _write_rows(sys.stdout, table)
        return Path(STDOUT)
    with atomic_write(path) as handle:
        handle.write(",".join(columns) + "\n")
        _write_rows(handle, table)
    return Path(path)


def write_plan_csv(sample: PlanSample, path: str | Path) -> Path:
    """Write a sampled plan as CSV with the columns of :data:`PLAN_COLUMNS`."""
    if not isinstance(sample, PlanSample):
        raise InvalidTypeError("sample", sample, "a PlanSample", "sample the plan: plan.sample(t)")
    return write_csv(path, PLAN_COLUMNS, plan_table(sample))


def stream_plan_csv(
    plan: Plan,
    samples: int,
    path: str | Path,
    progress: Callable[[float], None] | None = None,
) -> Path:
    """Write ``samples`` equally spaced samples of ``plan`` as CSV, :data:`CSV_BLOCK` at a time
    (bounded memory), atomically; ``progress`` gets the fraction done after each block."""
    samples = check_samples(samples)
    callback("progress", progress, FRACTION)
    if str(path) != STDOUT:
        check_output_path(path)
    step = plan.duration / (samples - 1)

    def write(handle: IO[str]) -> None:
        handle.write(",".join(PLAN_COLUMNS) + "\n")
        for first in range(0, samples, CSV_BLOCK):
            index = np.arange(first, min(first + CSV_BLOCK, samples))
            times = np.minimum(index * step, plan.duration)
            times[index == samples - 1] = plan.duration
            _write_rows(handle, plan_table(plan.sample(times)))
            if progress is not None:
                progress(min(first + CSV_BLOCK, samples) / samples)

    if str(path) == STDOUT:
        write(sys.stdout)
        return Path(STDOUT)
    with atomic_write(path) as handle:
        write(handle)
    return Path(path)
