"""The robustness scenarios: plants that differ from the controller's model, and the table of
what tracking does on them.

The controller keeps the nominal :class:`~passive_arm.model.Arm`; each scenario's plant
(:mod:`passive_arm.plants`) has scaled masses and inertias, a different K, friction on the
passive joint, measurement noise or torque limits.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from passive_arm import plants
from passive_arm._numbers import FRACTION, callback, names, real, vector, whole_number
from passive_arm.events import Event, EventKind
from passive_arm.exceptions import InvalidSweepError, UnknownChoiceError
from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.plants import Engine, Plant
from passive_arm.plants.wrappers import noise_pair
from passive_arm.tracking import track
from passive_arm.trajectory import Plan, plan_of


@dataclass(frozen=True)
class Scenario:
    """A named plant for the robustness table."""

    name: str
    description: str
    plant: Plant


def robustness_scenarios(
    arm: Arm, peak_torques: ArrayLike, engine: Engine = "pinocchio"
) -> tuple[Scenario, ...]:
    """The scenarios of the robustness table for ``arm``, whose plan peaks at ``peak_torques``,
    with plants of ``engine``: each model error alone, then all of them at once.

    The torque-limit scenario clips the actuated torques at 80 % of those peaks.
    """
    peaks = vector("peak_torques", peak_torques, 2, "the peaks of |tau1|, |tau2| [N m or N]")
    limits = 0.8 * np.abs(peaks)
    make = functools.partial(plants.make_plant, arm, engine=engine)
    noise = (1e-5, 1e-4)
    return (
        Scenario("exact", "plant = controller's model", make()),
        Scenario("mass x1.1", "every link's mass and inertia x 1.1", make(mass_scale=1.1)),
        Scenario("mass x0.9", "every link's mass and inertia x 0.9", make(mass_scale=0.9)),
        Scenario("K x1.05", "passive link's inertia about its joint: K x 1.05", make(K_scale=1.05)),
        Scenario("K x0.95", "passive link's inertia about its joint: K x 0.95", make(K_scale=0.95)),
        Scenario(
            "passive friction",
            "viscous friction 0.01 N m s/rad on the passive joint",
            make(passive_damping=0.01),
        ),
        Scenario(
            "noise",
            "Gaussian measurement noise, 1e-5 on positions and 1e-4 on velocities (SI)",
            make(noise=noise),
        ),
        Scenario(
            "torque limits",
            f"actuated torques clipped at 80 % of the plan's peaks, {np.round(limits, 1).tolist()}",
            make(torque_limits=(float(limits[0]), float(limits[1]))),
        ),
        Scenario(
            "combination",
            "mass x 1.1, K x 1.05, friction 0.01 N m s/rad, noise",
            make(mass_scale=1.1, K_scale=1.05, passive_damping=0.01, noise=noise),
        ),
    )


@dataclass(frozen=True)
class ScenarioResult:
    """One row of the robustness table: the scenario, the controller and what its run measured:
    CP errors (of the controller's model, the one the goal is stated in) at T and the largest
    [m], the events, the peak applied torques (2,) [N m or N]."""

    scenario: Scenario
    controller: str
    final_error: float
    max_error: float
    events: tuple[Event, ...]
    peak_torques: tuple[float, float]

    @property
    def stopped(self) -> bool:
        """Whether the controller stopped tracking before T (singularity) or the run blew up."""
        return any(e.kind in (EventKind.SINGULARITY, EventKind.DIVERGED) for e in self.events)

    def markdown_row(self) -> str:
        """The row as Markdown."""
        first = self.events[0] if self.events else None
        event = "none" if first is None else f"{first.kind} at t = {first.time:.3f} s"
        tau1, tau2 = self.peak_torques
        return (
            f"| {self.scenario.name} | {self.controller} | {self.final_error:.3g} | "
            f"{self.max_error:.3g} | {event} | {tau1:.4g}, {tau2:.4g} |"
        )


MARKDOWN_HEADER = (
    "| scenario | controller | CP error at T [m] | largest [m] | first event | peak tau1, tau2 |\n"
    "|---|---|---|---|---|---|"
)


def run_robustness(
    plan: Plan,
    initial: LinkState,
    controllers: Sequence[str] = ("flat",),
    dt: float = 1e-3,
    control_period: float = 1e-3,
    engine: Engine = "pinocchio",
    scenarios: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[ScenarioResult, ...]:
    """Track ``plan`` from ``initial`` with each of ``controllers`` (kinds of
    :data:`~passive_arm.controllers.CONTROLLERS`) on every scenario of
    :func:`robustness_scenarios` (or those named in ``scenarios``), sampled at
    ``control_period`` [s], RK4 at ``dt`` [s]; ``progress`` gets a line before each run."""
    plan, kinds = plan_of(plan), names("controllers", controllers, "('flat', 'robust')")
    callback("progress", progress, "a line of text per run")
    peaks = np.abs(plan.torques(plan.times(2001))[:, :2]).max(axis=0)
    chosen = robustness_scenarios(plan.arm, peaks, engine)
    if scenarios is not None:
        wanted = names("scenarios", scenarios, "('exact', 'noise')")
        known = [s.name for s in chosen]
        unknown = [n for n in wanted if n not in known]
        if unknown:
            raise UnknownChoiceError("scenario", unknown[0], known)
        chosen = tuple(s for s in chosen if s.name in wanted)
    rows = []
    for scenario in chosen:
        for kind in kinds:
            if progress is not None:
                progress(f"scenario '{scenario.name}' ({scenario.description}), {kind}")
            result = track(
                plan, initial, controller=kind, dt=dt, control_period=control_period,
                plant=scenario.plant,
            )  # fmt: skip
            norm = np.linalg.norm(result.cp_error, axis=1)
            peak = np.abs(result.tau).max(axis=0)
            rows.append(
                ScenarioResult(
                    scenario,
                    kind,
                    result.error_at(plan.duration),
                    float(norm.max()),
                    result.events,
                    (float(peak[0]), float(peak[1])),
                )
            )
    return tuple(rows)


@dataclass(frozen=True)
class MonteCarloRun:
    """One random plant of a Monte Carlo study and what tracking did on it."""

    run: int
    mass_scale: float
    K_scale: float
    friction: float
    final_error: float
    max_error: float
    stopped: bool
    first_event: str
    first_event_time: float

    def succeeded(self, tolerance: float) -> bool:
        """Within ``tolerance`` [m] of the goal CP at T, without a stop."""
        return not self.stopped and self.final_error <= tolerance


@dataclass(frozen=True)
class MonteCarloResult:
    """A Monte Carlo study of one controller: its runs and the success rate within
    ``tolerance`` [m] at T, with a Wilson 95 % confidence interval."""

    controller: str
    tolerance: float
    runs: tuple[MonteCarloRun, ...]

    @property
    def successes(self) -> int:
        return sum(r.succeeded(self.tolerance) for r in self.runs)

    @property
    def rate(self) -> float:
        return self.successes / len(self.runs)

    @property
    def interval(self) -> tuple[float, float]:
        """Wilson score interval of the success rate at 95 % confidence."""
        return wilson_interval(self.successes, len(self.runs))

    def summary(self) -> str:
        low, high = self.interval
        return (
            f"{self.controller}: {self.successes}/{len(self.runs)} runs within "
            f"{100 * self.tolerance:g} cm of the goal CP at T without a stop "
            f"({100 * self.rate:.1f} %, 95 % interval {100 * low:.1f} to {100 * high:.1f} %)"
        )


def check_tolerance(tolerance: object) -> float:
    """The distance [m] to the goal CP at T within which a run succeeds: a positive number."""
    value = real("the tolerance", tolerance, "m")
    if not (math.isfinite(value) and value > 0.0):
        raise InvalidSweepError("the tolerance", tolerance, "a positive number of metres")
    return value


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


def random_plant_errors(
    seed: int, runs: int, mass_error: float = 0.1, K_error: float = 0.05, friction_max: float = 0.01
) -> list[tuple[float, float, float, int]]:
    """(mass scale, K scale, friction [N m s/rad], noise seed) per run, uniform in
    [1 - mass_error, 1 + mass_error], [1 - K_error, 1 + K_error] and [0, friction_max]; run i
    has its own generator (spawned from ``seed``), so it does not depend on how many runs there
    are or where they run."""
    runs = whole_number("the number of runs", runs)
    whole_number("the seed", seed, 0)
    for name, value in (("the mass error", mass_error), ("the K error", K_error)):
        if not (math.isfinite(real(name, value)) and 0.0 <= value < 1.0):
            raise InvalidSweepError(name, value, "in [0, 1) (a relative error)")
    if not (math.isfinite(real("friction_max", friction_max)) and friction_max >= 0.0):
        raise InvalidSweepError("friction_max", friction_max, "a finite number >= 0")
    out = []
    for child in np.random.SeedSequence(seed).spawn(runs):
        rng = np.random.default_rng(child)
        mass = rng.uniform(1.0 - mass_error, 1.0 + mass_error)
        k = rng.uniform(1.0 - K_error, 1.0 + K_error)
        friction = rng.uniform(0.0, friction_max)
        out.append((float(mass), float(k), float(friction), int(rng.integers(2**31))))
    return out


def monte_carlo(
    plan: Plan,
    initial: LinkState,
    controller: str = "flat",
    runs: int = 100,
    seed: int = 0,
    mass_error: float = 0.1,
    K_error: float = 0.05,
    friction_max: float = 0.01,
    noise: tuple[float, float] | None = (1e-5, 1e-4),
    tolerance: float = 0.01,
    control_period: float = 1e-3,
    dt: float = 1e-3,
    progress: Callable[[float], None] | None = None,
) -> MonteCarloResult:
    """Track ``plan`` from ``initial`` on ``runs`` random plants (see
    :func:`random_plant_errors`) with measurement ``noise``, sampled at ``control_period`` [s].

    A run succeeds when it ends within ``tolerance`` [m] of the goal CP at T without a stop.
    """
    plan = plan_of(plan)
    callback("progress", progress, FRACTION)
    runs = whole_number("the number of runs", runs)
    tolerance = check_tolerance(tolerance)
    noise = noise_pair(noise)
    rows = []
    for k, (mass, K_scale, friction, noise_seed) in enumerate(
        random_plant_errors(seed, runs, mass_error, K_error, friction_max)
    ):
        plant = plants.make_plant(
            plan.arm, mass_scale=mass, K_scale=K_scale, passive_damping=friction, noise=noise,
            seed=noise_seed,
        )  # fmt: skip
        result = track(
            plan, initial, controller=controller, control_period=control_period, dt=dt,
            plant=plant,
        )  # fmt: skip
        norm = np.linalg.norm(result.cp_error, axis=1)
        stops = [e for e in result.events if e.kind in (EventKind.SINGULARITY, EventKind.DIVERGED)]
        first = stops[0] if stops else None
        run = MonteCarloRun(
            run=k,
            mass_scale=mass,
            K_scale=K_scale,
            friction=friction,
            final_error=result.error_at(plan.duration),
            max_error=float(norm.max()),
            stopped=first is not None,
            first_event="none" if first is None else str(first.kind),
            first_event_time=math.nan if first is None else first.time,
        )
        rows.append(run)
        if progress is not None:
            progress((k + 1) / runs)
    return MonteCarloResult(controller, tolerance, tuple(rows))
