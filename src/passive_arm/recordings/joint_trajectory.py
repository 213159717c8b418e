"""Motions for a robot's own controller: ``trajectory_msgs/JointTrajectory``, as YAML and in bags.

A :class:`JointTrajectory` holds what ros2_controllers' ``joint_trajectory_controller`` follows:
per point the joints' positions, velocities, accelerations and feed-forward effort, and the
``time_from_start``. A plan gives the two actuated joints' motion and RNEA torques, and lists the
passive joint as a state-only joint (its planned angle, zero effort): configure the controller
with all three ``joints`` and the two actuated ones as ``command_joints``.

:func:`write_trajectory_yaml` writes the goal of a ``control_msgs/action/FollowJointTrajectory``,
as ``ros2 action send_goal`` takes it::

    ros2 action send_goal /joint_trajectory_controller/follow_joint_trajectory \\
        control_msgs/action/FollowJointTrajectory "$(cat plan.yaml)"

A command-line argument holds at most 128 KiB on Linux, about 400 points of a three-joint
trajectory: use a lower rate, or :func:`write_trajectory_bag` and ``ros2 bag play plan.mcap``,
which publishes the trajectory once on the controller's topic.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from passive_arm._numbers import real
from passive_arm.exceptions import InvalidNumberError, RecordingFormatError, RunTooShortError
from passive_arm.export import atomic_write, path_of
from passive_arm.recordings.rosbag import (
    Storage,
    bag_reader,
    bag_writer,
    messages,
    ros_time,
    stamp_ns,
    topic_of,
    typestore,
)
from passive_arm.trajectory import Plan, plan_of

Array = NDArray[np.float64]

TRAJECTORY_TOPIC = "/joint_trajectory_controller/joint_trajectory"
"""The topic of ros2_controllers' joint_trajectory_controller (its default name)."""
JOINT_TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
DEFAULT_RATE = 20.0
"""Points per second of an exported trajectory [Hz]: the controller interpolates between them
with the velocities and accelerations (quintic splines), and 20 Hz keeps a 10 s plan's YAML
under the command line's limit."""
ARGUMENT_LIMIT = 128 * 1024
"""The longest command-line argument Linux accepts [bytes] (MAX_ARG_STRLEN)."""


@dataclass(frozen=True)
class JointTrajectory:
    """A ``trajectory_msgs/JointTrajectory``: ``joint_names``, and per point (N) its
    ``time_from_start`` [s], ``positions``, ``velocities``, ``accelerations`` (N, joints) [rad, m
    and their rates] and ``effort`` (N, joints) [N m or N]."""

    joint_names: tuple[str, ...]
    time_from_start: Array
    positions: Array
    velocities: Array
    accelerations: Array
    effort: Array


def plan_trajectory(plan: Plan, rate: float = DEFAULT_RATE) -> JointTrajectory:
    """The joint trajectory of ``plan`` at ``rate`` [Hz] from t = 0 to T (the last point at T):
    the three joints' planned motion, the effort the RNEA torques of the actuated pair and 0 for
    the passive joint (a state-only joint)."""
    plan = plan_of(plan)
    times = sample_times(plan.duration, rate)
    sample = plan.sample(times)
    effort = np.column_stack([sample.tau[:, :2], np.zeros(times.size)])
    joints = sample.joints
    return JointTrajectory(plan.arm.joint_names, times, joints.q, joints.qd, joints.qdd, effort)


def sample_times(duration: float, rate: float) -> Array:
    """Times from 0 to ``duration`` [s] every 1/``rate`` [Hz], ending at ``duration``, each a
    whole number of nanoseconds (ROS time's resolution: what a message holds is exact)."""
    rate = real("rate", rate, "Hz")
    if not (np.isfinite(rate) and rate > 0.0):
        raise InvalidNumberError("rate", rate, "Hz, a positive number")
    count = int(np.floor(duration * rate * (1.0 + 1e-12)))
    times = np.arange(count + 1) / rate
    if abs(times[-1] - duration) > 1e-9:
        times = np.append(times, duration)
    ticks = np.minimum(np.rint(times * 1e9), np.floor(duration * 1e9))
    return np.asarray(ticks / 1e9)


def _number(value: float) -> str:
    """A float as YAML that PyYAML (YAML 1.1, what ``ros2`` parses with) reads back exactly: the
    shortest repr, with a decimal point in the mantissa ('1e-05' would be a string there)."""
    text = repr(float(value))
    mantissa, _, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    return f"{mantissa}e{exponent}" if exponent else mantissa


def _quoted(name: str) -> str:
    """A joint name as a single-quoted YAML scalar (a name like 'on' is not a boolean)."""
    return "'" + name.replace("'", "''") + "'"


def _duration(seconds: float) -> str:
    sec, nanosec = divmod(int(stamp_ns(np.array([seconds]))[0]), 1_000_000_000)
    return f"{{sec: {sec}, nanosec: {nanosec}}}"


def trajectory_yaml(trajectory: JointTrajectory) -> str:
    """The goal of a ``FollowJointTrajectory`` action holding ``trajectory``, as YAML (one flow
    mapping per point)."""
    lines = [
        "trajectory:",
        "  header: {stamp: {sec: 0, nanosec: 0}, frame_id: ''}",
        f"  joint_names: [{', '.join(_quoted(n) for n in trajectory.joint_names)}]",
        "  points:",
    ]
    fields = ("positions", "velocities", "accelerations", "effort")
    for k, t in enumerate(trajectory.time_from_start.tolist()):
        values = ", ".join(
            f"{name}: [{', '.join(map(_number, getattr(trajectory, name)[k]))}]" for name in fields
        )
        lines.append(f"  - {{{values}, time_from_start: {_duration(t)}}}")
    return "\n".join(lines) + "\n"


def write_trajectory_yaml(trajectory: JointTrajectory, path: str | Path) -> Path:
    """Write :func:`trajectory_yaml` to ``path`` (atomically); returns the path."""
    with atomic_write(path) as handle:
        handle.write(trajectory_yaml(trajectory))
    return path_of(path)


def write_trajectory_bag(
    trajectory: JointTrajectory,
    path: str | Path,
    topic: str = TRAJECTORY_TOPIC,
    storage: Storage = "mcap",
) -> Path:
    """Write ``trajectory`` as one ``trajectory_msgs/JointTrajectory`` message on ``topic`` in a
    ROS 2 bag (``.mcap``: one MCAP file; else a rosbag2 folder), stamped 0 (start on receipt)."""
    store = typestore()
    msgs = store.types
    point = msgs["trajectory_msgs/msg/JointTrajectoryPoint"]
    duration = msgs["builtin_interfaces/msg/Duration"]
    points = []
    for k, ns in enumerate(stamp_ns(trajectory.time_from_start).tolist()):
        sec, nanosec = divmod(ns, 1_000_000_000)
        points.append(
            point(
                positions=np.array(trajectory.positions[k]),
                velocities=np.array(trajectory.velocities[k]),
                accelerations=np.array(trajectory.accelerations[k]),
                effort=np.array(trajectory.effort[k]),
                time_from_start=duration(sec=sec, nanosec=nanosec),
            )
        )
    message = msgs[JOINT_TRAJECTORY](
        header=msgs["std_msgs/msg/Header"](stamp=ros_time(store, 0), frame_id=""),
        joint_names=list(trajectory.joint_names),
        points=points,
    )
    with bag_writer(path, storage) as writer:
        connection = writer.add_connection(topic, JOINT_TRAJECTORY, typestore=store)
        writer.write(connection, 0, store.serialize_cdr(message, JOINT_TRAJECTORY))
    return path_of(path)


def read_trajectory_bag(path: str | Path, topic: str | None = None) -> JointTrajectory:
    """The first ``trajectory_msgs/JointTrajectory`` on ``topic`` (default
    :data:`TRAJECTORY_TOPIC`, or the bag's only topic of that type) of the bag ``path``."""
    source = str(path_of(path))
    store = typestore()
    with bag_reader(path) as reader:
        chosen = topic_of(reader, source, JOINT_TRAJECTORY, topic, TRAJECTORY_TOPIC)
        message = next((m for _, m in messages(reader, store, chosen, JOINT_TRAJECTORY)), None)
    if message is None or not message.points:
        raise RunTooShortError(source, f"'{chosen}' holds no trajectory point", "export a plan")
    names = tuple(message.joint_names)

    def block(name: str) -> Array:
        rows = [getattr(p, name) for p in message.points]
        if any(len(row) != len(names) for row in rows):
            raise RecordingFormatError(
                source, f"a point's {name} do not match the {len(names)} joints", "re-export it"
            )
        return np.array(rows, dtype=float).reshape(len(rows), len(names))

    times = [
        (p.time_from_start.sec * 1_000_000_000 + p.time_from_start.nanosec) / 1e9
        for p in message.points
    ]
    return JointTrajectory(
        names,
        np.array(times),
        block("positions"),
        block("velocities"),
        block("accelerations"),
        block("effort"),
    )
