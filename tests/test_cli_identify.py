"""``passive-arm excite`` and ``identify``, and the ROS 2 outputs of ``plan`` and ``track``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from passive_arm import Arm, load_arm
from passive_arm.cli import main
from passive_arm.recordings import read_run, read_run_csv, read_trajectory_bag


@pytest.mark.filterwarnings("ignore::passive_arm.exceptions.URDFDynamicsWarning")
def test_excite_record_identify_and_plan_on_the_identified_urdf(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    excite, run, urdf = tmp_path / "excite.csv", tmp_path / "run.csv", tmp_path / "id.urdf"
    argv = ["excite", "--duration", "4", "--candidates", "1", "--harmonics", "3", "--out",
            str(excite), "--record", str(run), "--plant-mass-scale", "1.2"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "condition number" in out and "a sine sweep within the same limits" in out
    header = excite.read_text().splitlines()[0]
    assert header == "t,q1,q2,qd1,qd2,qdd1,qdd2,q3_nominal,tau1,tau2"
    assert read_run_csv(run).qd is None  # a log of positions and torques
    assert main(["identify", str(run), "--robot", "rrr", "--out", str(urdf)]) == 0
    out = capsys.readouterr().out
    assert "condition number" in out and f"wrote the identified arm to {urdf}" in out
    assert "K " in out and "not determined" in out
    arm = load_arm(urdf)
    assert abs(arm.K / load_arm("rrr").K - 1.0) < 0.01  # the plant's K is the URDF's
    assert main(["plan", "--urdf", str(urdf), "--out", str(tmp_path / "plan.yaml")]) == 0


def test_plan_out_yaml_and_mcap_are_joint_trajectories(
    rrr: Arm, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plan", "--out", str(tmp_path / "plan.yaml"), "--rate", "2"]) == 0
    goal = yaml.safe_load((tmp_path / "plan.yaml").read_text())["trajectory"]
    assert goal["joint_names"] == list(rrr.joint_names) and len(goal["points"]) == 21
    assert main(["plan", "--out", str(tmp_path / "plan.mcap")]) == 0
    trajectory = read_trajectory_bag(tmp_path / "plan.mcap")
    assert trajectory.time_from_start[-1] == 10.0 and len(trajectory.time_from_start) == 201
    assert "wrote a JointTrajectory of 201 points" in capsys.readouterr().out


def test_track_out_mcap_is_a_run_at_the_control_rate(rrr: Arm, tmp_path: Path) -> None:
    argv = [
        "track",
        "--control-period",
        "0.002",
        "--t-end",
        "0.1",
        "--out",
        str(tmp_path / "r.mcap"),
    ]
    assert main(argv) == 0
    run = read_run(tmp_path / "r.mcap", rrr)
    assert run.samples == 51 and np.allclose(np.diff(run.t), 0.002, atol=1e-12)
    assert run.cp is not None and run.cp_reference is not None and run.qd is not None


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan", "--out", "plan.csv", "--rate", "5"], "--rate sets the points of a .yaml"),
        (["identify", "missing.csv"], "'missing.csv': cannot be read"),
        (["identify", "run.txt"], "files named '*.txt' are not runs passive-arm reads"),
        (["identify", "run.csv", "--out", "arm.xml"], "the identified arm is a URDF; end it with"),
        (["track", "--t-end", "0.01", "--out", "run.db3"], "a run is written as CSV or as a ROS"),
        (["plan", "--out", "plan.db3"], "a JointTrajectory is written as YAML or MCAP"),
    ],
)  # fmt: skip
def test_bad_arguments_get_one_line(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    (tmp_path / "run.txt").write_text("t\n")
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
