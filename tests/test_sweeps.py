"""Sweeps: the same table in-process, on a local cluster and on a separately started Dask
scheduler and worker; a row is the single run it stands for; bad input is refused clearly and a
failing case is a row, not a failed sweep."""

from __future__ import annotations

import dataclasses
import math
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from passive_arm import REST_TO_REST, InvalidCountError, load_arm, make_plant, plan_motion, track
from passive_arm.cli import main
from passive_arm.exceptions import (
    InvalidPairError,
    InvalidSweepError,
    MissingExtraError,
    SchedulerUnreachableError,
    UnknownControllerError,
)
from passive_arm.sweeps import (
    RobustnessCase,
    SweepTable,
    robustness_cases,
    run_robustness_sweep,
    run_workspace_sweep,
    summarize_robustness,
    workspace_grid,
)
from passive_arm.tasks import preset_task
from passive_arm.trajectory import Plan

SRC = Path(__file__).resolve().parents[1] / "src"
CHUNK = 3


@pytest.fixture(scope="module")
def plan() -> Plan:
    """The Panda's demo task in 1 s: short runs (1000 steps), far from the singularity."""
    arm = load_arm("panda")
    return dataclasses.replace(preset_task(arm), duration=1.0).plan(arm)


@pytest.fixture(scope="module")
def cases() -> tuple[RobustnessCase, ...]:
    return robustness_cases(6, seed=3, mass_spread=0.05, K_spread=0.02, initial_error=0.01)


@pytest.fixture(scope="module")
def in_process(plan: Plan, cases: tuple[RobustnessCase, ...]) -> SweepTable:
    return run_robustness_sweep(plan, cases, chunk_size=CHUNK)


def _same(a: SweepTable, b: SweepTable) -> bool:
    """Equal rows, NaN equal to NaN."""
    return repr(a.rows) == repr(b.rows)


def test_rows_are_sorted_and_carry_the_cases(in_process, cases) -> None:
    assert [row.case.index for row in in_process.rows] == list(range(len(cases)))
    for row, case in zip(in_process.rows, cases, strict=True):
        assert row.case == case
        assert math.hypot(case.offset_x, case.offset_y) == pytest.approx(0.01)
    assert in_process.columns[:18] == (
        "index", "run", "mass_scale", "K_scale", "passive_damping", "offset_x", "offset_y",
        "controller", "seed", "final_error", "max_error", "first_event", "first_event_time",
        "stopped", "outcome", "peak_tau1", "peak_tau2", "peak_speed",
    )  # fmt: skip
    assert in_process.column("passive_damping").tolist() == [c.passive_damping for c in cases]


def test_a_row_is_the_single_track_run(plan, cases, in_process) -> None:
    for k in (0, 3):
        case, row = cases[k], in_process.rows[k]
        initial = dataclasses.replace(
            plan.start, x=plan.start.x + case.offset_x, y=plan.start.y + case.offset_y
        )
        plant = make_plant(
            plan.arm, mass_scale=case.mass_scale, K_scale=case.K_scale,
            passive_damping=case.passive_damping, seed=case.seed,
        )  # fmt: skip
        single = track(plan, initial, controller="flat", control_period=1e-3, plant=plant)
        first = single.events[0]
        assert (row.first_event, row.first_event_time) == (first.kind, first.time)
        assert row.first_event == "end_of_plan" and not row.stopped and row.outcome == "tracked"
        assert row.final_error == pytest.approx(single.error_at(plan.duration), abs=1e-9)
        largest = float(np.linalg.norm(single.cp_error, axis=1).max())
        assert row.max_error == pytest.approx(largest, abs=1e-9)
        assert row.peak_tau1 == pytest.approx(float(np.abs(single.tau[:, 0]).max()), rel=1e-9)


def test_noisy_rows_run_one_by_one_with_their_seed(plan, cases) -> None:
    noise = (1e-5, 1e-4)
    table = run_robustness_sweep(plan, cases[:1], noise=noise)
    case = cases[0]
    initial = dataclasses.replace(
        plan.start, x=plan.start.x + case.offset_x, y=plan.start.y + case.offset_y
    )
    plant = make_plant(
        plan.arm, mass_scale=case.mass_scale, K_scale=case.K_scale,
        passive_damping=case.passive_damping, noise=noise, seed=case.seed,
    )  # fmt: skip
    single = track(plan, initial, control_period=1e-3, plant=plant)
    assert table.rows[0].final_error == pytest.approx(single.error_at(1.0), abs=1e-12)


def test_local_cluster_gives_the_same_table(plan, cases, in_process) -> None:
    seen: list[int] = []
    table = run_robustness_sweep(
        plan, cases, chunk_size=CHUNK, workers=2, progress=lambda done, total: seen.append(done)
    )
    assert _same(table, in_process)
    assert sorted(seen) == [3, 6]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@pytest.fixture
def scheduler() -> Iterator[str]:
    """A real ``dask scheduler`` and one ``dask worker`` on 127.0.0.1, as a user starts them."""
    dask = str(Path(sys.executable).parent / "dask")
    address = f"tcp://127.0.0.1:{_free_port()}"
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env}
    port = address.rsplit(":", 1)[1]
    started = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"], **quiet
        )
    ]
    try:
        started.append(
            subprocess.Popen(
                [dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
                **quiet,
            )
        )
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(1, timeout=60)
        yield address
    finally:
        for process in reversed(started):  # the worker first, while its scheduler still answers
            process.terminate()
            process.wait(timeout=30)


def test_running_scheduler_gives_the_same_table(plan, cases, in_process, scheduler) -> None:
    table = run_robustness_sweep(plan, cases, chunk_size=CHUNK, scheduler=scheduler)
    assert _same(table, in_process)


def test_unreachable_scheduler_is_a_clear_error_within_the_timeout(plan, cases) -> None:
    address = f"tcp://127.0.0.1:{_free_port()}"
    begin = time.monotonic()
    with pytest.raises(SchedulerUnreachableError) as info:
        run_robustness_sweep(plan, cases[:1], scheduler=address, timeout=0.5)
    assert time.monotonic() - begin < 10.0
    assert str(info.value).startswith(f"no Dask scheduler answered at '{address}' within 0.5 s")


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"runs": 0}, "the number of runs must be a whole number >= 1, got 0"),
        ({"runs": -3}, "the number of runs must be a whole number >= 1, got -3"),
        ({"runs": 2, "mass_spread": 1.5}, "the mass spread must be in [0, 1) (a relative"),
        ({"runs": 2, "K_spread": -0.1}, "the K spread must be in [0, 1) (a relative half-width)"),
        ({"runs": 2, "damping_max": -1.0}, "damping_max must be a finite number >= 0, got -1"),
        ({"runs": 2, "initial_error": math.nan}, "the initial error must be a finite number >="),
    ],
)
def test_bad_sweep_settings_are_refused(options, message) -> None:
    with pytest.raises((InvalidSweepError, InvalidCountError)) as info:
        robustness_cases(**options)
    assert str(info.value).startswith(message)


def test_bad_places_to_run_are_refused(plan, cases) -> None:
    with pytest.raises(UnknownControllerError):
        robustness_cases(2, controllers=("pid",))
    with pytest.raises(InvalidSweepError, match="the chunk size must be a positive whole number"):
        run_robustness_sweep(plan, cases, chunk_size=0)
    with pytest.raises(InvalidSweepError, match="the number of workers must be a positive"):
        run_robustness_sweep(plan, cases, workers=0)
    with pytest.raises(InvalidSweepError, match="one of client, workers or scheduler"):
        run_robustness_sweep(plan, cases, workers=1, scheduler="tcp://127.0.0.1:1")


def test_failing_cases_are_rows(plan, cases) -> None:
    bad_plant = dataclasses.replace(cases[1], mass_scale=-1.0)
    out_of_reach = dataclasses.replace(cases[2], offset_x=5.0, offset_y=0.0)
    table = run_robustness_sweep(plan, [cases[0], bad_plant, out_of_reach], chunk_size=3)
    good, plant_row, reach_row = table.rows
    assert good.error == "" and good.first_event == "end_of_plan"
    assert plant_row.error == "InvalidPlantError" and "mass_scale must be positive" in (
        plant_row.message
    )
    assert reach_row.error == "WorkspaceError" and math.isnan(reach_row.final_error)
    (summary,) = summarize_robustness(table)
    assert summary.runs == 3 and summary.worst()[0].error


def test_workspace_rows_are_the_planner_answers() -> None:
    arm = load_arm("rrr")
    start = REST_TO_REST.start
    cases = workspace_grid(start, [-2.5, 1.5], [1.0, 2.0], duration=10.0)
    table = run_workspace_sweep(arm, cases, chunk_size=3)
    by_goal = {(row.goal_x, row.goal_y): row for row in table.rows}
    assert by_goal[(1.5, 1.0)].refusal == "SingularityError"  # straight along theta = 0
    assert by_goal[(-2.5, 1.0)].refusal in ("WorkspaceError", "SingularityError")
    feasible = by_goal[(1.5, 2.0)]
    assert feasible.feasible and feasible.refusal == ""
    direct = plan_motion(arm, start, cases[3].task.goal, 10.0)
    assert feasible.min_gamma == pytest.approx(abs(direct.min_gamma[1]), rel=1e-12)


def test_cli_robustness_writes_the_table_and_the_summary(tmp_path, capsys) -> None:
    out, picture = tmp_path / "runs.csv", tmp_path / "runs.png"
    argv = ["sweep", "robustness", "--robot", "panda", "--duration", "1", "--runs", "3"]
    argv += ["--mass-spread", "0.02", "--initial-error", "0.001", "--out", str(out)]
    assert main([*argv, "--plot", str(picture)]) == 0
    printed = capsys.readouterr().out
    assert "flat: " in printed and "95 % interval" in printed and "worst: run" in printed
    header = out.read_text().splitlines()[0]
    assert header.startswith(
        "index,run,mass_scale,K_scale,passive_damping,offset_x,offset_y,controller,seed,"
        "final_error,max_error,first_event,first_event_time,stopped,outcome,peak_tau1,peak_tau2,"
        "peak_speed"
    )
    assert picture.stat().st_size > 10_000


def test_cli_workspace_map(tmp_path, capsys) -> None:
    out, picture = tmp_path / "map.csv", tmp_path / "map.png"
    argv = ["sweep", "workspace", "--robot", "rrr", "--grid", "4", "3", "--out", str(out)]
    assert main([*argv, "--plot", str(picture), "--value", "peak_tau1"]) == 0
    assert "goals plan from" in capsys.readouterr().out
    assert len(out.read_text().splitlines()) == 1 + 12
    assert picture.stat().st_size > 10_000


def test_cli_bad_runs_and_ctrl_c(tmp_path, capsys, monkeypatch) -> None:
    out = str(tmp_path / "x.csv")
    assert main(["sweep", "robustness", "--runs", "0", "--out", out]) == 2
    assert "the number of runs must be a whole number >= 1, got 0" in capsys.readouterr().err

    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr("passive_arm.sweeps.run_robustness_sweep", interrupted)
    argv = ["sweep", "robustness", "--robot", "panda", "--duration", "1", "--out", out]
    assert main(argv) == 130
    assert "interrupted" in capsys.readouterr().err


def test_dask_missing_is_a_missing_extra(plan, cases, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(MissingExtraError, match=r'pip install "passive-arm\[sweeps\]"'):
        run_robustness_sweep(plan, cases[:1], workers=1)
    assert run_robustness_sweep(plan, cases[:1]).rows  # in-process needs no Dask


@pytest.mark.filterwarnings("ignore::passive_arm.exceptions.URDFDynamicsWarning")
def test_a_workspace_grid_takes_the_gravity_default_xi_per_goal() -> None:
    """On a preset with gravity, a grid without xi plans the hanging link's rest-to-rest motion
    (xi = -e.g, planner.default_xi); the paper's -0.1 lets the link fall out of reach."""
    arm = load_arm("ur5")
    task = preset_task(arm)
    x, y = [task.goal.x], [task.goal.y]
    default = workspace_grid(task.start, x, y, duration=task.duration)
    paper = workspace_grid(task.start, x, y, duration=task.duration, xi=(-0.1, -0.1))
    assert default[0].task.xi is None
    rows = [run_workspace_sweep(arm, cases).rows[0] for cases in (default, paper)]
    assert rows[0].feasible and rows[1].refusal == "WorkspaceError"
    with pytest.raises(InvalidPairError, match=r"xi must be a pair \(start, goal\), got 'ab'"):
        workspace_grid(task.start, x, y, xi="ab")
