"""Sweep arguments that every case would fail on are refused before any case is made or run, in
one line: no 0 % table, no traceback, no hang on a scheduler that is not there."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

from passive_arm import LinkState, load_arm, sweeps
from passive_arm._sweep_runner import MAX_TIMEOUT, check_scheduler_address, run_chunks
from passive_arm.cli import main
from passive_arm.exceptions import (
    InvalidSweepError,
    NonFiniteInputError,
    SchedulerAddressError,
    SchedulerUnreachableError,
    WorkspaceError,
)


def _no_sweep(monkeypatch: pytest.MonkeyPatch) -> None:
    def refused(*_args: object, **_kwargs: object) -> None:
        raise AssertionError("the sweep started before its arguments were checked")

    for name in ("robustness_cases", "run_robustness_sweep", "run_workspace_sweep"):
        monkeypatch.setattr(f"passive_arm.sweeps.{name}", refused)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["robustness", "--noise", "-1", "0"], "position noise must be a standard deviation >= 0"),
        (["robustness", "--noise", "0", "nan"], "velocity noise must be a standard deviation"),
        (["robustness", "--tolerance", "0"], "the tolerance must be a positive number of metres"),
        (["robustness", "--tolerance", "-1"], "the tolerance must be a positive number"),
        (["robustness", "--tolerance", "nan"], "the tolerance must be a positive number"),
        (["workspace", "--x-range", "nan", "1"], "--x-range must be finite numbers, got [nan, 1"),
        (["workspace", "--y-range", "0", "inf"], "--y-range must be finite numbers"),
        (["workspace", "--goal-theta", "nan"], "goal_theta must be finite numbers, got [nan]"),
        (["workspace", "--duration", "inf"], "duration"),
        (
            ["workspace", "--start", "9", "9", "0"],
            "the sweep's start: the passive joint 'joint3' at (9, 9) m in the plane frame",
        ),
        (
            ["workspace", "--value", "shortest_duration", "--plot", "{tmp}/m.png"],
            "--value shortest_duration colours the shortest duration within --torque-limit or "
            "--velocity-limit, and neither is given",
        ),
        (["workspace", "--value", "peak_tau1"], "--value chooses what --plot colours, and no"),
        (["workspace", "--scheduler", "garbage"], "address 'garbage' (--scheduler) is not one"),
        (["workspace", "--scheduler", ""], "address '' (--scheduler) is not one: it has no HOST"),
        (
            ["workspace", "--scheduler", "tcp://127.0.0.1:notaport"],
            "the port 'notaport' is not in 1..65535",
        ),
        (["workspace", "--scheduler", "udp://h:1"], "unknown scheme 'udp://'"),
        (["robustness", "--timeout", "-1"], "the timeout to reach the scheduler must be a number"),
        (["robustness", "--timeout", "nan"], "the timeout to reach the scheduler must be a"),
        (
            ["workspace", "--scheduler", "tcp://127.0.0.1:1", "--timeout", "1e9"],
            f"in (0, {MAX_TIMEOUT:g}] (Dask retries until then), got 1000000000.0",
        ),
        (["robustness", "--chunk-size", "0"], "the chunk size must be a positive whole number"),
        (["workspace", "--workers", "0"], "the number of workers must be a positive whole"),
    ],
)
def test_arguments_bad_for_every_case_are_refused_before_the_sweep(
    argv: list[str],
    message: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    _no_sweep(monkeypatch)
    argv = ["sweep", *(a.replace("{tmp}", str(tmp_path)) for a in argv)]
    assert main([*argv, "--out", str(tmp_path / "table.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert "Traceback" not in err and not any(tmp_path.iterdir())


def test_a_bad_scheduler_in_the_environment_is_named_as_such(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "garbage")
    _no_sweep(monkeypatch)
    assert main(["sweep", "workspace", "--out", str(tmp_path / "m.csv")]) == 2
    err = capsys.readouterr().err
    assert "address 'garbage' ($DASK_SCHEDULER_ADDRESS) is not one" in err
    assert "give tcp://HOST:PORT as 'dask scheduler' prints it" in err


@pytest.mark.parametrize(
    "address", ["tcp://127.0.0.1:8786", "127.0.0.1:8786", "tls://host.example:1", "tcp://[::1]:9"]
)
def test_scheduler_addresses_that_dask_takes_are_accepted(address: str) -> None:
    assert check_scheduler_address(address) == address


def test_a_scheduler_that_refuses_is_given_up_within_the_timeout() -> None:
    started = time.monotonic()
    with pytest.raises(SchedulerUnreachableError, match=r"answered at 'tcp://127\.0\.0\.1:1'"):
        run_chunks(lambda s, c: list(c), None, [1, 2], 1, scheduler="tcp://127.0.0.1:1", timeout=1)
    assert time.monotonic() - started < 30


def test_the_python_api_refuses_the_same_before_any_case_runs() -> None:
    arm = load_arm("rrr")
    start = LinkState(0.5, 1.0, 0.0)
    with pytest.raises(NonFiniteInputError, match="the grid's x must be finite"):
        sweeps.workspace_grid(start, x=[0.5, math.nan], y=[1.0])
    with pytest.raises(NonFiniteInputError, match="goal_theta"):
        sweeps.workspace_grid(start, x=[0.5], y=[1.0], goal_theta=math.nan)
    far = sweeps.workspace_grid(LinkState(9.0, 9.0, 0.0), x=np.array([1.0]), y=np.array([1.0]))
    with pytest.raises(WorkspaceError, match="the sweep's start"):
        sweeps.run_workspace_sweep(arm, far)
    with pytest.raises(SchedulerAddressError, match="'nowhere' \\(scheduler\\)"):
        run_chunks(lambda s, c: list(c), None, [1], 1, scheduler="nowhere")
    with pytest.raises(InvalidSweepError, match="the timeout to reach the scheduler"):
        run_chunks(lambda s, c: list(c), None, [1], 1, scheduler="tcp://h:1", timeout=-1.0)
