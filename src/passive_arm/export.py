"""CSV export of a planned joint trajectory and its torques, for a real controller."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from passive_arm.exceptions import OutputPathError
from passive_arm.trajectory import PlanSample

PLAN_COLUMNS: tuple[str, ...] = (
    "t", "x", "y", "theta", "xd", "yd", "thetad", "cp_x", "cp_y", "gamma", "xi", "eta",
    "q1", "q2", "q3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3", "tau1", "tau2", "tau3",
)  # fmt: skip
"""Columns of a plan CSV, SI units and radians; q1, q2 actuated in chain order, q3 passive."""


def plan_table(sample: PlanSample) -> np.ndarray:
    """The columns of :data:`PLAN_COLUMNS` as an array (N, 24)."""
    link, joints = sample.link, sample.joints
    columns = [sample.t, link.x, link.y, link.theta, link.xd, link.yd, link.thetad]
    columns += [sample.flat[:, 0, 0], sample.flat[:, 0, 1], link.gamma, link.xi, link.eta]
    columns += [joints.q, joints.qd, joints.qdd, sample.tau]
    return np.column_stack(columns)


def write_csv(path: str | Path, columns: tuple[str, ...], table: np.ndarray) -> Path:
    """Write ``table`` with a header line to ``path`` (full double precision)."""
    path = Path(path)
    if path.is_dir():
        raise OutputPathError(path, "it is a folder")
    if not path.parent.is_dir():
        raise OutputPathError(path, f"folder '{path.parent}' does not exist")
    try:
        np.savetxt(
            path, table + 0.0, delimiter=",", header=",".join(columns), comments="", fmt="%.17g"
        )
    except OSError as error:
        raise OutputPathError(path, error.strerror or str(error)) from None
    return path


def write_plan_csv(sample: PlanSample, path: str | Path) -> Path:
    """Write a sampled plan as CSV with the columns of :data:`PLAN_COLUMNS`."""
    return write_csv(path, PLAN_COLUMNS, plan_table(sample))
