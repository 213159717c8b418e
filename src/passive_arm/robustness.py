"""Plants that differ from the controller's model, and the robustness scenarios run on them.

The controller keeps the nominal :class:`~passive_arm.model.Arm`; the plant of
:func:`~passive_arm.simulation.simulate` gets a perturbed copy of the Pinocchio model (scaled
masses and inertias, a different K), friction on the passive joint, measurement noise or torque
limits.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.simulation import Event, Plant
from passive_arm.tracking import track
from passive_arm.trajectory import Plan


def perturbed_arm(arm: Arm, mass_scale: float = 1.0, K_scale: float = 1.0) -> Arm:
    """``arm`` with scaled masses and K: see :meth:`~passive_arm.model.Arm.perturbed`."""
    return arm.perturbed(mass_scale, K_scale)


@dataclass(frozen=True)
class Scenario:
    """A named plant for the robustness table."""

    name: str
    description: str
    plant: Plant


def robustness_scenarios(arm: Arm, peak_torques: ArrayLike) -> tuple[Scenario, ...]:
    """The scenarios of the robustness table for ``arm``, whose plan peaks at ``peak_torques``.

    The torque-limit scenario clips the actuated torques at 80 % of those peaks.
    """
    limits = 0.8 * np.abs(np.asarray(peak_torques, dtype=float))
    return (
        Scenario("exact", "plant = controller's model", Plant()),
        Scenario(
            "mass +10%", "every link's mass and inertia x 1.1", Plant(perturbed_arm(arm, 1.1))
        ),
        Scenario(
            "K +5%",
            "passive link inertia about its joint x 1.05, so K x 1.05",
            Plant(perturbed_arm(arm, 1.0, 1.05)),
        ),
        Scenario(
            "passive friction",
            "viscous friction 0.01 N m s/rad on the passive joint",
            Plant(passive_friction=0.01),
        ),
        Scenario(
            "noise",
            "Gaussian measurement noise, 1e-5 on positions and 1e-4 on velocities (SI)",
            Plant(position_noise=1e-5, velocity_noise=1e-4),
        ),
        Scenario(
            "torque limits",
            f"actuated torques clipped at 80 % of the plan's peaks, {np.round(limits, 1).tolist()}",
            Plant(torque_limits=(float(limits[0]), float(limits[1]))),
        ),
    )


@dataclass(frozen=True)
class ScenarioResult:
    """One row of the robustness table: the scenario and what its run measured."""

    scenario: Scenario
    initial_error: float
    final_error: float
    max_error: float
    events: tuple[Event, ...]

    def markdown_row(self) -> str:
        """The row as Markdown: name, description, errors [m], first event."""
        first = self.events[0] if self.events else None
        event = "none" if first is None else f"{first.kind} at t = {first.time:.3f} s"
        return (
            f"| {self.scenario.name} | {self.scenario.description} | {self.initial_error:.3g} | "
            f"{self.final_error:.3g} | {self.max_error:.3g} | {event} |"
        )


MARKDOWN_HEADER = (
    "| scenario | plant | CP error at t = 0 [m] | at the end [m] | largest [m] | first event |\n"
    "|---|---|---|---|---|---|"
)


def run_robustness(
    plan: Plan,
    initial: LinkState,
    dt: float = 1e-3,
    control_period: float | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[ScenarioResult, ...]:
    """Track ``plan`` from ``initial`` on every scenario of :func:`robustness_scenarios`."""
    peaks = np.abs(plan.torques(plan.times(2001))[:, :2]).max(axis=0)
    rows = []
    for scenario in robustness_scenarios(plan.arm, peaks):
        if progress is not None:
            progress(f"scenario '{scenario.name}': {scenario.description}")
        result = track(plan, initial, dt=dt, control_period=control_period, plant=scenario.plant)
        norm = np.linalg.norm(result.cp_error, axis=1)
        rows.append(
            ScenarioResult(
                scenario, float(norm[0]), float(norm[-1]), float(norm.max()), result.events
            )
        )
    return tuple(rows)
