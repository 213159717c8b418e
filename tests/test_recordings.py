"""Recorded runs and joint trajectories: every format written is read back to 1e-12, every bad
file gets its own error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from passive_arm import REST_TO_REST, Arm, track
from passive_arm.exceptions import (
    MissingJointError,
    NonFiniteRecordingError,
    NonMonotonicTimeError,
    OutputPathError,
    RecordingColumnsError,
    RecordingFormatError,
    RunTooShortError,
)
from passive_arm.recordings import (
    from_tracking,
    plan_trajectory,
    read_run,
    read_trajectory_bag,
    recorded_run,
    trajectory_yaml,
    write_run,
    write_trajectory_bag,
    write_trajectory_yaml,
)
from passive_arm.recordings.rosbag import JOINT_STATE, bag_writer, ros_time, stamp_ns, typestore
from passive_arm.recordings.run import uniformly_sampled

FIELDS = ("t", "q", "qd", "tau", "cp", "cp_reference")


@pytest.fixture(scope="module")
def tracked(rrr: Arm):
    plan = REST_TO_REST.plan(rrr)
    return from_tracking(track(plan, control_period=1e-3, t_end=0.06), rrr)


def _same(a, b, fields=FIELDS) -> float:
    return max(float(np.max(np.abs(getattr(a, f) - getattr(b, f)))) for f in fields)


@pytest.mark.parametrize("name", ["run.csv", "run.mcap", "bag_mcap", "bag_sqlite3"])
def test_a_tracking_run_round_trips(name: str, tracked, rrr: Arm, tmp_path: Path) -> None:
    storage = "sqlite3" if "sqlite3" in name else "mcap"
    write_run(tracked, tmp_path / name, storage=storage)
    back = read_run(tmp_path / name, rrr)
    assert back.joint_names == rrr.joint_names
    assert _same(back, tracked) <= 1e-12


def test_the_toolkits_tracking_csv_is_a_run(rrr: Arm, tmp_path: Path) -> None:
    result = track(REST_TO_REST.plan(rrr), control_period=1e-3, t_end=0.02)
    result.write_csv(tmp_path / "tracking.csv")
    back = read_run(tmp_path / "tracking.csv", rrr)
    assert np.array_equal(back.q, result.q) and np.array_equal(back.tau, result.tau)
    assert np.array_equal(back.cp, result.cp) and np.array_equal(back.qd, result.qd)


def test_the_plain_layout_without_velocities(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    path.write_text("t, q1, q2, q3, tau1, tau2\n0,1,2,3,4,5\n0.001,1.5,2,3,4,5e-1\n")
    run = read_run(path)
    assert run.qd is None and run.joint_names == ("q1", "q2", "q3")
    assert run.q[1].tolist() == [1.5, 2.0, 3.0] and run.tau[1].tolist() == [4.0, 0.5]


def _joint_state_bag(path: Path, names: list[str], rows: np.ndarray) -> None:
    """A bag like a whole robot's /joint_states: ``names`` in their order, positions ``rows``."""
    store = typestore()
    msgs = store.types
    with bag_writer(path) as writer:
        connection = writer.add_connection("/joint_states", JOINT_STATE, typestore=store)
        for k, ns in enumerate(stamp_ns(np.arange(len(rows)) * 1e-3, 10**18).tolist()):
            message = msgs[JOINT_STATE](
                header=msgs["std_msgs/msg/Header"](stamp=ros_time(store, ns), frame_id=""),
                name=names,
                position=rows[k],
                velocity=np.zeros(0),
                effort=10.0 * rows[k],
            )
            writer.write(connection, ns, store.serialize_cdr(message, JOINT_STATE))


def test_a_robots_joint_states_are_matched_by_name(rrr: Arm, tmp_path: Path) -> None:
    names = ["gripper", "joint3", "joint1", "elbow_roll", "joint2"]
    rows = np.arange(20.0).reshape(4, 5)
    _joint_state_bag(tmp_path / "robot.mcap", names, rows)
    run = read_run(tmp_path / "robot.mcap", rrr)
    assert run.q.tolist() == rows[:, [2, 4, 1]].tolist()
    assert run.tau.tolist() == (10.0 * rows[:, [2, 4]]).tolist()
    assert run.qd is None and run.t.tolist() == [0.0, 0.001, 0.002, 0.003]


def test_a_bag_without_a_joint_names_what_it_has(rrr: Arm, tmp_path: Path) -> None:
    _joint_state_bag(tmp_path / "other.mcap", ["shoulder", "joint2", "joint3"], np.ones((3, 3)))
    with pytest.raises(MissingJointError) as caught:
        read_run(tmp_path / "other.mcap", rrr)
    assert str(caught.value) == (
        f"'{tmp_path / 'other.mcap'}': no joint named 'joint1' (the recording's joints: "
        "'shoulder', 'joint2', 'joint3'); record the arm's joints under their URDF names, or "
        "load the URDF whose names the recording uses"
    )


def test_a_bag_needs_the_arm_and_the_topic(rrr: Arm, tmp_path: Path) -> None:
    _joint_state_bag(tmp_path / "a.mcap", list(rrr.joint_names), np.ones((3, 3)))
    with pytest.raises(RecordingFormatError, match="give the arm whose URDF names them"):
        read_run(tmp_path / "a.mcap")
    with pytest.raises(RecordingFormatError, match=r"no sensor_msgs/msg/JointState topic '/x'"):
        read_run(tmp_path / "a.mcap", rrr, topic="/x")
    with pytest.raises(RecordingFormatError, match="is not a ROS 2 bag"):
        (tmp_path / "b.mcap").write_text("not a bag")
        read_run(tmp_path / "b.mcap", rrr)


@pytest.mark.parametrize(
    ("text", "error", "message"),
    [
        ("t,q1,q2,tau1,tau2\n0,1,2,3,4\n", RecordingColumnsError, "the header has no column q3"),
        ("t,q1,q2,q3,tau1,tau2\n0,1,2,3,4,5\n", RunTooShortError, "it has 1 sample, but a run"),
        ("t,q1,q2,q3,tau1,tau2\n", RunTooShortError, "it has a header and no samples"),
        ("t,q1,q2,q3,tau1,tau2\n0,1,2,3,4,5\n1,1,x,3,4,5\n", RecordingFormatError,
         "line 3 is not 6 numbers: '1,1,x,3,4,5'"),
        ("t,q1,q2,q3,tau1,tau2\n0,1,2,3,4,5\n1,1,2,nan,4,5\n", NonFiniteRecordingError,
         r"q3 is not a finite number at sample 1 \(t = 1.0 s\)"),
        ("t,q1,q2,q3,tau1,tau2\n0,1,2,3,4,5\n0,1,2,3,4,5\n", NonMonotonicTimeError,
         "time does not increase at sample 1: t = 0.0 s then 0.0 s"),
        ("t,q1,q2,q3,qd1,tau1,tau2\n0,1,2,3,4,5,6\n1,1,2,3,4,5,6\n", RecordingColumnsError,
         "no column qd2, qd3"),
    ],
)  # fmt: skip
def test_a_bad_csv_gets_its_error(text: str, error: type, message: str, tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(error, match=message):
        read_run(path)


def test_arrays_are_checked_and_read_only() -> None:
    t = np.arange(4) * 0.1
    with pytest.raises(
        NonFiniteRecordingError, match="cp_y_ref is not a finite number at sample 2"
    ):
        bad = np.zeros((4, 2))
        bad[2, 1] = np.inf
        recorded_run(t, np.zeros((4, 3)), np.zeros((4, 2)), cp_reference=bad)
    run = recorded_run(t, np.zeros((4, 3)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="read-only"):
        run.q[0, 0] = 1.0


def test_uneven_sampling_is_resampled_on_the_mean_period() -> None:
    t = np.array([0.0, 0.0011, 0.0019, 0.003, 0.004])
    q = np.column_stack([2.0 * t, -t, t + 1.0])
    run = uniformly_sampled(recorded_run(t, q, np.column_stack([t, t])))
    assert np.allclose(np.diff(run.t), 0.001, atol=1e-15)
    assert np.allclose(run.q, np.column_stack([2.0 * run.t, -run.t, run.t + 1.0]), atol=1e-15)


def test_a_plan_as_a_follow_joint_trajectory_goal(rrr: Arm, tmp_path: Path) -> None:
    plan = REST_TO_REST.plan(rrr)
    trajectory = plan_trajectory(plan, rate=3.0)
    assert trajectory.time_from_start[-1] == plan.duration and len(trajectory.time_from_start) == 31
    write_trajectory_yaml(trajectory, tmp_path / "plan.yaml")
    goal = yaml.safe_load((tmp_path / "plan.yaml").read_text())["trajectory"]
    assert goal["joint_names"] == list(rrr.joint_names)
    points = goal["points"]
    for field in ("positions", "velocities", "accelerations", "effort"):
        values = np.array([p[field] for p in points])
        assert np.max(np.abs(values - getattr(trajectory, field))) <= 1e-12
    assert all(p["effort"][2] == 0.0 for p in points)
    times = [p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] / 1e9 for p in points]
    assert np.max(np.abs(np.array(times) - trajectory.time_from_start)) <= 1e-12
    sample = plan.sample(trajectory.time_from_start)
    assert np.max(np.abs(trajectory.positions - sample.joints.q)) == 0.0
    assert np.max(np.abs(trajectory.effort[:, :2] - sample.tau[:, :2])) == 0.0


def test_tiny_numbers_stay_numbers_in_yaml(rrr: Arm) -> None:
    trajectory = plan_trajectory(REST_TO_REST.plan(rrr), rate=1.0)
    trajectory.velocities[0, 0] = 1e-05  # PyYAML (YAML 1.1) reads '1e-05' as a string
    goal = yaml.safe_load(trajectory_yaml(trajectory))["trajectory"]
    assert goal["points"][0]["velocities"][0] == 1e-05


def test_a_plan_in_a_bag_round_trips(rrr: Arm, tmp_path: Path) -> None:
    trajectory = plan_trajectory(REST_TO_REST.plan(rrr), rate=5.0)
    write_trajectory_bag(trajectory, tmp_path / "plan.mcap")
    back = read_trajectory_bag(tmp_path / "plan.mcap")
    assert back.joint_names == trajectory.joint_names
    for field in ("time_from_start", "positions", "velocities", "accelerations", "effort"):
        assert np.max(np.abs(getattr(back, field) - getattr(trajectory, field))) <= 1e-12


def test_a_rosbag2_folder_is_never_overwritten(tracked, tmp_path: Path) -> None:
    write_run(tracked, tmp_path / "bag")
    with pytest.raises(OutputPathError, match="a rosbag2 folder is never overwritten; remove it"):
        write_run(tracked, tmp_path / "bag")
    assert sorted(p.name for p in (tmp_path / "bag").iterdir()) == ["bag.mcap", "metadata.yaml"]
