"""The command line: CSV columns, summary, and one-line errors with exit status 2."""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from passive_arm import PLAN_COLUMNS, cli
from passive_arm._cli_parser import build_parser
from passive_arm.cli import main

HEADER = (
    "t,x,y,theta,xd,yd,thetad,cp_x,cp_y,gamma,xi,eta,q1,q2,q3,qd1,qd2,qd3,qdd1,qdd2,qdd3,"
    "tau1,tau2,tau3"
)


def test_plan_writes_the_csv_and_prints_a_summary(tmp_path: Path, capsys) -> None:
    out = tmp_path / "plan.csv"
    status = main(["plan", "--robot", "rrr", "--samples", "201", "--out", str(out)])
    assert status == 0
    lines = out.read_text().splitlines()
    assert lines[0] == HEADER == ",".join(PLAN_COLUMNS)
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    assert table.shape == (201, 24)
    column = {name: table[:, k] for k, name in enumerate(PLAN_COLUMNS)}
    assert column["t"][0] == 0.0 and column["t"][-1] == 10.0
    assert np.max(np.abs(column["tau3"])) < 1e-8
    assert column["x"][0] == pytest.approx(0.5) and column["y"][-1] == pytest.approx(2.0)
    # the CP is K = 2/3 m from the base along the link
    cp = np.hypot(column["cp_x"] - column["x"], column["cp_y"] - column["y"])
    assert np.allclose(cp, 2.0 / 3.0)
    printed = capsys.readouterr().out
    assert "min |gamma| = 0.02531 m/s^2 at t = 5.963 s" in printed
    assert "peak |tau| of joint1" in printed and "largest passive torque (joint3)" in printed


def test_plan_with_velocities_and_urdf(tmp_path: Path, capsys) -> None:
    urdf = Path(__file__).resolve().parents[1] / "urdf" / "ppr.urdf"
    argv = ["plan", "--urdf", str(urdf), "--start", "1", "1", "0"]
    argv += ["--start-velocity", "-0.1", "-0.1", "30", "--goal", "1", "1", "90"]
    argv += ["--xi", "-0.1", "-0.1", "--eta", "0", "0", "--duration", "10"]
    assert main(argv) == 0
    assert "ppr (PPR), T = 10 s" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan", "--robot", "abc"], "argument --robot: invalid choice: 'abc'"),
        (["plan", "--duration", "-1"], "duration T must be positive, got -1.0 s"),
        (["plan", "--duration", "nan"], "duration must be finite numbers"),
        (["plan", "--samples", "1"], "samples must be at least 2"),
        (["plan", "--xi", "0.1", "-0.1"], "both must be nonzero and of the same sign"),
        (
            ["plan", "--goal", "5", "5", "0"],
            "goal: the passive joint 'joint3' at (5, 5) m in the plane frame (arm.plane)",
        ),
        (["plan", "--goal", "1.5", "1"], "argument --goal: expected 3 arguments"),
        (["plan", "--urdf", "missing.urdf"], "URDF file 'missing.urdf' does not exist"),
        (["plan", "--out", "/nonexistent/dir/p.csv"], "folder '/nonexistent/dir' does not exist"),
        (["plan", "--goal", "1.5", "1", "0"], "the plan reaches the singularity gamma = 0"),
        (["fly"], "invalid choice: 'fly'"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(argv, message, capsys) -> None:
    with pytest.raises(SystemExit) as info:
        status = main(argv)
        raise SystemExit(status)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert message in err
    assert "Traceback" not in err


def test_console_script_runs() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "passive_arm.cli", "plan"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "rrr (RRR), T = 10 s" in result.stdout


def test_track_writes_the_csv_and_reports(tmp_path: Path, capsys) -> None:
    out = tmp_path / "track.csv"
    argv = ["track", "--t-end", "0.5", "--dt", "0.005", "--control-period", "0.01"]
    assert main([*argv, "--out", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "t,q1,q2,q3,qd1,qd2,qd3,tau1,tau2,cp_x,cp_y,cp_x_ref,cp_y_ref,gamma,xi,eta"
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    # the default case is the paper's: the arm starts at rest at (0.5, 0.9, 15 deg), off the plan
    assert table.shape == (101, 16)
    assert np.allclose(table[0, 4:7], 0.0)
    assert np.hypot(*(table[0, 9:11] - table[0, 11:13])) > 0.05
    captured = capsys.readouterr()
    assert "controller period 0.01 s" in captured.out and "|CP error| =" in captured.out
    assert "simulating: 100%" in captured.err


def test_track_starts_at_the_plans_start_when_a_plan_is_given(capsys) -> None:
    argv = ["track", "--goal", "1.5", "2", "45", "--t-end", "0.2", "--dt", "0.01"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    match = re.search(r"\|CP error\| = (\S+) m at t = 0, (\S+) m at t = 0.2 s", out)
    assert match, out
    assert float(match.group(1)) < 1e-12 and float(match.group(2)) < 1e-8


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--dt", "0"], "dt must be a positive number of seconds, got 0.0"),
        (["--control-period", "-1"], "control period must be a positive number of seconds"),
        (["--poles", "1"], "poles must lie in the open left half-plane"),
        (["--initial", "4", "0", "0"], "initial state: the passive joint 'joint3' at (4, 0) m"),
        (["--initial-xi", "0.1"], "initial gamma = xi0 - K*thetad^2 = 0.1 m/s^2"),
        (["--t-end", "-2"], "t_end must be a positive number of seconds"),
    ],
)
def test_track_bad_arguments(argv, message, capsys) -> None:
    assert main(["track", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


def test_ur5_demo(tmp_path: Path, capsys) -> None:
    assert main(["ur5", "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "ur5_rest_to_rest.csv" in names and "ur5_braking.csv" in names
    for name in ("ur5_rest_to_rest.csv", "ur5_braking.csv"):
        table = np.loadtxt(tmp_path / name, delimiter=",", skiprows=1)
        assert np.max(np.abs(table[:, PLAN_COLUMNS.index("tau3")])) < 1e-8
    assert "K = 13.56 m" in capsys.readouterr().out


def test_plan_on_a_urdf_with_locked_joints(capsys) -> None:
    from passive_arm.ur5 import ur5_urdf

    argv = ["plan", "--urdf", str(ur5_urdf()), "--actuated", "shoulder_lift_joint", "elbow_joint"]
    argv += ["--passive", "wrist_1_joint", "--lock", "shoulder_pan_joint=0.3"]
    argv += ["--start", "0.6", "0.37", "-90", "--goal", "0.46", "0.47", "-90"]
    argv += ["--xi", "-9.81", "-9.81", "--duration", "4"]
    assert main(argv) == 0
    assert "largest passive torque (wrist_1_joint)" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--passive", "nope"], "unknown passive joint 'nope'; the candidates are joint1, joint2"),
        (["--lock", "joint9"], "argument --lock: expected NAME=VALUE"),
        (["--lock", "joint9=1"], "unknown locked joint 'joint9'"),
        (["--actuated", "joint2", "joint3"], "must come after the actuated joint 'joint3'"),
        (["--gravity", "sideways"], "argument --gravity: invalid choice"),
    ],
)
def test_urdf_options_bad_arguments(argv, message, capsys) -> None:
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(["plan", *argv]))
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


def test_plan_with_optimized_compensator(capsys) -> None:
    assert main(["plan", "--optimize", "torque", "--margin", "0.05"]) == 0
    out = capsys.readouterr().out
    match = re.search(r"min \|gamma\| 0.02531 -> (\S+) m/s\^2, peak \|tau\| (\S+) -> (\S+)", out)
    assert match, out
    assert float(match.group(1)) >= 0.05 and float(match.group(3)) < float(match.group(2))


def test_plan_bad_margin(capsys) -> None:
    assert main(["plan", "--optimize", "torque", "--margin", "0"]) == 2
    assert "margin on |gamma| must be a positive number" in capsys.readouterr().err


def test_plan_with_limits_picks_the_duration(capsys) -> None:
    assert main(["plan", "--torque-limit", "100", "30", "--velocity-limit", "3"]) == 0
    out = capsys.readouterr().out
    match = re.search(r"shortest duration within the limits: T = (\S+) s", out)
    assert match and 10.0 < float(match.group(1)) < 120.0


def test_plan_with_bad_limits(capsys) -> None:
    assert main(["plan", "--torque-limit", "100", "-1"]) == 2
    assert "limits must be positive numbers" in capsys.readouterr().err


def test_plan_keep_path_retimes(capsys) -> None:
    argv = ["plan", "--torque-limit", "100", "30", "--velocity-limit", "3", "--keep-path"]
    assert main(argv) == 0
    match = re.search(r"T = (\S+) s", capsys.readouterr().out)
    # the paper's 10 s plan breaks the 100 N m limit, so the re-timed one is slower
    assert match and float(match.group(1)) > 10.0


def _walk_options(parser: argparse.ArgumentParser, name: str) -> list[tuple[str, argparse.Action]]:
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for command, sub in action.choices.items():
                found += _walk_options(sub, command)
        elif action.option_strings:
            found.append((name, action))
    return found


def test_every_option_of_every_command_has_a_help_text() -> None:
    options = _walk_options(build_parser(), "passive-arm")
    assert len(options) > 40
    assert [(c, a.option_strings) for c, a in options if not a.help] == []


def test_each_command_is_listed_with_a_help_text(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for command in ("plan", "track", "robustness", "ur5", "demo"):
        assert re.search(rf"^    {command} +\w", out, re.MULTILINE), command


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan", "--keep-path"], "--keep-path re-times a plan only with --torque-limit"),
        (["plan", "--margin", "0.1"], "--margin is used only by --optimize torque"),
        (["plan", "--velocity-limit", "3", "--duration", "5"], "--duration is not used when"),
        (["plan", "--samples", "11"], "--samples sets the samples of --out or --html only"),
        (["track", "--dt", "20", "--t-end", "1"], "dt must be at most the run's t_end = 1 s"),
        (["track", "--dt", "0.3", "--t-end", "1"], "which would otherwise end at 0.9 s"),
        (["track", "--control-period", "1.5e-3"], "a whole multiple of dt = 0.001 s"),
    ],
)
def test_options_that_would_be_ignored_or_rounded_are_refused(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "argv", [["plan", "--dur", "1"], ["track", "--init", "0.5", "0.9", "15"], ["pl"]]
)
def test_options_and_commands_are_never_abbreviated(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert ("unrecognized arguments: " in err or "invalid choice: 'pl'" in err) and err.count(
        "\n"
    ) == 1


def test_negative_numbers_in_e_notation_are_values(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--xi", "-1e-1", "-1E-1", "--eta", "-0e0", "0"]) == 0
    assert "min |gamma| = 0.02531 m/s^2" in capsys.readouterr().out


def test_a_diverging_run_exits_1_with_a_hint(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["track", "--poles", "-2000", "--t-end", "0.05"]) == 1
    err = capsys.readouterr().err
    assert "the run diverged at t = " in err and "smaller --dt" in err


def test_ctrl_c_exits_130_with_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def interrupted(*_args: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_run_plan", interrupted)
    assert main(["plan"]) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "interrupted" in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["sweep", "robustness", "--plot", "{tmp}/curves.csv"],
            "cannot write a figure to '{tmp}/curves.csv': matplotlib writes no '.csv' files; end "
            "the name with one of ",
        ),
        (["sweep", "workspace", "--plot", "{tmp}/map.html"], "matplotlib writes no '.html' files"),
        (["sweep", "workspace", "--plot", "/nonexistent/dir/map.png"], "folder '/nonexistent/dir'"),
        (
            ["sweep", "robustness", "--plot", "{tmp}/x.png", "--out", "{tmp}/x.png"],
            "--out and --plot name the same file; give two names",
        ),
        (["sweep", "robustness", "--out", "/nonexistent/dir/x.csv"], "does not exist"),
        (
            ["sweep", "workspace", "--out", "-"],
            "cannot write '-': a sweep prints its summary on standard output; give the table a "
            "file name",
        ),
        (
            ["track", "--out", "/nonexistent/dir/run.csv"],
            "folder '/nonexistent/dir' does not exist",
        ),
        (["track", "--html", "/nonexistent/dir/run.html"], "folder '/nonexistent/dir' does not"),
        (["plan", "--html", "/nonexistent/dir/plan.html"], "folder '/nonexistent/dir' does not"),
    ],
)
def test_bad_output_paths_fail_before_any_work(
    argv, message, tmp_path, capsys, monkeypatch
) -> None:
    def no_work(*args: object, **kwargs: object) -> None:
        raise AssertionError("work started before the output paths were checked")

    monkeypatch.setattr("passive_arm.cli.load_arm", no_work)
    monkeypatch.setattr("passive_arm._cli_sweep.load_arm", no_work)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    if argv[0] == "sweep" and "--out" not in argv:
        argv += ["--out", str(tmp_path / "x.csv")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message.replace("{tmp}", str(tmp_path)) in err, err
    assert "matplotlib writes no" not in err or all(f in err for f in (".pdf", ".png", ".svg"))
    assert not any(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize(
    "argv", [["plan", "--out", "-", "--samples", "100000"], ["track", "--out", "-"]]
)
def test_a_reader_that_stops_early_ends_the_command_quietly(argv: list[str]) -> None:
    """``passive-arm plan --out - | head -1``: the CSV is far larger than the pipe's buffer, so
    the command writes into a closed pipe; it stops with status 141 (128 + SIGPIPE) and says
    nothing, instead of a BrokenPipeError traceback."""
    command = [sys.executable, "-m", "passive_arm.cli", *argv]
    with subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    ) as child:
        assert child.stdout is not None and child.stderr is not None
        first = child.stdout.readline()
        child.stdout.close()
        err = child.stderr.read()
        status = child.wait(timeout=60)
    assert first.startswith("t,")
    assert status == cli.EXIT_BROKEN_PIPE == 141, err
    assert "Traceback" not in err and "BrokenPipeError" not in err and "Exception" not in err
