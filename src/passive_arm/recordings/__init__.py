"""Data to and from a real arm: recorded runs (CSV, ROS 2 bags) and joint trajectories for a
robot's own controller (``trajectory_msgs/JointTrajectory`` as YAML or in a bag).

:func:`read_run` and :func:`write_run` choose the format by the path: ``.csv`` (the plain layout
``t,q1,q2,q3,[qd1,qd2,qd3,]tau1,tau2`` or passive-arm's tracking CSV), ``.mcap``, ``.db3`` or a
rosbag2 folder (``sensor_msgs/JointState``, the joints matched by the URDF's names).
"""

from __future__ import annotations

from pathlib import Path

from passive_arm._numbers import arm_of
from passive_arm.exceptions import InvalidCountError, InvalidTypeError, RecordingFormatError
from passive_arm.export import path_of
from passive_arm.model import Arm
from passive_arm.recordings.csv_files import read_run_csv, write_run_csv
from passive_arm.recordings.joint_trajectory import (
    DEFAULT_RATE,
    TRAJECTORY_TOPIC,
    JointTrajectory,
    plan_trajectory,
    read_trajectory_bag,
    trajectory_yaml,
    write_trajectory_bag,
    write_trajectory_yaml,
)
from passive_arm.recordings.rosbag import (
    CP_REFERENCE_TOPIC,
    CP_TOPIC,
    JOINT_STATES_TOPIC,
    Storage,
    read_run_bag,
    write_run_bag,
)
from passive_arm.recordings.run import DEFAULT_JOINT_NAMES, RecordedRun, recorded_run
from passive_arm.simulation import TrackingResult

BAG_SUFFIXES = (".mcap", ".db3")
"""File suffixes read as ROS 2 bags (a folder is a rosbag2 folder)."""


def is_bag(path: str | Path) -> bool:
    """Whether ``path`` names a ROS 2 bag: an .mcap or .db3 file, or a folder."""
    target = path_of(path)
    return target.suffix in BAG_SUFFIXES or target.is_dir()


def read_run(path: str | Path, arm: Arm | None = None, topic: str | None = None) -> RecordedRun:
    """The run recorded in ``path`` (CSV or ROS 2 bag, by its suffix). ``arm`` names the joints:
    a bag's JointState messages are matched by its URDF names (required for a bag); ``topic``
    the bag's JointState topic (default ``/joint_states``, or the only one)."""
    target = path_of(path)
    names = DEFAULT_JOINT_NAMES if arm is None else arm_of(arm).joint_names
    if is_bag(target):
        if arm is None:
            raise RecordingFormatError(
                str(target),
                "a bag's joints are found by name",
                "give the arm whose URDF names them: read_run(path, arm)",
            )
        return read_run_bag(target, names, topic)
    if target.suffix == ".csv":
        return read_run_csv(target, names)
    raise RecordingFormatError(
        str(target),
        f"files named '*{target.suffix}' are not runs passive-arm reads",
        "give a .csv, .mcap or .db3 file or a rosbag2 folder",
    )


def write_run(run: RecordedRun, path: str | Path, storage: Storage = "mcap") -> Path:
    """Write ``run`` to ``path``: CSV for ``.csv`` (or ``-``, standard output), an MCAP file for
    ``.mcap``, otherwise a new rosbag2 folder with ``storage`` "mcap" or "sqlite3"."""
    if not isinstance(run, RecordedRun):
        raise InvalidTypeError(
            "run", run, "a RecordedRun", "make one with recorded_run(...) or from_tracking(...)"
        )
    target = path_of(path)
    if target.suffix == ".csv" or str(target) == "-":
        return write_run_csv(run, target)
    if target.suffix == ".db3":
        raise RecordingFormatError(
            str(target), "a .db3 file needs its rosbag2 folder", "name the folder instead"
        )
    return write_run_bag(run, target, storage)


def from_tracking(result: TrackingResult, arm: Arm, every: int = 1) -> RecordedRun:
    """The recorded run of a simulated tracking run: its true joints, applied torques, CP and
    CP reference, every ``every``-th output step (``every`` = control period / dt writes the run
    at the control rate), the joints named as ``arm``'s URDF."""
    if not isinstance(result, TrackingResult):
        raise InvalidTypeError("result", result, "a TrackingResult", "give track(...)'s result")
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise InvalidCountError("every", every, 1)
    pick = slice(None, None, every)
    return recorded_run(
        result.t[pick],
        result.q[pick],
        result.tau[pick],
        arm_of(arm).joint_names,
        qd=result.qd[pick],
        cp=result.cp[pick],
        cp_reference=result.cp_reference[pick],
        source="tracking run",
    )


__all__ = [
    "BAG_SUFFIXES",
    "CP_REFERENCE_TOPIC",
    "CP_TOPIC",
    "DEFAULT_RATE",
    "JOINT_STATES_TOPIC",
    "TRAJECTORY_TOPIC",
    "JointTrajectory",
    "RecordedRun",
    "from_tracking",
    "is_bag",
    "plan_trajectory",
    "read_run",
    "read_run_bag",
    "read_run_csv",
    "read_trajectory_bag",
    "recorded_run",
    "trajectory_yaml",
    "write_run",
    "write_run_bag",
    "write_run_csv",
    "write_trajectory_bag",
    "write_trajectory_yaml",
]
