"""Recorded runs as ROS 2 bags: ``sensor_msgs/JointState`` in rosbag2 (MCAP or SQLite storage).

Read and written with ``rosbags`` (pure Python, no ROS installation). A run is the
``/joint_states`` topic: per sample the joints' names, positions, velocities (where known) and
efforts (the two actuated torques; 0 for the passive joint, which has no motor). The joints are
matched by the URDF's names, so a bag of a whole robot's ``joint_states`` (more joints, in any
order) serves. A tracking run adds its CP and CP reference as ``geometry_msgs/PointStamped`` on
:data:`CP_TOPIC` and :data:`CP_REFERENCE_TOPIC` (plane coordinates, z = 0).

Times are the messages' header stamps relative to the first one (a bag whose stamps are all
equal, i.e. unset, falls back on the bag's own receive times); ROS time has a resolution of 1 ns.
A path ending in ``.mcap`` is one self-contained MCAP file (``ros2 bag play run.mcap``); any other
path is a rosbag2 folder (``metadata.yaml`` and the storage file).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Literal

import numpy as np

from passive_arm.exceptions import (
    MissingJointError,
    OutputPathError,
    RecordingError,
    RecordingFormatError,
    RunTooShortError,
)
from passive_arm.export import atomic_write, check_output_path, path_of
from passive_arm.recordings.run import RecordedRun, recorded_run

JOINT_STATES_TOPIC = "/joint_states"
CP_TOPIC = "/passive_arm/cp"
CP_REFERENCE_TOPIC = "/passive_arm/cp_reference"
JOINT_STATE = "sensor_msgs/msg/JointState"
POINT_STAMPED = "geometry_msgs/msg/PointStamped"
Storage = Literal["mcap", "sqlite3"]
STORAGES: tuple[str, ...] = ("mcap", "sqlite3")


def typestore() -> Any:
    """rosbags' store of the ROS 2 Humble message types (those used here are the same in every
    ROS 2 distribution since)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def stamp_ns(t: np.ndarray, start_ns: int = 0) -> np.ndarray:
    """Times [s] as integer nanoseconds after ``start_ns`` (ROS time's resolution)."""
    return start_ns + np.rint(np.asarray(t, dtype=float) * 1e9).astype(np.int64)


def ros_time(store: Any, ns: int) -> Any:
    """A ``builtin_interfaces/Time`` of ``ns`` nanoseconds."""
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return store.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)


def write_run_bag(
    run: RecordedRun, path: str | Path, storage: Storage = "mcap", start_ns: int = 0
) -> Path:
    """Write ``run`` as a ROS 2 bag at ``path``: one ``sensor_msgs/JointState`` per sample on
    :data:`JOINT_STATES_TOPIC`, stamped ``start_ns`` [ns] + t, and the CP topics where the run
    has them. ``.mcap``: one MCAP file (replaced atomically); otherwise a new rosbag2 folder with
    ``storage`` "mcap" or "sqlite3"."""
    store = typestore()
    msgs = store.types
    header, stamps = msgs["std_msgs/msg/Header"], stamp_ns(run.t - run.t[0] + 0.0, start_ns)
    names = list(run.joint_names)
    velocity = np.zeros((run.samples, 0)) if run.qd is None else run.qd
    effort = np.column_stack([run.tau, np.zeros(run.samples)])
    points = [(CP_TOPIC, run.cp), (CP_REFERENCE_TOPIC, run.cp_reference)]

    def fill(writer: Any) -> None:
        joints = writer.add_connection(JOINT_STATES_TOPIC, JOINT_STATE, typestore=store)
        for k, ns in enumerate(stamps.tolist()):
            message = msgs[JOINT_STATE](
                header=header(stamp=ros_time(store, ns), frame_id=""),
                name=names,
                position=np.array(run.q[k]),
                velocity=np.array(velocity[k]),
                effort=effort[k],
            )
            writer.write(joints, ns, store.serialize_cdr(message, JOINT_STATE))
        for topic, values in points:
            if values is not None:
                _write_points(writer, store, topic, stamps, values)

    with bag_writer(path, storage) as writer:
        fill(writer)
    return Path(path)


def _write_points(writer: Any, store: Any, topic: str, stamps: np.ndarray, xy: np.ndarray) -> None:
    msgs = store.types
    connection = writer.add_connection(topic, POINT_STAMPED, typestore=store)
    for k, ns in enumerate(stamps.tolist()):
        message = msgs[POINT_STAMPED](
            header=msgs["std_msgs/msg/Header"](stamp=ros_time(store, ns), frame_id="plane"),
            point=msgs["geometry_msgs/msg/Point"](x=float(xy[k, 0]), y=float(xy[k, 1]), z=0.0),
        )
        writer.write(connection, ns, store.serialize_cdr(message, POINT_STAMPED))


@contextmanager
def bag_writer(path: str | Path, storage: Storage = "mcap") -> Iterator[Any]:
    """An open rosbags ``Writer`` whose bag ends up at ``path`` only if the block succeeds: an
    MCAP file for a ``.mcap`` path (an existing file is replaced), else a new rosbag2 folder."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    target = path_of(path)
    if storage not in STORAGES:
        raise RecordingFormatError(
            str(target), f"unknown storage '{storage}'", f"choose {' or '.join(STORAGES)}"
        )
    if target.suffix == ".mcap":
        with atomic_write(target, binary=True) as handle, tempfile.TemporaryDirectory() as folder:
            bag = Path(folder) / "bag"
            with Writer(bag, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
                yield writer
            with open(bag / "bag.mcap", "rb") as source:
                shutil.copyfileobj(source, handle)
        return
    if target.exists():
        raise OutputPathError(target, "a rosbag2 folder is never overwritten", "remove it first")
    check_output_path(target)
    stage = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.")) / target.name
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    try:
        with Writer(stage, version=8, storage_plugin=plugin) as writer:
            yield writer
        os.replace(stage, target)
    finally:
        shutil.rmtree(stage.parent, ignore_errors=True)


@contextmanager
def bag_reader(path: str | Path) -> Iterator[Any]:
    """An open rosbags ``Reader`` of a rosbag2 folder, an ``.mcap`` or a ``.db3`` file; a path
    that is none of them gets :class:`~passive_arm.exceptions.RecordingFormatError`."""
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError

    source = path_of(path)
    if not source.exists():
        raise RecordingFormatError(str(source), "no such file or folder", "check the path")
    try:
        reader = Reader(source)
        reader.open()
    except (ReaderError, FileNotFoundError, OSError) as error:
        raise RecordingFormatError(
            str(source),
            f"is not a ROS 2 bag rosbags can read ({error})",
            "give a rosbag2 folder, an .mcap or a .db3 file",
        ) from None
    try:
        yield reader
    finally:
        reader.close()


def messages(reader: Any, store: Any, topic: str, msgtype: str) -> Iterator[tuple[int, Any]]:
    """(receive time [ns], message) of every message on ``topic``, in bag order."""
    connections = [c for c in reader.connections if c.topic == topic and c.msgtype == msgtype]
    for connection, ns, raw in reader.messages(connections=connections):
        yield ns, store.deserialize_cdr(raw, connection.msgtype)


def topic_of(reader: Any, source: str, msgtype: str, topic: str | None, default: str) -> str:
    """The topic to read: ``topic`` if given, else ``default`` or the one topic of ``msgtype``."""
    topics = sorted({c.topic for c in reader.connections if c.msgtype == msgtype})
    if topic is not None and topic in topics:
        return topic
    if topic is None and default in topics:
        return default
    if topic is None and len(topics) == 1:
        return str(topics[0])
    listed = ", ".join(topics) or "none"
    wanted = f"no {msgtype} topic '{topic}'" if topic else f"{len(topics)} {msgtype} topics"
    raise RecordingFormatError(
        source, f"{wanted} (topics of that type: {listed})", "name the topic to read"
    )


def read_run_bag(
    path: str | Path, joint_names: tuple[str, str, str], topic: str | None = None
) -> RecordedRun:
    """The run in the ROS 2 bag ``path``: the ``sensor_msgs/JointState`` messages of ``topic``
    (default :data:`JOINT_STATES_TOPIC`, or the bag's only JointState topic), the joints
    ``joint_names`` picked by name; the CP topics where the bag has them, sample for sample.

    Raises :class:`~passive_arm.exceptions.MissingJointError` when a message lacks one of the
    joints, :class:`~passive_arm.exceptions.RecordingError` when messages lack positions or the
    actuated joints' efforts, and the errors of :func:`~passive_arm.recordings.run.recorded_run`.
    """
    source = str(path_of(path))
    store = typestore()
    with bag_reader(path) as reader:
        chosen = topic_of(reader, source, JOINT_STATE, topic, JOINT_STATES_TOPIC)
        received, stamped, q, qd, tau = [], [], [], [], []
        for ns, message in messages(reader, store, chosen, JOINT_STATE):
            index = _indices(source, list(message.name), joint_names)
            position, velocity, effort = message.position, message.velocity, message.effort
            if len(position) != len(message.name) or len(effort) != len(message.name):
                raise RecordingError(
                    source,
                    f"a JointState at {ns} ns has {len(position)} positions and {len(effort)} "
                    f"efforts for {len(message.name)} names",
                    "record the joints' positions and efforts (the actuated torques)",
                )
            received.append(ns)
            stamped.append(message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec)
            q.append(position[index])
            tau.append(effort[index[:2]])
            qd.append(velocity[index] if len(velocity) == len(message.name) else None)
        points = {
            key: _points(reader, store, t)
            for key, t in (("cp", CP_TOPIC), ("cp_reference", CP_REFERENCE_TOPIC))
        }
    if len(received) < 2:
        raise RunTooShortError(
            source, f"'{chosen}' has {len(received)} messages", "a run needs two"
        )
    stamps = np.array(stamped if len(set(stamped)) > 1 else received, dtype=np.int64)
    times = (stamps - stamps[0]) / 1e9
    velocities = None if any(v is None for v in qd) else np.array(qd)
    cp = {key: _matched(values, stamps) for key, values in points.items()}
    return recorded_run(
        times, np.array(q), np.array(tau), joint_names, velocities, source=source, **cp
    )


def _indices(source: str, names: list[str], wanted: tuple[str, str, str]) -> list[int]:
    missing = [name for name in wanted if name not in names]
    if missing:
        raise MissingJointError(source, missing, names)
    return [names.index(name) for name in wanted]


def _points(reader: Any, store: Any, topic: str) -> dict[int, tuple[float, float]]:
    """The points of ``topic`` by header stamp [ns] (empty when the bag has no such topic)."""
    if not any(c.topic == topic and c.msgtype == POINT_STAMPED for c in reader.connections):
        return {}
    out = {}
    for _, message in messages(reader, store, topic, POINT_STAMPED):
        stamp = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
        out[stamp] = (message.point.x, message.point.y)
    return out


def _matched(points: dict[int, tuple[float, float]], stamps: np.ndarray) -> np.ndarray | None:
    """The points at the joint samples' stamps, or None unless there is one for each."""
    if not points or any(int(ns) not in points for ns in stamps):
        return None
    return np.array([points[int(ns)] for ns in stamps])
