"""Tracking sweeps (Monte Carlo robustness): a plan tracked on many perturbed plants, and the
success rates by controller and by size of the model error.

Each case draws its own plant (:func:`random_plant_errors`) and starting offset; a chunk builds
one controller per kind and runs its cases through
:func:`~passive_arm.simulation.simulate_batch` (one vectorized loop where the kind allows it, run
by run otherwise: the same events either way), so a row says what ``track`` says of the same run.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from passive_arm._numbers import names, real, whole_number
from passive_arm._sweep_runner import Progress, run_chunks
from passive_arm.controllers import CONTROLLERS, Controller, controllers_for, make_controller
from passive_arm.events import STOPS, EventKind, outcome
from passive_arm.exceptions import InvalidSweepError, UnknownControllerError
from passive_arm.flat import LinkState
from passive_arm.plants import PinocchioPlant, PlantErrors, make_plant
from passive_arm.plants.wrappers import noise_pair
from passive_arm.results import TrackingResult
from passive_arm.simulation import simulate, simulate_batch
from passive_arm.sweeps.table import DEFAULT_CHUNK_SIZE, SweepTable, check_cases
from passive_arm.tracking import initial_joints
from passive_arm.trajectory import Plan, plan_of


def random_plant_errors(
    seed: int,
    runs: int,
    mass_spread: float = 0.1,
    K_spread: float = 0.05,
    damping_max: float = 0.01,
) -> list[tuple[float, float, float, int]]:
    """(mass scale, K scale, passive damping [N m s/rad], noise seed) per run, uniform in
    [1 - mass_spread, 1 + mass_spread], [1 - K_spread, 1 + K_spread] and [0, damping_max]; run i
    has its own generator (spawned from ``seed``), so it does not depend on how many runs there
    are or where they run."""
    runs = whole_number("the number of runs", runs)
    whole_number("the seed", seed, 0)
    for name, value in (("the mass spread", mass_spread), ("the K spread", K_spread)):
        if not (math.isfinite(real(name, value)) and 0.0 <= value < 1.0):
            raise InvalidSweepError(name, value, "in [0, 1) (a relative half-width)")
    if not (math.isfinite(real("damping_max", damping_max)) and damping_max >= 0.0):
        raise InvalidSweepError("damping_max", damping_max, "a finite number >= 0")
    out = []
    for child in np.random.SeedSequence(seed).spawn(runs):
        rng = np.random.default_rng(child)
        mass = rng.uniform(1.0 - mass_spread, 1.0 + mass_spread)
        k = rng.uniform(1.0 - K_spread, 1.0 + K_spread)
        damping = rng.uniform(0.0, damping_max)
        out.append((float(mass), float(k), float(damping), int(rng.integers(2**31))))
    return out


def wilson_interval(successes: int, trials: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (z = 1.96: 95 %) of ``successes`` in
    ``trials``."""
    trials = whole_number("the number of trials", trials)
    successes = whole_number("the number of successes", successes, 0, trials)
    p = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    low = 0.0 if successes == 0 else max(0.0, centre - half)  # exact at the ends
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return low, high


def check_tolerance(tolerance: object) -> float:
    """The distance [m] to the goal CP at T within which a run succeeds: a positive number."""
    value = real("the tolerance", tolerance, "m")
    if not (math.isfinite(value) and value > 0.0):
        raise InvalidSweepError("the tolerance", tolerance, "a positive number of metres")
    return value


@dataclass(frozen=True)
class RobustnessCase:
    """One closed-loop run: the plant's errors (mass and inertia scale, K scale, viscous damping
    on the passive joint [N m s/rad]), the offset (dx, dy) [m] of the initial link-3 base from the
    sweep's start, the controller kind and the seed of the plant's measurement noise."""

    index: int
    run: int
    mass_scale: float
    K_scale: float
    passive_damping: float
    offset_x: float
    offset_y: float
    controller: str
    seed: int

    @property
    def error_size(self) -> float:
        """The size of this plant's model error: max(|mass_scale - 1|, |K_scale - 1|)."""
        return max(abs(self.mass_scale - 1.0), abs(self.K_scale - 1.0))


@dataclass(frozen=True)
class RobustnessRow:
    """What a case's run measured: CP errors at T and the largest [m] (NaN once diverged), the
    run's first event (``end_of_plan`` for a run that tracked to the end, as ``track`` reports
    it) and its time [s], whether a stop (:data:`~passive_arm.events.STOPS`) ended its tracking
    early and how the run ended (:func:`~passive_arm.events.outcome`: tracked, safe_stop, held,
    diverged), the peak applied torques [N m or N] and actuated joint speed [rad/s or m/s];
    ``error`` the class of the error the case raised ("" if none) with its ``message``, the
    measures then NaN."""

    case: RobustnessCase
    final_error: float
    max_error: float
    first_event: str
    first_event_time: float
    stopped: bool
    outcome: str
    peak_tau1: float
    peak_tau2: float
    peak_speed: float
    error: str = ""
    message: str = ""

    def succeeded(self, tolerance: float) -> bool:
        """Within ``tolerance`` [m] of the goal CP at T, without a stop or an error."""
        return not self.error and not self.stopped and self.final_error <= tolerance


def robustness_cases(
    runs: int,
    seed: int = 0,
    *,
    mass_spread: float = 0.1,
    K_spread: float = 0.05,
    damping_max: float = 0.01,
    initial_error: float = 0.0,
    controllers: Sequence[str] = ("flat",),
) -> tuple[RobustnessCase, ...]:
    """``runs`` random plants (:func:`random_plant_errors`), each with an initial offset of
    length ``initial_error`` [m] in a direction of its own, tracked by each of ``controllers``:
    case ``run * len(controllers) + k`` is run ``run`` with controller k."""
    errors = random_plant_errors(seed, runs, mass_spread, K_spread, damping_max)  # checks these
    if not (math.isfinite(real("the initial error", initial_error)) and initial_error >= 0.0):
        raise InvalidSweepError("the initial error", initial_error, "a finite number >= 0")
    controllers = names("controllers", controllers, "('flat', 'robust')")
    for kind in controllers:
        if kind not in CONTROLLERS:
            raise UnknownControllerError(kind, tuple(CONTROLLERS))
    cases: list[RobustnessCase] = []
    for run, (mass, k_scale, damping, noise_seed) in enumerate(errors):
        angle = np.random.default_rng([seed, run, 1]).uniform(0.0, 2.0 * math.pi)
        dx, dy = initial_error * math.cos(angle), initial_error * math.sin(angle)
        for kind in controllers:
            cases.append(
                RobustnessCase(len(cases), run, mass, k_scale, damping, dx, dy, kind, noise_seed)
            )
    return tuple(cases)


@dataclass(frozen=True)
class RobustnessSetup:
    """What every case shares: the plan, the start the offsets are taken from (None: the plan's
    start), the measurement noise (std on positions, on velocities), the control period and RK4
    step [s], and controllers made already."""

    plan: Plan
    start: LinkState | None = None
    noise: tuple[float, float] | None = None
    control_period: float = 1e-3
    dt: float = 1e-3
    built: tuple[Controller, ...] = ()
    """Controllers made already, one per kind, used for that kind's cases (the others are made
    in each chunk)."""


def run_robustness_sweep(
    plan: Plan,
    cases: Sequence[RobustnessCase],
    *,
    start: LinkState | None = None,
    noise: tuple[float, float] | None = None,
    control_period: float = 1e-3,
    dt: float = 1e-3,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    progress: Progress | None = None,
    controllers: Sequence[Controller] = (),
    **where: Any,
) -> SweepTable[RobustnessRow]:
    """Track ``plan`` for every case from ``start`` (default: the plan's start) moved by the
    case's offset; ``controllers`` made already for the plan at ``control_period`` serve their
    kinds' cases (one controller serves many runs: each run resets it); ``where`` is
    ``client=``, ``workers=``, ``scheduler=`` and ``timeout=`` of
    :func:`~passive_arm._sweep_runner.run_chunks` (default: in-process)."""
    noise = noise_pair(noise)
    check_cases(cases, RobustnessCase, "robustness_cases(runs)")
    plan = plan_of(plan)
    built = tuple(controllers_for(plan, list(controllers), control_period).values())
    setup = RobustnessSetup(
        plan, start, noise if noise is not None and any(noise) else None, control_period, dt,
        built,
    )  # fmt: skip
    rows = run_chunks(robustness_chunk, setup, cases, chunk_size, progress, **where)
    return SweepTable(tuple(sorted(rows, key=lambda row: row.case.index)))


def initial_state(setup: RobustnessSetup, case: RobustnessCase) -> LinkState:
    """Where the case's run starts: the sweep's start moved by the case's offset."""
    start = setup.plan.start if setup.start is None else setup.start
    return dataclasses.replace(start, x=start.x + case.offset_x, y=start.y + case.offset_y)


def robustness_chunk(
    setup: RobustnessSetup, cases: Sequence[RobustnessCase]
) -> list[RobustnessRow]:
    """The rows of a chunk: for each controller kind, one controller for all its cases, run as
    one :func:`~passive_arm.simulation.simulate_batch` (or one by one with noisy sensors)."""
    rows: dict[int, RobustnessRow] = {}
    for kind in dict.fromkeys(c.controller for c in cases):
        rows.update(_kind_rows(setup, [c for c in cases if c.controller == kind], kind))
    return [rows[c.index] for c in cases]


def _kind_rows(
    setup: RobustnessSetup, cases: list[RobustnessCase], kind: str
) -> dict[int, RobustnessRow]:
    plan, rows = setup.plan, {}
    made = {c.kind: c for c in setup.built}
    try:
        controller = made.get(kind) or make_controller(plan, kind, setup.control_period)
    except Exception as error:  # a failing case is a row, never a failed sweep
        return {c.index: _error_row(c, error) for c in cases}
    ready, starts = [], []
    for case in cases:
        try:
            starts.append(initial_joints(plan, initial_state(setup, case)))
            ready.append(case)
        except Exception as error:
            rows[case.index] = _error_row(case, error)
    if not ready:
        return rows
    if setup.noise is not None:
        return {
            **rows,
            **{
                c.index: _one_row(setup, controller, c, s)
                for c, s in zip(ready, starts, strict=True)
            },
        }
    try:
        errors = PlantErrors(
            [c.mass_scale for c in ready], [c.K_scale for c in ready],
            [c.passive_damping for c in ready],
        )  # fmt: skip
        plant = PinocchioPlant(plan.arm, errors, threads=1)
        with np.errstate(divide="ignore", invalid="ignore"):  # a blown-up run is its own row
            result = simulate_batch(
                controller, np.array([s[0] for s in starts]), np.array([s[1] for s in starts]),
                plan.duration, plant, dt=setup.dt,
            )  # fmt: skip
    except Exception:  # each case alone, so that only the faulty one is an error row
        one = {
            c.index: _one_row(setup, controller, c, s) for c, s in zip(ready, starts, strict=True)
        }
        return {**rows, **one}
    for b, case in enumerate(ready):
        rows[case.index] = _row(case, result.run(b), plan)
    return rows


def _one_row(
    setup: RobustnessSetup, controller: Controller, case: RobustnessCase, start: tuple[Any, Any]
) -> RobustnessRow:
    plan = setup.plan
    try:
        plant = make_plant(
            plan.arm, mass_scale=case.mass_scale, K_scale=case.K_scale,
            passive_damping=case.passive_damping, noise=setup.noise, seed=case.seed,
        )  # fmt: skip
        result = simulate(
            controller.copy_for_run(), start[0], start[1], plan.duration, plant, dt=setup.dt
        )
    except Exception as error:  # a failing case is a row, never a failed sweep
        return _error_row(case, error)
    return _row(case, result, plan)


def _row(case: RobustnessCase, result: TrackingResult, plan: Plan) -> RobustnessRow:
    """The row of one run's result; a diverged run has no CP error (NaN)."""
    events = result.events
    first = events[0] if events else None
    stopped = any(e.kind in STOPS for e in events)
    diverged = any(e.kind == EventKind.DIVERGED for e in events)
    norm = np.linalg.norm(result.cp_error, axis=1)
    finite = np.where(np.isfinite(result.tau), np.abs(result.tau), -math.inf)
    peaks = [math.nan if p < 0 else p for p in finite.max(axis=0, initial=-math.inf).tolist()]
    speeds = np.abs(result.qd[:, :2])
    speed = float(np.max(speeds[np.isfinite(speeds)], initial=math.nan))
    return RobustnessRow(
        case,
        math.nan if diverged else result.error_at(plan.duration),
        math.nan if diverged else float(np.nanmax(norm)),
        "none" if first is None else str(first.kind),
        math.nan if first is None else first.time,
        stopped,
        outcome(events),
        float(peaks[0]),
        float(peaks[1]),
        speed,
    )


def _error_row(case: RobustnessCase, error: Exception) -> RobustnessRow:
    nan = math.nan
    return RobustnessRow(
        case, nan, nan, "error", nan, True, "error", nan, nan, nan, type(error).__name__,
        str(error),
    )  # fmt: skip
