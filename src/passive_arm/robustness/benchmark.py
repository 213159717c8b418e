"""A robustness benchmark after RealAIGym's: one condition at a time, a score per axis.

:func:`benchmark` tracks a plan with a controller kind from its start (the paper's off-path start
for the paper's plan) at 1 kHz on every level of every axis of
:func:`~passive_arm.robustness.axes.benchmark_axes`, one run per level; a run succeeds when it
does not stop (no singularity hold, safe stop or divergence) and ends within the tolerance of the
goal CP at T. An axis scores the fraction of its levels that succeed, the benchmark the mean over
its axes. :func:`combined` is the Monte Carlo of plants that combine moderate levels of every
axis. The runs go through the sweep runner: in-process, on local worker processes or a Dask
scheduler.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from passive_arm._numbers import callback, whole_number
from passive_arm._sweep_runner import run_chunks
from passive_arm.controllers import CONTROLLERS, Controller, make_controller
from passive_arm.controllers.safety import urdf_bound
from passive_arm.events import STOPS, outcome
from passive_arm.exceptions import UnknownChoiceError, UnknownControllerError
from passive_arm.flat import LinkState
from passive_arm.plants import make_plant
from passive_arm.robustness.axes import (
    SEVERITIES,
    Axis,
    Conditions,
    benchmark_axes,
    combined_conditions,
)
from passive_arm.sweeps.tracking import check_tolerance, wilson_interval
from passive_arm.tracking import track
from passive_arm.trajectory import Plan, plan_of

HOSTILE_SETTLE = 2.0
"""Time [s] the hostile sweep's runs go on after T, for a stop begun near T to end at rest."""


@dataclass(frozen=True)
class BenchmarkCase:
    """One run: the ``axis`` (its name, "combined" for the Monte Carlo), its ``step``, the
    ``value`` there and the conditions, and the ``seed`` of the run's noise and pushes."""

    index: int
    axis: str
    step: int
    value: float
    conditions: Conditions
    seed: int


@dataclass(frozen=True)
class BenchmarkRow:
    """What a case's run did: success, the CP error at T [m] (NaN once diverged), how it ended
    (:func:`~passive_arm.events.outcome`), its first stop and when, the peak applied torques
    [N m or N], the largest commanded torque as a fraction of its actuator's limit, the largest
    actuated and passive joint speeds [rad/s or m/s], the largest actuated travel after a safe
    stop began [rad or m] and whether the run ended at rest (or tracking); ``error`` and
    ``message`` of a case that raised."""

    case: BenchmarkCase
    success: bool
    final_error: float
    outcome: str
    stop: str
    stop_time: float
    peak_tau1: float
    peak_tau2: float
    peak_command: float
    peak_speed: float
    peak_passive_speed: float
    travel: float
    at_rest: bool
    error: str = ""
    message: str = ""


@dataclass(frozen=True)
class BenchmarkSetup:
    """What every case shares: the plan, the controller kind, the start, the period and RK4
    step [s], the tolerance [m], and a controller made already for the nominal conditions."""

    plan: Plan
    kind: str
    initial: LinkState
    period: float
    dt: float
    tolerance: float
    nominal: Controller | None = None
    settle: float = 0.0
    """Time [s] the runs go on after T (a stop near T then ends at rest within the run)."""


@dataclass(frozen=True)
class BenchmarkResult:
    """A benchmark's rows for one controller kind on one plan, and its scores."""

    kind: str
    arm: str
    axes: tuple[Axis, ...]
    rows: tuple[BenchmarkRow, ...]

    def score(self, axis: str) -> float:
        """The fraction of the axis's levels that succeed."""
        rows = [r for r in self.rows if r.case.axis == axis]
        return sum(r.success for r in rows) / len(rows)

    @property
    def scores(self) -> dict[str, float]:
        """Each axis's score, by name."""
        return {axis.name: self.score(axis.name) for axis in self.axes}

    @property
    def overall(self) -> float:
        """The mean of the axes' scores."""
        return float(np.mean(list(self.scores.values())))

    def curve(self, axis: str) -> tuple[np.ndarray, np.ndarray]:
        """The axis's values and whether each level succeeded (1.0 or 0.0)."""
        rows = sorted((r for r in self.rows if r.case.axis == axis), key=lambda r: r.case.step)
        return np.array([r.case.value for r in rows]), np.array([float(r.success) for r in rows])


def benchmark(
    plan: Plan,
    kind: str,
    initial: LinkState | None = None,
    *,
    steps: int = 21,
    axes: Sequence[str] | None = None,
    tolerance: float = 0.01,
    period: float = 1e-3,
    dt: float = 1e-3,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> BenchmarkResult:
    """The benchmark of ``kind`` tracking ``plan`` from ``initial`` (default: the plan's start)
    on ``steps`` levels of each axis (or of those named in ``axes``), sampled at ``period`` [s];
    ``progress`` gets (runs done, runs in all); ``workers`` local processes or a ``scheduler``
    share the runs (default: in-process). The plants' motors saturate at the URDF's effort."""
    plan = plan_of(plan)
    setup, chosen = _setup(plan, kind, initial, steps, axes, tolerance, period, dt, progress)
    cases: list[BenchmarkCase] = []
    for axis in chosen:
        for step, value in enumerate(axis.values):
            conditions = axis.conditions(value, seed + step, plan, period)
            cases.append(BenchmarkCase(len(cases), axis.name, step, value, conditions, seed))
    rows = run_chunks(
        benchmark_chunk, setup, cases, max(1, steps), progress, workers=workers,
        scheduler=scheduler,
    )  # fmt: skip
    ordered = tuple(sorted(rows, key=lambda r: r.case.index))
    return BenchmarkResult(kind, plan.arm.name, chosen, ordered)


def combined(
    plan: Plan,
    kind: str,
    initial: LinkState | None = None,
    *,
    runs: int = 1000,
    seed: int = 0,
    tolerance: float = 0.01,
    period: float = 1e-3,
    dt: float = 1e-3,
    chunk_size: int = 25,
    severity: str = "moderate",
    progress: Callable[[int, int], None] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> tuple[tuple[BenchmarkRow, ...], tuple[float, float]]:
    """The Monte Carlo of ``runs`` plants that each combine every axis at a level of
    ``severity`` (:func:`~passive_arm.robustness.axes.combined_conditions`: ``"moderate"``, or
    ``"hostile"``, up to twice the benchmark's ranges), each run its own generator from ``seed``:
    the rows and the success rate's Wilson 95 % interval."""
    plan = plan_of(plan)
    runs = whole_number("the number of runs", runs)
    if severity not in SEVERITIES:
        raise UnknownChoiceError("severity", severity, SEVERITIES)
    setup, chosen = _setup(plan, kind, initial, 21, None, tolerance, period, dt, progress)
    if severity == "hostile":
        setup = dataclasses.replace(setup, settle=HOSTILE_SETTLE)
    cases = []
    for run, child in enumerate(np.random.SeedSequence(seed).spawn(runs)):
        rng = np.random.default_rng(child)
        noise_seed = int(rng.integers(2**31))
        conditions = combined_conditions(chosen, rng, plan, period, noise_seed, severity)
        cases.append(BenchmarkCase(run, "combined", run, math.nan, conditions, noise_seed))
    rows = run_chunks(
        benchmark_chunk, setup, cases, chunk_size, progress, workers=workers, scheduler=scheduler
    )
    ordered = tuple(sorted(rows, key=lambda r: r.case.index))
    return ordered, wilson_interval(sum(r.success for r in ordered), len(ordered))


def _setup(
    plan: Plan,
    kind: str,
    initial: LinkState | None,
    steps: int,
    axes: Sequence[str] | None,
    tolerance: float,
    period: float,
    dt: float,
    progress: Callable[[int, int], None] | None,
) -> tuple[BenchmarkSetup, tuple[Axis, ...]]:
    """The setup (the nominal controller made once) and the axes asked for, checked."""
    if kind not in CONTROLLERS:
        raise UnknownControllerError(kind, tuple(CONTROLLERS))
    steps = whole_number("the number of steps", steps, 2)
    callback("progress", progress, "(runs done, runs in all)")
    every = benchmark_axes(plan, steps)
    names = [a.name for a in every]
    if axes is not None:
        for name in axes:
            if name not in names:
                raise UnknownChoiceError("axis", name, tuple(names))
        every = tuple(a for a in every if a.name in axes)
    nominal = make_controller(plan, kind, period)
    start = plan.start if initial is None else initial
    setup = BenchmarkSetup(plan, kind, start, period, dt, check_tolerance(tolerance), nominal)
    return setup, every


def benchmark_chunk(setup: BenchmarkSetup, cases: Sequence[BenchmarkCase]) -> list[BenchmarkRow]:
    """The rows of a chunk; a controller per distinct controller options, made once (the robust
    controller's compensator values taken from the nominal one's: the costly part)."""
    made: dict[tuple[tuple[str, Any], ...], Controller] = {}
    rows = []
    for case in cases:
        key = tuple(sorted(case.conditions.controller.items()))
        try:
            if key not in made:
                made[key] = _controller(setup, dict(key))
            rows.append(_run(setup, case, made[key]))
        except Exception as error:  # a failing case is a row, never a failed benchmark
            nan = math.nan
            rows.append(
                BenchmarkRow(
                    case, False, nan, "error", "error", nan, nan, nan, nan, nan, nan, nan, False,
                    type(error).__name__, str(error),
                )
            )  # fmt: skip
    return rows


def _controller(setup: BenchmarkSetup, options: dict[str, Any]) -> Controller:
    if not options and setup.nominal is not None:
        return setup.nominal
    if setup.kind == "robust" and setup.nominal is not None:
        options["compensator"] = setup.nominal.boundary  # type: ignore[attr-defined]
    return make_controller(setup.plan, setup.kind, setup.period, **options)


def _run(setup: BenchmarkSetup, case: BenchmarkCase, controller: Controller) -> BenchmarkRow:
    plan = setup.plan
    options = dict(case.conditions.plant)
    efforts = [urdf_bound(v) for v in plan.arm.effort_limits[:2].tolist()]
    if "torque_limits" not in options and None not in efforts:
        # the motors saturate at the URDF's effort, whatever their lag and noise make of a
        # command (an actuator that overshoots, k > 1, otherwise oscillates without bound)
        options["torque_limits"] = tuple(efforts)
    plant = make_plant(plan.arm, seed=case.seed, **options)
    result = track(
        plan, setup.initial, controller=controller, control_period=setup.period, dt=setup.dt,
        plant=plant, t_end=plan.duration + setup.settle,
    )  # fmt: skip
    stops = [e for e in result.events if e.kind in STOPS]
    ended = outcome(result.events)
    final = math.nan if ended == "diverged" else result.error_at(plan.duration)
    success = not stops and final <= setup.tolerance
    finite = np.where(np.isfinite(result.tau), np.abs(result.tau), 0.0)
    peaks = finite.max(axis=0).tolist()
    first = stops[0] if stops else None
    limits = plan.arm.effort_limits[:2]
    command = result.tau if result.commanded is None else result.commanded
    ratio = float(np.nanmax(np.abs(command) / limits)) if np.all(np.isfinite(limits)) else math.nan
    speeds = np.abs(np.nan_to_num(result.qd, nan=0.0))
    travel, rest = 0.0, True
    layer = controller.safety
    if ended == "safe_stop" and layer is not None and layer.stop_start is not None:
        k = int(np.searchsorted(result.t, layer.stop_start.time - 1e-9))
        travel = float(np.abs(result.q[k:, :2] - result.q[k, :2]).max())
        rest = bool(np.all(np.abs(result.qd[-1, :2]) < layer.brake.rest_speed))
    elif ended in ("held", "diverged"):
        rest = False
    return BenchmarkRow(
        case, bool(success), float(final), ended, "" if first is None else str(first.kind),
        math.nan if first is None else first.time, float(peaks[0]), float(peaks[1]), ratio,
        float(speeds[:, :2].max()), float(speeds[:, 2].max()), travel, rest,
    )  # fmt: skip
