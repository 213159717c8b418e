"""What every command checks before its work: its outputs (where they go, their format, that none
overwrites another or an input) and the size of what it is asked to compute."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from passive_arm.exceptions import InvalidTimeStepError, OutputPathError
from passive_arm.outputs import (
    STDOUT,
    check_distinct_outputs,
    check_output_folder,
    output_target,
)
from passive_arm.trajectory import MAX_SAMPLES

FOLDER_OUTPUTS = ("demo", "ur5")
"""Commands whose ``--out`` is a folder."""

HTML_SUFFIXES = (".html", ".htm")

STEP_BYTES = 210
"""Memory a closed-loop run keeps per integration step [bytes]: the state (8 floats), the applied
torques (2) and the result's 16 columns."""


def check_outputs(args: argparse.Namespace) -> None:
    """Every output of ``args`` (``--out``, ``--html``, ``--plot``, ``--record``) checked before
    the work: its folder exists and can be written, the file can be written, its format is known,
    no two name the same file and none names an input read (``--urdf``, identify's RUN); only a
    CSV goes to standard output."""
    given = {f"--{name}": getattr(args, name, None) for name in ("out", "html", "plot", "record")}
    paths = {option: Path(path) for option, path in given.items() if path is not None}
    if args.command in FOLDER_OUTPUTS:
        check_output_folder(paths["--out"])
        return
    for option, path in paths.items():
        if str(path) != STDOUT:
            continue
        if option == "--out" and args.command == "sweep":
            raise OutputPathError(
                path, "a sweep prints its summary on standard output", "give the table a file name"
            )
        if option != "--out":
            what = "the scene" if option == "--html" else "a figure"
            raise OutputPathError(path, f"{what} cannot go to standard output", "give a file name")
    inputs = {"--urdf": getattr(args, "urdf", None), "RUN": getattr(args, "run", None)}
    check_distinct_outputs(paths, inputs)
    for option, path in paths.items():
        if str(path) == STDOUT or output_target(path).stream:
            continue
        if option == "--html" and path.suffix.lower() not in HTML_SUFFIXES:
            raise OutputPathError(path, "the scene is an HTML page", "end the name with .html")
        if option == "--plot":
            from passive_arm.plots import figure_format

            figure_format(path)


def check_run_length(option: str, end: float | None, dt: float) -> None:
    """Refuse a closed-loop run to ``end`` [s] (given by ``option``; None: not given) of more
    than :data:`~passive_arm.trajectory.MAX_SAMPLES` steps of ``dt`` [s] before it
    starts: every step is kept in memory (:data:`STEP_BYTES` each)."""
    if end is None or not (math.isfinite(end) and math.isfinite(dt) and dt > 0.0 and end > 0.0):
        return  # the planner and the simulation refuse bad values with their own messages
    steps = end / dt
    if steps > MAX_SAMPLES:
        raise InvalidTimeStepError(
            option,
            end,
            f"at most {MAX_SAMPLES * dt:g} s at --dt {dt:g} s ({MAX_SAMPLES} steps: a run keeps "
            f"every step in memory, {STEP_BYTES} bytes each, and {steps:.3g} steps would need "
            f"{_size(steps * STEP_BYTES)}; shorten the run or lengthen --dt)",
        )


def _size(size: float) -> str:
    for unit in ("bytes", "kB", "MB", "GB", "TB", "PB"):
        if size < 1000.0:
            return f"{size:.3g} {unit}"
        size /= 1000.0
    return f"{size:.3g} EB"
