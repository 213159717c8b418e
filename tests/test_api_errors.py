"""The Python API keeps its promise: bad input raises a PassiveArmError subclass, with the data."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from passive_arm import (
    REST_TO_REST,
    TRACKING_START,
    LinkState,
    MeasurementNoise,
    PassiveArmError,
    PinocchioPlant,
    TorqueLimits,
    exceptions,
    forward_dynamics,
    inverse_dynamics,
    linearizing_torques,
    load_arm,
    make_controller,
    make_plant,
    plan_motion,
    shortest_duration,
    simulate_open_loop,
    track,
    write_plan_csv,
)
from passive_arm.cli import main
from passive_arm.demo import run_demo
from passive_arm.dynamics import linearized_dynamics
from passive_arm.export import stream_plan_csv, write_csv
from passive_arm.linearization import base_jacobian
from passive_arm.model import Arm
from passive_arm.plots import save_figure
from passive_arm.robustness import monte_carlo, robustness_scenarios, run_robustness
from passive_arm.sweeps import (
    robustness_cases,
    run_robustness_sweep,
    run_workspace_sweep,
    workspace_grid,
)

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
            lambda: plan_motion(arm, START, GOAL, "10"),
            r"duration must be a real number \[s\], got '10' \(str\)",
        ),
        "start of two numbers": (
            lambda: plan_motion(arm, (0.5, 1), GOAL, 10),
            r"start must be a LinkState, or 3 numbers .* got \(0.5, 1\)",
        ),
        "start as text": (lambda: plan_motion(arm, "abc", GOAL, 10), "start must be a LinkState"),
        "a LinkState of text": (
            lambda: plan_motion(arm, LinkState("a", 1, 0), GOAL, 10),
            "start must be a LinkState",
        ),
        "URDF text as a path": (lambda: load_arm(text), "got URDF text; write it to a file"),
        "a number as a path": (
            lambda: load_arm(5),
            r"got 5 \(int\); pass a str or a pathlib.Path",
        ),
        "a path too long": (lambda: load_arm("a" * 5000 + ".urdf"), "does not exist"),
        "times after T": (lambda: plan.sample([11.0]), r"lie in \[0, T\] = \[0, 10\] s"),
        "times as text": (lambda: plan.sample("a"), "each time must be a real number"),
        "a NaN reference time": (lambda: plan.flat_at(float("nan")), "be finite numbers"),
        "dt as text": (
            lambda: track(plan, TRACKING_START, dt="a"),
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
    """Every class defined in the exceptions package's modules, each exported from it."""
    modules = [importlib.import_module(f"passive_arm.exceptions.{m.name}")
               for m in pkgutil.iter_modules(exceptions.__path__)]  # fmt: skip
    defined = {
        cls for module in modules for _, cls in inspect.getmembers(module, inspect.isclass)
        if cls.__module__ == module.__name__
    }  # fmt: skip
    assert len(defined) > 60
    for error in defined:
        assert getattr(exceptions, error.__name__) is error, error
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


def _typed_bad_inputs(arm: Arm) -> dict[str, tuple[Callable[[], object], type[Exception], str]]:
    """Bad input by the error class it must raise (and the built-in that class derives from)."""
    plant = make_plant(arm)
    plan = REST_TO_REST.plan(arm)
    zeros = [0.0, 0.0, 0.0]
    return {
        # plants: the arm, the noise pair, its seed, the wrapped plant
        "a plant of no arm": (
            lambda: make_plant(None),
            exceptions.InvalidTypeError,
            r"arm must be an Arm, got None \(NoneType\); load one with passive_arm.load_arm",
        ),
        "noise of one number": (
            lambda: make_plant(arm, noise=(1e-3,)),
            exceptions.InvalidPlantOptionError,
            r"the plant's noise must be a pair \(std on positions \[rad or m\], on velocities "
            r"\[rad/s or m/s\]\), got \(0.001,\)",
        ),
        "noise of three numbers": (
            lambda: make_plant(arm, noise=(1e-3, 1e-3, 1e-3)),
            exceptions.InvalidPlantOptionError,
            "noise must be a pair",
        ),
        "noise as a number": (
            lambda: make_plant(arm, noise=1e-3),
            exceptions.InvalidPlantOptionError,
            "noise must be a pair .* got 0.001",
        ),
        "noise of text": (
            lambda: make_plant(arm, noise=("a", 1e-3)),
            exceptions.InvalidNumberError,
            r"the position noise must be a real number \[rad or m\], got 'a' \(str\)",
        ),
        "a fractional seed": (
            lambda: make_plant(arm, noise=(1e-3, 1e-3), seed=1.5),
            exceptions.InvalidPlantOptionError,
            r"the plant's seed must be a whole number >= 0 \(numpy's generator seed\), got 1.5",
        ),
        "a seed of text": (
            lambda: make_plant(arm, noise=(1e-3, 1e-3), seed="a"),
            exceptions.InvalidPlantOptionError,
            "seed must be a whole number >= 0 .* got 'a'",
        ),
        "a bool seed": (
            lambda: make_plant(arm, noise=(1e-3, 1e-3), seed=True),
            exceptions.InvalidPlantOptionError,
            "seed must be a whole number >= 0 .* got True",
        ),
        "a negative seed": (
            lambda: make_plant(arm, noise=(1e-3, 1e-3), seed=-1),
            exceptions.InvalidPlantOptionError,
            "seed must be a whole number >= 0 .* got -1",
        ),
        "torque limits around a string": (
            lambda: TorqueLimits("plant", (1.0, 1.0)),
            exceptions.InvalidTypeError,
            r"plant must be a Plant, got 'plant' \(str\); make one with passive_arm.make_plant",
        ),
        "torque limits around an arm": (
            lambda: TorqueLimits(arm, (1.0, 1.0)),
            exceptions.InvalidTypeError,
            "plant must be a Plant, got an object of type Arm",
        ),
        "torque limits of text": (
            lambda: TorqueLimits(plant, "ab"),
            exceptions.InvalidPlantError,
            r"torque limits must be two positive numbers \[N m or N\], got 'ab'",
        ),
        "noise around nothing": (
            lambda: MeasurementNoise(None, 1e-3, 1e-3),
            exceptions.InvalidTypeError,
            "plant must be a Plant, got None",
        ),
        "a noise std of None": (
            lambda: MeasurementNoise(plant, 1e-3, None),
            exceptions.InvalidNumberError,
            r"the velocity noise must be a real number \[rad/s or m/s\], got None",
        ),
        # joint arrays: the argument, the expected shape and the one received
        "linearizing torques for two joints": (
            lambda: linearizing_torques(arm, [0.0, 0.0], zeros, [0.0, 0.0]),
            exceptions.InvalidShapeError,
            r"q must be an array of shape \(3,\), got shape \(2,\); give one value per joint "
            r"\(q1, q2 actuated, q3 passive\)",
        ),
        "linearizing torques for four velocities": (
            lambda: linearizing_torques(arm, zeros, [0.0] * 4, [0.0, 0.0]),
            exceptions.InvalidShapeError,
            r"qd must be an array of shape \(3,\), got shape \(4,\)",
        ),
        "linearizing torques for a 3D acceleration": (
            lambda: linearizing_torques(arm, zeros, zeros, zeros),
            exceptions.InvalidShapeError,
            r"a must be an array of shape \(2,\), got shape \(3,\); give the link-3 base "
            r"acceleration \(ax, ay\) \[m/s\^2\]",
        ),
        "linearizing torques for a row of joints": (
            lambda: linearizing_torques(arm, [zeros], zeros, [0.0, 0.0]),
            exceptions.InvalidShapeError,
            r"q must be an array of shape \(3,\), got shape \(1, 3\)",
        ),
        "linearizing torques for text": (
            lambda: linearizing_torques(arm, ["1", "2", "3"], zeros, [0.0, 0.0]),
            exceptions.InvalidShapeError,
            r"q must be an array of shape \(3,\), got \['1', '2', '3'\] \(list\), not numbers",
        ),
        "linearizing torques of no arm": (
            lambda: linearizing_torques("rrr", zeros, zeros, [0.0, 0.0]),
            exceptions.InvalidTypeError,
            r"arm must be an Arm, got 'rrr' \(str\)",
        ),
        "a base Jacobian at four joints": (
            lambda: base_jacobian(arm, [0.0] * 4, zeros),
            exceptions.InvalidShapeError,
            r"q must be an array of shape \(3,\), got shape \(4,\)",
        ),
        "forward dynamics with two torques": (
            lambda: forward_dynamics(arm, zeros, zeros, [0.0, 0.0]),
            exceptions.InvalidShapeError,
            r"tau must be an array of shape \(3,\), got shape \(2,\); give one torque per joint "
            r"\(tau1, tau2 actuated, tau3 passive\)",
        ),
        "inverse dynamics with fewer velocities than positions": (
            lambda: inverse_dynamics(arm, np.zeros((5, 3)), np.zeros((4, 3)), np.zeros((5, 3))),
            exceptions.InvalidShapeError,
            r"qd must be an array of shape \(5, 3\) \(one row per sample of q\), "
            r"got shape \(4, 3\)",
        ),
        "inverse dynamics of two joints": (
            lambda: inverse_dynamics(arm, np.zeros((5, 2)), np.zeros((5, 3)), np.zeros((5, 3))),
            exceptions.InvalidShapeError,
            r"q must be an array of shape \(N, 3\) or \(3,\), got shape \(5, 2\)",
        ),
        "linearized dynamics with actuated torques only": (
            lambda: linearized_dynamics(arm, np.zeros((5, 3)), np.zeros((5, 3)), np.zeros((5, 2))),
            exceptions.InvalidShapeError,
            r"tau must be an array of shape \(5, 3\) \(one row per sample of q\), "
            r"got shape \(5, 2\)",
        ),
        "a figure in a format matplotlib lacks": (
            lambda: save_figure(Figure(), "figure.CSV"),
            exceptions.UnsupportedFormatError,
            r"cannot write a figure to 'figure.CSV': matplotlib writes no '.CSV' files; end the "
            r"name with one of .*\.pdf, .*\.png, .*\.svg",
        ),
        # controllers, robustness and sweeps: refused before any run
        "flat poles of text": (
            lambda: make_controller(plan, "flat", poles="ab"),
            exceptions.InvalidGainsError,
            "give one or four finite poles, got 'ab'",
        ),
        "a flat xi0 of text": (
            lambda: make_controller(plan, "flat", xi0="a"),
            exceptions.InvalidNumberError,
            r"xi0 must be a real number \[m/s\^2\], got 'a' \(str\)",
        ),
        "a flat eta0 of None": (
            lambda: make_controller(plan, "flat", eta0=None),
            exceptions.InvalidNumberError,
            r"eta0 must be a real number \[m/s\^3\], got None",
        ),
        "track of no plan": (
            lambda: track(None),
            exceptions.InvalidTypeError,
            r"plan must be a Plan, got None \(NoneType\); make one with passive_arm.plan_motion",
        ),
        "robustness of a timed plan": (
            lambda: run_robustness(
                shortest_duration(
                    arm, START, GOAL, torque_limit=(300.0, 100.0), velocity_limit=3.0
                ),
                TRACKING_START,
            ),
            exceptions.InvalidTypeError,
            "plan must be a Plan, got an object of type TimedPlan; pass its .plan",
        ),
        "robustness of one controller name": (
            lambda: run_robustness(plan, TRACKING_START, controllers="flat"),
            exceptions.InvalidTypeError,
            r"controllers must be a sequence of kinds or controllers, got 'flat' \(str\); "
            r"pass \('flat',\) for one",
        ),
        "robustness of one scenario name": (
            lambda: run_robustness(plan, TRACKING_START, scenarios="exact"),
            exceptions.InvalidTypeError,
            r"scenarios must be a sequence of names, got 'exact' \(str\)",
        ),
        "scenario peaks of three torques": (
            lambda: robustness_scenarios(arm, [1.0, 2.0, 3.0]),
            exceptions.InvalidShapeError,
            r"peak_torques must be an array of shape \(2,\), got shape \(3,\)",
        ),
        "monte carlo of a mass error above 1": (
            lambda: monte_carlo(plan, TRACKING_START, runs=1, mass_spread=2.0),
            exceptions.InvalidSweepError,
            r"the mass spread must be in \[0, 1\) \(a relative half-width\), got 2.0",
        ),
        "monte carlo of a seed of text": (
            lambda: monte_carlo(plan, TRACKING_START, runs=1, seed="a"),
            exceptions.InvalidCountError,
            r"the seed must be a whole number >= 0, got 'a' \(str\)",
        ),
        "monte carlo of a negative tolerance": (
            lambda: monte_carlo(plan, TRACKING_START, runs=1, tolerance=-1.0),
            exceptions.InvalidSweepError,
            "the tolerance must be a positive number of metres, got -1.0",
        ),
        "robustness cases of one controller name": (
            lambda: robustness_cases(2, controllers="flat"),
            exceptions.InvalidTypeError,
            "controllers must be a sequence of names",
        ),
        "a robustness sweep of no cases": (
            lambda: run_robustness_sweep(plan, "abc"),
            exceptions.InvalidTypeError,
            r"cases must be a sequence of RobustnessCase, got 'abc' \(str\); make them with",
        ),
        "a robustness sweep of one-number noise": (
            lambda: run_robustness_sweep(plan, robustness_cases(1), noise=(1e-3,)),
            exceptions.InvalidPlantOptionError,
            "the plant's noise must be a pair",
        ),
        "a workspace sweep of no arm": (
            lambda: run_workspace_sweep(None, workspace_grid(START, [1.5], [2.0])),
            exceptions.InvalidTypeError,
            "arm must be an Arm, got None",
        ),
        "a workspace grid from two numbers": (
            lambda: workspace_grid((1.0, 2.0), [1.5], [2.0]),
            exceptions.InvalidStateError,
            r"start must be a LinkState, .* got \(1.0, 2.0\)",
        ),
        "a workspace grid of text": (
            lambda: workspace_grid(START, "ab", [2.0]),
            exceptions.InvalidNumberError,
            r"x must be a real number \[m\], got 'ab' \(str\)",
        ),
        "a workspace grid of a negative duration": (
            lambda: workspace_grid(START, [1.5], [2.0], duration=-1.0),
            exceptions.InvalidDurationError,
            "duration T must be positive, got -1.0 s",
        ),
        # export: paths and tables
        "a CSV to no path": (
            lambda: stream_plan_csv(plan, 11, None),
            exceptions.InvalidTypeError,
            r"path must be a str or a pathlib.Path, got None \(NoneType\); give a file name",
        ),
        "a CSV of a table that does not match its columns": (
            lambda: write_csv("unused.csv", ("a", "b"), np.zeros(3)),
            exceptions.InvalidShapeError,
            r"table must be an array of shape \(N, 2\), got shape \(3,\); give one row per "
            r"sample and one column per name of \('a', 'b'\)",
        ),
        "a plan CSV of a plan, not a sample": (
            lambda: write_plan_csv(plan, "unused.csv"),
            exceptions.InvalidTypeError,
            "sample must be a PlanSample, got an object of type Plan; sample the plan",
        ),
        "the demo into no folder": (
            lambda: run_demo(None, progress=None),
            exceptions.InvalidTypeError,
            "path must be a str or a pathlib.Path, got None",
        ),
        # progress callbacks: refused before any work, by one check
        "track with progress=1": (
            lambda: track(plan, progress=1),
            exceptions.InvalidTypeError,
            r"progress must be None or a function called with the fraction done \(a float from 0 "
            r"to 1\), got 1 \(int\); pass a function or None",
        ),
        "track with progress=True": (
            lambda: track(plan, progress=True),
            exceptions.InvalidTypeError,
            r"progress must be None or a function .* got True \(bool\)",
        ),
        "a plan CSV with a text progress": (
            lambda: stream_plan_csv(plan, 11, "-", progress="bar"),
            exceptions.InvalidTypeError,
            r"progress must be None or a function called with the fraction done .* got 'bar'",
        ),
        "robustness scenarios with progress=1": (
            lambda: run_robustness(plan, TRACKING_START, progress=1),
            exceptions.InvalidTypeError,
            r"progress must be None or a function called with a line of text per run, got 1",
        ),
        "monte carlo with progress=1": (
            lambda: monte_carlo(plan, TRACKING_START, runs=1, progress=1),
            exceptions.InvalidTypeError,
            r"progress must be None or a function called with the fraction done",
        ),
        "a sweep with progress=1": (
            lambda: run_robustness_sweep(plan, robustness_cases(1), progress=1),
            exceptions.InvalidTypeError,
            r"progress must be None or a function called with \(cases done, cases in all\), got 1",
        ),
        "the demo with progress=1": (
            lambda: run_demo("unused-folder", progress=1),
            exceptions.InvalidTypeError,
            r"progress must be None or a function called with a line of text per step, got 1",
        ),
        # the second pass: plants, open loop, times, guards, workspace limits
        "a Pinocchio plant of no arm": (
            lambda: PinocchioPlant(None),
            exceptions.InvalidTypeError,
            r"arm must be an Arm, got None \(NoneType\); load one with passive_arm.load_arm",
        ),
        "a mass scale of text": (
            lambda: make_plant(arm, mass_scale="a"),
            exceptions.InvalidPlantError,
            r"mass_scale must be a finite number \(or one per run, for a Pinocchio batch\), "
            "got 'a'",
        ),
        "an open loop of no torque function": (
            lambda: simulate_open_loop(arm, [0.0] * 3, [0.0] * 3, 5, 1.0),
            exceptions.InvalidTypeError,
            r"torques must be a function of \(t, q, qd\), got 5 \(int\)",
        ),
        "plan samples at a grid of times": (
            lambda: plan.sample(np.zeros((2, 2))),
            exceptions.InvalidShapeError,
            r"times t must be an array of shape \(N,\), got shape \(2, 2\)",
        ),
        "a flat guard of a number": (
            lambda: make_controller(plan, "flat", guard=1),
            exceptions.InvalidTypeError,
            r"guard must be a Guard, got 1 \(int\); give Guard\(gamma_threshold=",
        ),
        "a workspace sweep with a negative torque limit": (
            lambda: run_workspace_sweep(arm, workspace_grid(START, [1.0], [1.0]), (-1.0, 1.0)),
            exceptions.TimingOptionsError,
            r"limits must be positive numbers \(1 or 2\), got \(-1.0, 1.0\)",
        ),
    }


TYPED_CASES = (
    "a plant of no arm", "noise of one number", "noise of three numbers", "noise as a number",
    "noise of text", "a fractional seed", "a seed of text", "a bool seed", "a negative seed",
    "torque limits around a string", "torque limits around an arm", "torque limits of text",
    "noise around nothing", "a noise std of None",
    "linearizing torques for two joints", "linearizing torques for four velocities",
    "linearizing torques for a 3D acceleration", "linearizing torques for a row of joints",
    "linearizing torques for text", "linearizing torques of no arm",
    "a base Jacobian at four joints", "forward dynamics with two torques",
    "inverse dynamics with fewer velocities than positions", "inverse dynamics of two joints",
    "linearized dynamics with actuated torques only",
    "track with progress=1", "track with progress=True", "a plan CSV with a text progress",
    "robustness scenarios with progress=1", "monte carlo with progress=1",
    "a sweep with progress=1", "the demo with progress=1", "a figure in a format matplotlib lacks",
    "flat poles of text", "a flat xi0 of text", "a flat eta0 of None", "track of no plan",
    "robustness of a timed plan", "robustness of one controller name",
    "robustness of one scenario name", "scenario peaks of three torques",
    "monte carlo of a mass error above 1", "monte carlo of a seed of text",
    "monte carlo of a negative tolerance", "robustness cases of one controller name",
    "a robustness sweep of no cases", "a robustness sweep of one-number noise",
    "a workspace sweep of no arm", "a workspace grid from two numbers",
    "a workspace grid of text", "a workspace grid of a negative duration", "a CSV to no path",
    "a CSV of a table that does not match its columns", "a plan CSV of a plan, not a sample",
    "the demo into no folder", "a Pinocchio plant of no arm", "a mass scale of text",
    "an open loop of no torque function", "plan samples at a grid of times",
    "a flat guard of a number", "a workspace sweep with a negative torque limit",
)  # fmt: skip


@pytest.mark.parametrize("case", TYPED_CASES)
def test_bad_input_raises_its_own_error_class(case: str, rrr: Arm) -> None:
    call, error, message = _typed_bad_inputs(rrr)[case]
    with pytest.raises(error, match=message) as caught:
        call()
    assert isinstance(caught.value, PassiveArmError)
    assert "np.float64" not in str(caught.value)


def test_the_typed_cases_are_all_tested(rrr: Arm) -> None:
    assert set(TYPED_CASES) == set(_typed_bad_inputs(rrr))


def test_the_shape_checks_keep_good_input(rrr: Arm) -> None:
    """Tuples, numpy arrays and integer lists still pass, with the same numbers."""
    q, qd = (0.1, 0.2, 0.3), np.array([0.01, -0.02, 0.03])
    as_lists = linearizing_torques(rrr, list(q), qd.tolist(), [0.5, -0.5])
    as_arrays = linearizing_torques(rrr, np.array(q), qd, np.array([0.5, -0.5]))
    assert np.array_equal(as_lists.tau, as_arrays.tau)
    one = inverse_dynamics(rrr, q, qd, [0, 0, 0])
    assert one.shape == (1, 3) and np.allclose(one[0], inverse_dynamics(rrr, [q], [qd], [[0] * 3]))
    seeded = make_plant(rrr, noise=np.array([1e-3, 1e-3]), seed=np.int64(3))
    assert isinstance(seeded, MeasurementNoise) and seeded.seed == 3
