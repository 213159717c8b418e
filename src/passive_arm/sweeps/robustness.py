"""Monte Carlo robustness sweeps: a plan tracked on many perturbed plants from perturbed starts,
and the success rates by controller and by size of the model error."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from passive_arm._numbers import names, real, whole_number
from passive_arm._sweep_runner import Progress, run_chunks
from passive_arm.batch import simulate_batch
from passive_arm.controllers import CONTROLLERS
from passive_arm.events import EventKind
from passive_arm.exceptions import (
    InvalidSweepError,
    UnknownControllerError,
)
from passive_arm.flat import LinkState
from passive_arm.plants import make_plant
from passive_arm.plants.wrappers import noise_pair
from passive_arm.robustness import check_tolerance, random_plant_errors, wilson_interval
from passive_arm.sweeps.table import DEFAULT_CHUNK_SIZE, SweepTable, check_cases
from passive_arm.tracking import initial_joints, track
from passive_arm.trajectory import Plan, plan_of

STOPS = (EventKind.SINGULARITY, EventKind.DIVERGED)


@dataclass(frozen=True)
class RobustnessCase:
    """One closed-loop run: the plant's errors (mass and inertia scale, K scale, viscous friction
    on the passive joint [N m s/rad]), the offset (dx, dy) [m] of the initial link-3 base from the
    plan's start, the controller kind and the seed of the plant's measurement noise."""

    index: int
    run: int
    mass_scale: float
    K_scale: float
    friction: float
    initial_offset: tuple[float, float]
    controller: str
    seed: int


@dataclass(frozen=True)
class RobustnessRow:
    """What a robustness case measured: CP errors at T and the largest [m], the first stop
    (singularity or divergence; "none") and its time [s]; ``error`` is the class of the error the
    case raised ("" if none) with its ``message``, the measures then NaN. A diverged run's errors
    are NaN; its time is where the state blew up (in a batch: the first sample whose CP error is
    not finite)."""

    index: int
    run: int
    mass_scale: float
    K_scale: float
    friction: float
    offset_x: float
    offset_y: float
    controller: str
    seed: int
    final_error: float
    max_error: float
    first_event: str
    first_event_time: float
    error: str = ""
    message: str = ""

    def succeeded(self, tolerance: float) -> bool:
        """Within ``tolerance`` [m] of the goal CP at T, without a stop or an error."""
        return not self.error and self.first_event == "none" and self.final_error <= tolerance

    @property
    def error_size(self) -> float:
        """The size of this plant's model error: max(|mass_scale - 1|, |K_scale - 1|)."""
        return max(abs(self.mass_scale - 1.0), abs(self.K_scale - 1.0))


def robustness_cases(
    runs: int,
    seed: int = 0,
    mass_error: float = 0.1,
    K_error: float = 0.05,
    friction_max: float = 0.01,
    initial_error: float = 0.0,
    controllers: Sequence[str] = ("flat",),
) -> tuple[RobustnessCase, ...]:
    """``runs`` random plants (:func:`~passive_arm.robustness.random_plant_errors`), each with an
    initial offset of length ``initial_error`` [m] in a direction of its own, tracked by each of
    ``controllers``: case ``run * len(controllers) + k`` is run ``run`` with controller k."""
    if isinstance(runs, bool) or not isinstance(runs, int) or runs <= 0:
        raise InvalidSweepError("the number of runs", runs, "a positive whole number")
    errors = random_plant_errors(seed, runs, mass_error, K_error, friction_max)  # checks these
    if not (math.isfinite(real("the initial error", initial_error)) and initial_error >= 0.0):
        raise InvalidSweepError("the initial error", initial_error, "a finite number >= 0")
    controllers = names("controllers", controllers, "('flat', 'robust')")
    for kind in controllers:
        if kind not in CONTROLLERS:
            raise UnknownControllerError(kind, tuple(CONTROLLERS))
    cases: list[RobustnessCase] = []
    for run, (mass, k_scale, friction, noise_seed) in enumerate(errors):
        angle = np.random.default_rng([seed, run, 1]).uniform(0.0, 2.0 * math.pi)
        offset = (initial_error * math.cos(angle), initial_error * math.sin(angle))
        for kind in controllers:
            index = len(cases)
            cases.append(
                RobustnessCase(index, run, mass, k_scale, friction, offset, kind, noise_seed)
            )
    return tuple(cases)


@dataclass(frozen=True)
class RobustnessSetup:
    """What every robustness case shares: the plan, the measurement noise (std on positions,
    on velocities), the control period and RK4 step [s]."""

    plan: Plan
    noise: tuple[float, float] | None = None
    control_period: float = 1e-3
    dt: float = 1e-3


def run_robustness_sweep(
    plan: Plan,
    cases: Sequence[RobustnessCase],
    noise: tuple[float, float] | None = None,
    control_period: float = 1e-3,
    dt: float = 1e-3,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    progress: Progress | None = None,
    **where: Any,
) -> SweepTable[RobustnessRow]:
    """Track ``plan`` for every case; ``where`` is ``client=``, ``workers=``, ``scheduler=``
    and ``timeout=`` of :func:`~passive_arm._sweep_runner.run_chunks` (default: in-process)."""
    noise = noise_pair(noise)
    check_cases(cases, RobustnessCase, "robustness_cases(runs)")
    setup = RobustnessSetup(plan_of(plan), noise if noise is not None and any(noise) else None,
                            control_period, dt)  # fmt: skip
    rows = run_chunks(robustness_chunk, setup, cases, chunk_size, progress, **where)
    return SweepTable(tuple(sorted(rows, key=lambda row: row.index)))


def robustness_chunk(
    setup: RobustnessSetup, cases: Sequence[RobustnessCase]
) -> list[RobustnessRow]:
    """The rows of a chunk: its batchable cases (flat, no noise) in one batch, the others one by
    one."""
    batchable = [c for c in cases if c.controller == "flat" and setup.noise is None]
    rows = _batch_rows(setup, batchable) if batchable else {}
    for case in cases:
        if case.index not in rows:
            rows[case.index] = _single_row(setup, case)
    return [rows[c.index] for c in cases]


def initial_state(plan: Plan, case: RobustnessCase) -> LinkState:
    """Where the case's run starts: the plan's start moved by the case's offset."""
    dx, dy = case.initial_offset
    return dataclasses.replace(plan.start, x=plan.start.x + dx, y=plan.start.y + dy)


def _single_row(setup: RobustnessSetup, case: RobustnessCase) -> RobustnessRow:
    plan = setup.plan
    try:
        plant = make_plant(
            plan.arm, mass_scale=case.mass_scale, K_scale=case.K_scale,
            passive_damping=case.friction, noise=setup.noise, seed=case.seed,
        )  # fmt: skip
        result = track(
            plan, initial_state(plan, case), controller=case.controller,
            control_period=setup.control_period, dt=setup.dt, plant=plant,
        )  # fmt: skip
    except Exception as error:  # a failing case is a row, never a failed sweep
        return _error_row(case, error)
    stops = [e for e in result.events if e.kind in STOPS]
    norm = np.linalg.norm(result.cp_error, axis=1)
    return _row(
        case,
        result.error_at(plan.duration),
        float(norm.max()),
        str(stops[0].kind) if stops else "none",
        stops[0].time if stops else math.nan,
    )


def _batch_rows(
    setup: RobustnessSetup, cases: Sequence[RobustnessCase]
) -> dict[int, RobustnessRow]:
    """One :func:`simulate_batch` over the cases whose initial state is valid; if the batch
    itself raises, each of its cases runs alone so that only the faulty one is an error row."""
    plan, rows, ready = setup.plan, {}, []
    starts = []
    for case in cases:
        try:
            starts.append(initial_joints(plan, initial_state(plan, case)))
            ready.append(case)
        except Exception as error:
            rows[case.index] = _error_row(case, error)
    if not ready:
        return rows
    try:
        with np.errstate(divide="ignore", invalid="ignore"):  # a blown-up run is its own row
            result = simulate_batch(
                plan, np.array([s[0] for s in starts]), np.array([s[1] for s in starts]),
                plan.xi[0], 0.0, mass_scale=[c.mass_scale for c in ready],
                K_scale=[c.K_scale for c in ready], passive_friction=[c.friction for c in ready],
                dt=setup.dt, control_period=setup.control_period, threads=1,
            )  # fmt: skip
    except Exception:
        return {**rows, **{c.index: _single_row(setup, c) for c in ready}}
    final = result.error_at(plan.duration)
    norm = np.linalg.norm(result.cp_error, axis=-1)
    for b, case in enumerate(ready):
        blown = ~np.isfinite(norm[:, b])
        if blown.any():
            event, time = str(EventKind.DIVERGED), float(result.t[np.argmax(blown)])
        elif result.singular[b]:
            event, time = str(EventKind.SINGULARITY), float(result.singular_time[b])
        else:
            event, time = "none", math.nan
        rows[case.index] = _row(case, float(final[b]), float(np.max(norm[:, b])), event, time)
    return rows


def _row(
    case: RobustnessCase, final: float, largest: float, event: str, time: float
) -> RobustnessRow:
    """The row of a run; a diverged one has no CP error (NaN) whichever loop ran it."""
    if event == EventKind.DIVERGED:
        final = largest = math.nan
    dx, dy = case.initial_offset
    return RobustnessRow(
        case.index, case.run, case.mass_scale, case.K_scale, case.friction, dx, dy,
        case.controller, case.seed, final, largest, event, time,
    )  # fmt: skip


def _error_row(case: RobustnessCase, error: Exception) -> RobustnessRow:
    row = _row(case, math.nan, math.nan, "error", math.nan)
    return dataclasses.replace(row, error=type(error).__name__, message=str(error))


@dataclass(frozen=True)
class ControllerSummary:
    """A controller's success rate within ``tolerance`` [m] with its Wilson 95 % interval, and
    its worst rows (largest CP error at T, errors first)."""

    controller: str
    tolerance: float
    runs: int
    successes: int
    interval: tuple[float, float]
    worst: tuple[RobustnessRow, ...]

    def lines(self) -> list[str]:
        low, high = self.interval
        out = [
            f"{self.controller}: {self.successes}/{self.runs} runs within "
            f"{100 * self.tolerance:g} cm of the goal CP at T without a stop "
            f"({100 * self.successes / self.runs:.1f} %, 95 % interval {100 * low:.1f} to "
            f"{100 * high:.1f} %)"
        ]
        for row in self.worst:
            what = f"{row.error}: {row.message}" if row.error else (
                f"CP error at T {row.final_error:.3g} m, first event {row.first_event}"
            )  # fmt: skip
            out.append(
                f"  worst: run {row.run} (mass x{row.mass_scale:.3f}, K x{row.K_scale:.3f}, "
                f"friction {row.friction:.3g}): {what}"
            )
        return out


def summarize_robustness(
    table: SweepTable[RobustnessRow], tolerance: float = 0.01, worst: int = 3
) -> tuple[ControllerSummary, ...]:
    """One :class:`ControllerSummary` per controller of ``table``, in order of appearance."""
    tolerance = check_tolerance(tolerance)
    kinds = list(dict.fromkeys(row.controller for row in table.rows))
    out = []
    for kind in kinds:
        rows = [row for row in table.rows if row.controller == kind]
        successes = sum(row.succeeded(tolerance) for row in rows)
        ranked = sorted(rows, key=_badness, reverse=True)[:worst]
        out.append(
            ControllerSummary(
                kind, tolerance, len(rows), successes, wilson_interval(successes, len(rows)),
                tuple(ranked),
            )
        )  # fmt: skip
    return tuple(out)


def _badness(row: RobustnessRow) -> float:
    return math.inf if row.error or not math.isfinite(row.final_error) else row.final_error


SuccessCurve = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def success_by_error_size(
    table: SweepTable[RobustnessRow], controller: str, bins: int = 5, tolerance: float = 0.01
) -> SuccessCurve:
    """The success rate of ``controller`` against the size of the model error
    (:attr:`RobustnessRow.error_size`) in ``bins`` equal bins: (centres, rates, low, high) with
    the Wilson 95 % interval; empty bins are left out."""
    tolerance = check_tolerance(tolerance)
    bins = whole_number("the number of bins", bins)
    rows = [row for row in table.rows if row.controller == controller]
    sizes = np.array([row.error_size for row in rows])
    edges = np.linspace(0.0, max(float(sizes.max(initial=0.0)), 1e-12), bins + 1)
    which = np.clip(np.searchsorted(edges, sizes, side="right") - 1, 0, bins - 1)
    centres, rates, lows, highs = [], [], [], []
    for k in range(bins):
        members = [row for row, b in zip(rows, which, strict=True) if b == k]
        if not members:
            continue
        successes = sum(row.succeeded(tolerance) for row in members)
        low, high = wilson_interval(successes, len(members))
        centres.append(0.5 * (edges[k] + edges[k + 1]))
        rates.append(successes / len(members))
        lows.append(low)
        highs.append(high)
    return np.array(centres), np.array(rates), np.array(lows), np.array(highs)
