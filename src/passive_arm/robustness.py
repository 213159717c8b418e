"""The robustness scenarios: plants that differ from the controller's model, and the table of
what tracking does on them.

The controller keeps the nominal :class:`~passive_arm.model.Arm`; each scenario's plant
(:mod:`passive_arm.plants`) has scaled masses and inertias, a different K, friction on the
passive joint, measurement noise or torque limits.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from passive_arm import plants
from passive_arm.events import Event
from passive_arm.flat import LinkState
from passive_arm.model import Arm, _build_arm
from passive_arm.plants import Engine, Plant
from passive_arm.tracking import track
from passive_arm.trajectory import Plan


def perturbed_arm(arm: Arm, mass_scale: float = 1.0, K_scale: float = 1.0) -> Arm:
    """A copy of ``arm`` with every link's mass and inertia times ``mass_scale`` and the passive
    link's inertia about its joint changed so that K becomes ``K_scale`` times K (m3, d3 kept)."""
    if not (mass_scale > 0.0 and K_scale > 0.0):
        raise ValueError(f"scales must be positive, got mass {mass_scale}, K {K_scale}")
    model = pin.Model(arm.model)
    for joint_id in range(1, model.njoints):
        inertia = model.inertias[joint_id]
        model.inertias[joint_id] = pin.Inertia(
            mass_scale * inertia.mass, inertia.lever, mass_scale * inertia.inertia
        )
    passive_id = arm.passive_joint_id
    inertia = model.inertias[passive_id]
    m3, d3 = inertia.mass, arm.d3
    about_joint = arm.K * m3 * d3  # I3 + m3 d3^2
    new_I3 = K_scale * about_joint - m3 * d3**2
    if new_I3 <= 0.0:
        raise ValueError(f"K x {K_scale} would need a negative inertia I3 = {new_I3:.3g} kg m^2")
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    axis = np.asarray(pin.getJointJacobian(model, data, passive_id, pin.LOCAL))[3:, -1]
    axis = axis / np.linalg.norm(axis)
    change = (new_I3 - mass_scale * arm.I3) * np.outer(axis, axis)
    rotational = np.asarray(inertia.inertia) + change
    model.inertias[passive_id] = pin.Inertia(inertia.mass, inertia.lever, rotational)
    efforts = tuple(float(e) for e in arm.effort_limits)
    perturbed = _build_arm(f"{arm.name}-perturbed", arm.urdf_path, model, arm.joint_names, efforts)
    return dataclasses.replace(perturbed, locked=arm.locked, missing_meshes=arm.missing_meshes)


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
    with plants of ``engine``.

    The torque-limit scenario clips the actuated torques at 80 % of those peaks.
    """
    limits = 0.8 * np.abs(np.asarray(peak_torques, dtype=float))
    make_plant = functools.partial(plants.make_plant, engine=engine)
    return (
        Scenario("exact", "plant = controller's model", make_plant(arm)),
        Scenario(
            "mass +10%", "every link's mass and inertia x 1.1", make_plant(arm, mass_scale=1.1)
        ),
        Scenario(
            "K +5%",
            "passive link inertia about its joint x 1.05, so K x 1.05",
            make_plant(arm, K_scale=1.05),
        ),
        Scenario(
            "passive friction",
            "viscous friction 0.01 N m s/rad on the passive joint",
            make_plant(arm, passive_friction=0.01),
        ),
        Scenario(
            "noise",
            "Gaussian measurement noise, 1e-5 on positions and 1e-4 on velocities (SI)",
            make_plant(arm, noise=(1e-5, 1e-4)),
        ),
        Scenario(
            "torque limits",
            f"actuated torques clipped at 80 % of the plan's peaks, {np.round(limits, 1).tolist()}",
            make_plant(arm, torque_limits=(float(limits[0]), float(limits[1]))),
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
    engine: Engine = "pinocchio",
) -> tuple[ScenarioResult, ...]:
    """Track ``plan`` from ``initial`` on every scenario of :func:`robustness_scenarios`."""
    peaks = np.abs(plan.torques(plan.times(2001))[:, :2]).max(axis=0)
    rows = []
    for scenario in robustness_scenarios(plan.arm, peaks, engine):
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
