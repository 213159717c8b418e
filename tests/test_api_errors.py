"""The Python API keeps its promise: bad input raises a PassiveArmError subclass, with the data."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from passive_arm import (
    REST_TO_REST,
    TRACKING_START,
    LinkState,
    PassiveArmError,
    exceptions,
    load_arm,
    plan_motion,
    track,
)
from passive_arm.cli import main
from passive_arm.model import Arm

START, GOAL = REST_TO_REST.start, REST_TO_REST.goal


def _bad_inputs(arm: Arm) -> dict[str, tuple[Callable[[], object], str]]:
    plan = REST_TO_REST.plan(arm)
    text = arm.urdf_path.read_text()
    return {
        "xi of three": (
            lambda: plan_motion(arm, START, GOAL, 10, xi=(1, 2, 3)),
            r"xi must be a pair \(start, goal\), got \[1.0, 2.0, 3.0\]",
        ),
        "xi as text": (lambda: plan_motion(arm, START, GOAL, 10, xi="ab"), "xi must be a pair"),
        "duration as text": (
            lambda: plan_motion(arm, START, GOAL, "10"),  # type: ignore[arg-type]
            r"duration must be a real number \[s\], got '10' \(str\)",
        ),
        "start of two numbers": (
            lambda: plan_motion(arm, (0.5, 1), GOAL, 10),
            r"start must be a LinkState, or 3 numbers .* got \(0.5, 1\)",
        ),
        "start as text": (lambda: plan_motion(arm, "abc", GOAL, 10), "start must be a LinkState"),
        "a LinkState of text": (
            lambda: plan_motion(arm, LinkState("a", 1, 0), GOAL, 10),  # type: ignore[arg-type]
            "start must be a LinkState",
        ),
        "URDF text as a path": (lambda: load_arm(text), "got URDF text; write it to a file"),
        "a number as a path": (
            lambda: load_arm(5),  # type: ignore[arg-type]
            r"got 5 \(int\); pass a str or a pathlib.Path",
        ),
        "a path too long": (lambda: load_arm("a" * 5000 + ".urdf"), "does not exist"),
        "times after T": (lambda: plan.sample([11.0]), r"lie in \[0, T\] = \[0, 10\] s"),
        "times as text": (lambda: plan.sample("a"), "each time must be a real number"),
        "a NaN reference time": (lambda: plan.flat_at(float("nan")), "be finite numbers"),
        "dt as text": (
            lambda: track(plan, TRACKING_START, dt="a"),  # type: ignore[arg-type]
            "dt must be a real number",
        ),
        "positive poles as numpy numbers": (
            lambda: track(plan, TRACKING_START, poles=[np.float64(1.0)]),
            r"got \[1.0, 1.0, 1.0, 1.0\]",
        ),
        "a numpy duration that is negative": (
            lambda: plan_motion(arm, START, GOAL, np.float64(-2.0)),
            "duration T must be positive, got -2.0 s",
        ),
        "a goal out of reach, named for any arm": (
            lambda: plan_motion(arm, START, (5.0, 5.0, 0.0), 10),
            r"goal: the passive joint 'joint3' at \(5, 5\) m in the plane frame \(arm.plane\)",
        ),
        "initial state of two": (
            lambda: track(plan, (0.5, 0.9)),
            "initial state must be a LinkState",
        ),
    }


CASES = (
    "xi of three", "xi as text", "duration as text", "start of two numbers", "start as text",
    "a LinkState of text", "URDF text as a path", "a number as a path", "a path too long",
    "times after T", "times as text", "a NaN reference time", "dt as text",
    "initial state of two", "positive poles as numpy numbers",
    "a numpy duration that is negative", "a goal out of reach, named for any arm",
)  # fmt: skip


@pytest.mark.parametrize("case", CASES)
def test_bad_input_raises_the_package_error(case: str, rrr: Arm) -> None:
    call, message = _bad_inputs(rrr)[case]
    with pytest.raises(PassiveArmError, match=message) as caught:
        call()
    assert "np.float64" not in str(caught.value)


def test_the_cases_are_all_tested(rrr: Arm) -> None:
    assert set(CASES) == set(_bad_inputs(rrr))


def test_sequences_are_accepted_as_link_states(rrr: Arm) -> None:
    plan = plan_motion(rrr, (0.5, 1.0, 0.0), np.array([1.5, 2.0, GOAL.theta, 0, 0, 0]), 10)
    assert plan.start == START and plan.goal.theta == GOAL.theta
    result = track(plan, (0.5, 0.9, np.radians(15)), t_end=0.01)
    assert result.t[-1] == pytest.approx(0.01)


def test_every_error_is_a_passive_arm_error_and_a_builtin() -> None:
    for _, error in inspect.getmembers(exceptions, inspect.isclass):
        if issubclass(error, Warning):
            continue
        if issubclass(error, Exception) and error is not PassiveArmError:
            assert issubclass(error, PassiveArmError), error
            builtins = {b for b in error.__mro__ if b.__module__ == "builtins"}
            assert builtins - {Exception, BaseException, object}, error


def test_the_cli_reports_a_bad_path_in_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--urdf", str(Path("a" * 5000 + ".urdf"))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "does not exist or is not a file" in err
