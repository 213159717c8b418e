"""The robustness scenario table: plants that differ from the controller's model, one error at a
time and all together, and what each controller does on them.

The controller keeps the nominal :class:`~passive_arm.model.Arm`; each scenario's plant
(:mod:`passive_arm.plants`) has scaled masses and inertias, a different K, damping on the
passive joint, measurement noise or torque limits.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from passive_arm import plants
from passive_arm._numbers import callback, names, vector
from passive_arm.controllers import Controller, controllers_for
from passive_arm.events import STOPS, Event
from passive_arm.exceptions import UnknownChoiceError
from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.plants import Engine, Plant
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
            "passive damping",
            "viscous friction (damping) 0.01 N m s/rad on the passive joint",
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
            "mass x 1.1, K x 1.05, passive damping 0.01 N m s/rad, noise",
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
        """Whether the controller stopped tracking before T (a stop event,
        :data:`~passive_arm.events.STOPS`)."""
        return any(e.kind in STOPS for e in self.events)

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
    controllers: Sequence[str | Controller] = ("flat",),
    dt: float = 1e-3,
    control_period: float = 1e-3,
    engine: Engine = "pinocchio",
    scenarios: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[ScenarioResult, ...]:
    """Track ``plan`` from ``initial`` with each of ``controllers`` (kinds of
    :data:`~passive_arm.controllers.CONTROLLERS`, or controllers built for ``plan`` at
    ``control_period``, reused as they are) on every scenario of
    :func:`robustness_scenarios` (or those named in ``scenarios``), sampled at
    ``control_period`` [s], RK4 at ``dt`` [s]; ``progress`` gets a line before each run."""
    plan = plan_of(plan)
    built = controllers_for(plan, controllers, control_period)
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
        for kind in built:
            if progress is not None:
                progress(f"scenario '{scenario.name}' ({scenario.description}), {kind}")
            result = track(
                plan, initial, controller=built[kind], dt=dt, control_period=control_period,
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
