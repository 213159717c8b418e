"""Short numerical summary of a planned motion: singularity margin, peak and passive torques."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from passive_arm.trajectory import Plan, PlanSample

_REFINE = 33
"""Points in the two intervals around a peak where it is looked for again, _ROUNDS times,
each round zooming in 16 times."""
_ROUNDS = 4


@dataclass(frozen=True)
class PlanSummary:
    """Where a plan is hardest: min |gamma| (exact, over all of [0, T]) and the torque peaks (on
    the plan's check grid, refined around each peak, and at any given samples)."""

    min_abs_gamma: float
    time_min_gamma: float
    peak_torques: NDArray[np.float64]
    time_peak_torques: NDArray[np.float64]
    max_passive_torque: float
    joint_names: tuple[str, str, str]
    joint_types: tuple[str, str, str]

    def lines(self) -> list[str]:
        """Human-readable lines, SI units."""
        out = [f"min |gamma| = {self.min_abs_gamma:.4g} m/s^2 at t = {self.time_min_gamma:.3f} s"]
        for k in range(2):
            unit = "N m" if self.joint_types[k] == "R" else "N"
            out.append(
                f"peak |tau| of {self.joint_names[k]} = {self.peak_torques[k]:.4g} {unit} "
                f"at t = {self.time_peak_torques[k]:.3f} s"
            )
        out.append(
            f"largest passive torque ({self.joint_names[2]}) = {self.max_passive_torque:.3g} N m"
        )
        return out


def summarize(plan: Plan, sample: PlanSample | None = None) -> PlanSummary:
    """Summary of ``plan``: its peaks on the check grid (refined), and at ``sample``'s times."""
    t, tau = peak_grid(plan)
    if sample is not None:
        t, tau = np.concatenate([t, sample.t]), np.vstack([tau, sample.tau])
    peak_index = np.argmax(np.abs(tau[:, :2]), axis=0)
    return PlanSummary(
        min_abs_gamma=abs(plan.min_gamma[1]),
        time_min_gamma=plan.min_gamma[0],
        peak_torques=np.abs(tau[peak_index, [0, 1]]),
        time_peak_torques=t[peak_index],
        max_passive_torque=float(np.max(np.abs(tau[:, 2]))),
        joint_names=plan.arm.joint_names,
        joint_types=plan.arm.joint_types,
    )


def peak_grid(plan: Plan) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Times and torques (N, 3) of the plan's check grid, refined in the intervals next to the
    largest |tau| of each joint: where the peaks of the whole plan are found."""
    times = [plan.reference.times]
    torques = [plan.torques(times[0])]
    around = [times[0]] * 3
    values = [torques[0]] * 3
    for _ in range(_ROUNDS):
        for k in range(3):
            grid = around[k]
            i = int(np.argmax(np.abs(values[k][:, k])))
            low, high = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
            around[k] = np.linspace(low, high, _REFINE)
            values[k] = plan.torques(around[k])
            times.append(around[k])
            torques.append(values[k])
    return np.concatenate(times), np.vstack(torques)
