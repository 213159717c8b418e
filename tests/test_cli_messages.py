"""What the command line says: warnings in one line each, progress on stderr with the time left,
results on stdout, the error at T once, and a diverged hold's true cause."""

from __future__ import annotations

import functools
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from passive_arm import (
    REST_TO_REST,
    TRACKING_START,
    LinkState,
    load_arm,
    make_plant,
    track,
)
from passive_arm._cli_messages import divergence_advice
from passive_arm._cli_progress import ProgressBar, duration_text
from passive_arm.cli import main
from passive_arm.events import EventKind, Mode
from passive_arm.results import TrackingResult
from passive_arm.tracking import tracking_summary


def test_warnings_are_one_line_each_without_the_toolkits_source() -> None:
    """As a user's shell shows them (pytest records warnings, so the command runs apart)."""
    command = [sys.executable, "-m", "passive_arm.cli", "plan", "--robot", "panda"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120, check=True)
    err = done.stderr.splitlines()
    assert len(err) == 3  # damping declared on each of the three joints
    assert all(line.startswith("passive-arm plan: warning: ") for line in err)
    assert all(line.endswith("(URDFDynamicsWarning)") for line in err)
    assert not any("load_arm(" in line or ".py:" in line for line in err)


def test_the_demo_prints_results_on_stdout_and_its_progress_on_stderr(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from passive_arm import demo

    monkeypatch.setattr(demo, "track", functools.partial(track, t_end=0.05))  # a short run
    monkeypatch.setattr(demo, "_save", lambda fig, path, say: path)  # no PNG to render
    drawn = {name: (lambda *_a, **_k: None) for name in dir(demo.plots) if not name.startswith("_")}
    monkeypatch.setattr(demo, "plots", types.SimpleNamespace(**drawn))  # nor figures to draw
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out, err = capsys.readouterr()
    assert "planned rest_to_rest" in out and "min |gamma|" in out and "|CP error|" in out
    assert "simulat" not in out
    assert "simulating [" in err and "100%, took " in err


def _run_ending_at(end: float) -> TrackingResult:
    """A made-up run of 10 ms steps to ``end`` [s] whose CP error is 1 mm per second of time."""
    t = np.round(np.arange(0.0, end + 1e-9, 0.01), 9)
    n = t.size
    cp = np.zeros((n, 2))
    reference = np.column_stack([1e-3 * t, np.zeros(n)])
    zeros3 = np.zeros((n, 3))
    return TrackingResult(
        t, zeros3, zeros3, np.zeros((n, 2)), cp, reference, np.zeros(n, dtype=np.int8), ()
    )


def test_the_tracking_summary_gives_the_error_at_T_once() -> None:
    plan = REST_TO_REST.plan(load_arm("rrr"))
    assert tracking_summary(_run_ending_at(10.0), plan)[0] == (
        "|CP error| = 0 m at t = 0, 0.01 m at T = 10 s"
    )
    assert tracking_summary(_run_ending_at(11.0), plan)[0] == (
        "|CP error| = 0 m at t = 0, 0.01 m at T = 10 s, 0.011 m at t = 11 s"
    )
    assert tracking_summary(_run_ending_at(2.0), plan)[0] == (
        "|CP error| = 0 m at t = 0, 0.002 m at t = 2 s"
    )


def test_a_diverged_hold_names_the_stop_not_the_step_or_the_poles() -> None:
    """The reproduction of /work/shared/findings (a plant 1.3 % heavier, 2 cm off): the guard
    stops at 1.167 s, the hold brakes the base at a = -2 v and the elbow straightens (the
    actuated Jacobian's determinant goes through zero) before it stops; seen to diverge at
    2.08 s. Here the run is the same up to 2.1 s, without the safety layer (which now brings
    this run to a safe stop where the URDF gives limits; an arm without them still holds so)."""
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    plant = make_plant(arm, mass_scale=1.0132, K_scale=0.99947, passive_damping=0.000171)
    start = LinkState(0.4802, 0.9971, 0.0)
    result = track(plan, start, control_period=1e-3, t_end=2.1, plant=plant, safety=False)
    kinds = [e.kind for e in result.events]
    assert kinds == [EventKind.SINGULARITY, EventKind.DIVERGED] and result.mode[-1] == Mode.HOLD
    advice = divergence_advice(result, arm)
    assert advice is not None
    assert "while holding, after singularity at t = 1.167 s" in advice
    assert "the arm reached its own singularity at t = 2.0" in advice
    assert "--dt" not in advice and "--poles" not in advice and "--controller robust" in advice
    elbow = np.sign(np.sin(result.q[:, 1]))  # rrr: the actuated determinant is l1 l2 sin q2
    assert np.any(elbow[result.t < 2.079] != elbow[0])


def test_a_run_that_diverges_while_tracking_keeps_the_integration_hint() -> None:
    plan = REST_TO_REST.plan(load_arm("rrr"))
    result = track(plan, TRACKING_START, poles=[-2000.0], t_end=0.05)
    advice = divergence_advice(result, plan.arm)
    assert advice is not None and "while tracking; try a smaller --dt" in advice
    ok = track(plan, TRACKING_START, dt=0.01, control_period=0.01, t_end=0.1)
    assert divergence_advice(ok, plan.arm) is None


class _Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


class _Stream:
    def __init__(self, tty: bool) -> None:
        self.text, self.tty = "", tty

    def write(self, text: str) -> int:
        self.text += text
        return len(text)

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return self.tty


@pytest.mark.parametrize("tty", [False, True])
def test_the_progress_bar_counts_and_estimates_the_time_left(tty: bool) -> None:
    clock, stream = _Clock(), _Stream(tty)
    bar = ProgressBar("sweep", 1000, "runs", stream=stream, clock=clock)
    for done in range(0, 1001, 50):
        clock.now = 0.1 * done  # 0.1 s per run: 100 s in all
        bar(done)
    text = stream.text
    assert "300/1000 runs, about 1 min 10 s left" in text  # 30 s for 300: 70 s for the rest
    assert "900/1000 runs, about 10 s left" in text
    assert "[####################] 100% 1000/1000 runs, took 1 min 40 s" in text
    lines = text.split("\r") if tty else text.splitlines()
    assert len([line for line in lines if line]) == (21 if tty else 11)  # non-tty: every 10 %


def test_durations_read_as_people_say_them() -> None:
    assert [duration_text(s) for s in (0.2, 4.25, 42, 185, 7800)] == [
        "less than 1 s", "4.2 s", "42 s", "3 min 5 s", "2 h 10 min",
    ]  # fmt: skip


def test_a_sweep_says_how_many_runs_before_making_its_cases(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """10^7 runs took 40 s to make their cases in silence; now the count comes first."""

    def interrupted(*_args: object, **_kwargs: object) -> None:
        raise KeyboardInterrupt  # as a user who read the count and stopped

    monkeypatch.setattr("passive_arm.sweeps.robustness_cases", interrupted)
    argv = ["sweep", "robustness", "--runs", "10000000", "--out", str(tmp_path / "runs.csv")]
    assert main(argv) == 130
    err = capsys.readouterr().err
    assert err.startswith(
        "passive-arm sweep robustness: 10000000 runs (10000000 plants x 1 controller) of rrr's "
        "10 s plan, in this process"
    )
    assert not any(tmp_path.iterdir())
