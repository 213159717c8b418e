"""The comparison table: passive-arm's planners and the baselines on the same tasks."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from passive_arm.baselines.arai import arai_plan
from passive_arm.model import Arm
from passive_arm.optimize import optimize_compensator
from passive_arm.planner import default_xi
from passive_arm.tasks import MotionTask


@dataclass(frozen=True)
class Comparison:
    """One planner on one task: duration [s], peak and RMS actuated torques, intermediate stops,
    planning time [s], and the largest passive torque (its physics check) [N m]."""

    planner: str
    task: str
    duration: float
    peak_torque: np.ndarray
    rms_torque: np.ndarray
    stops: int
    planning_time: float
    passive_torque: float

    def markdown_row(self) -> str:
        """The row as Markdown."""
        peak = ", ".join(f"{v:.1f}" for v in self.peak_torque)
        rms = ", ".join(f"{v:.1f}" for v in self.rms_torque)
        return (
            f"| {self.task} | {self.planner} | {self.duration:g} | {peak} | {rms} | {self.stops} "
            f"| {self.planning_time:.3g} | {self.passive_torque:.1e} |"
        )


HEADER = (
    "| task | planner | T [s] | peak \\|τ₁\\|, \\|τ₂\\| [N m] | RMS τ₁, τ₂ [N m] | stops "
    "| planning [s] | max \\|τ₃\\| [N m] |\n|---|---|---|---|---|---|---|---|"
)


def _row(planner: str, task: MotionTask, t: np.ndarray, tau: np.ndarray, stops: int,
         seconds: float) -> Comparison:  # fmt: skip
    return Comparison(
        planner=planner,
        task=task.name,
        duration=float(t[-1] - t[0]),
        peak_torque=np.max(np.abs(tau[:, :2]), axis=0),
        rms_torque=np.sqrt(np.mean(tau[:, :2] ** 2, axis=0)),
        stops=stops,
        planning_time=seconds,
        passive_torque=float(np.max(np.abs(tau[:, 2]))),
    )


def compare(arm: Arm, task: MotionTask, samples: int = 3001) -> list[Comparison]:
    """Every planner that can do ``task`` on ``arm`` (Arai's only from rest to rest)."""
    rows = []

    begin = time.perf_counter()
    plan = task.plan(arm)
    seconds = time.perf_counter() - begin
    sample = plan.sample(plan.times(samples))
    rows.append(_row("passive-arm, the paper's xi and eta", task, sample.t, sample.tau, 0, seconds))
    for objective in ("torque", "margin"):
        begin = time.perf_counter()
        found = optimize_compensator(
            arm, task.start, task.goal, task.duration, xi=task.xi, eta=task.eta,
            objective=objective, margin=0.05,
        )  # fmt: skip
        seconds = time.perf_counter() - begin
        sample = found.plan.sample(found.plan.times(samples))
        name = f"passive-arm, --optimize {objective}" + (" (margin 0.05)" * (objective == "torque"))
        rows.append(_row(name, task, sample.t, sample.tau, 0, seconds))
    rest = not any((task.start.xd, task.start.yd, task.start.thetad))
    if rest:
        arai = arai_plan(arm, task.start, task.goal, task.duration, samples)
        rows.append(_row(arai.name, task, arai.link.t, arai.tau, arai.link.stops,
                         arai.planning_time))  # fmt: skip
    if rest:
        try:
            from passive_arm.baselines.crocoddyl_ocp import crocoddyl_plan

            ocp = crocoddyl_plan(arm, task.start, task.goal, task.duration)
            rows.append(_row(ocp.name, task, ocp.link.t, ocp.tau, 0, ocp.planning_time))
        except ImportError:
            pass
    try:
        from passive_arm.baselines.flatsys import flatsys_plan

        xi = task.xi or default_xi(arm, task.start, task.goal)
        flat = flatsys_plan(
            arm, task.start, task.goal, task.duration, xi, task.eta, samples=samples
        )
        rows.append(_row(flat.name, task, flat.link.t, flat.tau, 0, flat.planning_time))
    except ImportError:
        pass
    return rows
