"""Workspace maps: one plan from a start to each goal of a grid, with its refusal or its margin
and torques."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from passive_arm._numbers import arm_of, link_state, pair, real, vector
from passive_arm._sweep_runner import Progress, run_chunks
from passive_arm.exceptions import (
    InvalidDurationError,
)
from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.planner import DEFAULT_ETA
from passive_arm.sweeps.table import DEFAULT_CHUNK_SIZE, SweepTable, check_cases
from passive_arm.tasks import MotionTask
from passive_arm.timing import check_timing_limits, shortest_duration


@dataclass(frozen=True)
class WorkspaceCase:
    """One planning request of a workspace map: its index in the grid and its task."""

    index: int
    task: MotionTask


@dataclass(frozen=True)
class WorkspaceRow:
    """A workspace case's outcome: whether it plans, else the refusal's class name and message;
    min |gamma| [m/s^2], the peak actuated torques [N m or N] and the shortest duration within
    the sweep's limits [s] (NaN when not asked for or not found)."""

    index: int
    start_x: float
    start_y: float
    start_theta: float
    goal_x: float
    goal_y: float
    goal_theta: float
    duration: float
    feasible: bool
    refusal: str
    message: str
    min_gamma: float
    peak_tau1: float
    peak_tau2: float
    shortest_duration: float


def workspace_grid(
    start: LinkState,
    x: ArrayLike,
    y: ArrayLike,
    goal_theta: float | None = None,
    duration: float = 10.0,
    xi: tuple[float, float] | None = None,
    eta: tuple[float, float] = DEFAULT_ETA,
) -> tuple[WorkspaceCase, ...]:
    """Rest-to-rest cases from ``start`` to goals at rest on the grid ``x`` by ``y`` [m] (x
    varying fastest), the link at ``goal_theta`` [rad] (default: the start's), in ``duration``
    [s] with the compensator values ``xi`` (default: :func:`~passive_arm.planner.default_xi` per
    goal) and ``eta``."""
    start = link_state("start", start)
    theta = start.theta if goal_theta is None else real("goal_theta", goal_theta, "rad")
    xs, ys = (_positions(name, v) for name, v in (("x", x), ("y", y)))
    duration = real("duration", duration, "s")
    if not duration > 0.0:
        raise InvalidDurationError(duration)
    xi_pair = None if xi is None else pair("xi", xi)
    eta_pair = pair("eta", eta)
    goals = [LinkState(gx, gy, theta) for gy in ys for gx in xs]
    return tuple(
        WorkspaceCase(k, MotionTask(f"goal {k}", start, goal, duration, xi_pair, eta_pair))
        for k, goal in enumerate(goals)
    )


def _positions(name: str, value: ArrayLike) -> list[float]:
    """The grid's coordinates [m]: one number or an array of them (flattened)."""
    if np.ndim(value) == 0:
        return [real(name, value, "m")]
    values: list[float] = vector(name, np.ravel(value), np.size(value), "grid [m]").tolist()
    return values


@dataclass(frozen=True)
class WorkspaceSetup:
    """What every workspace case shares: the arm, the limits for the shortest duration (none:
    not computed) and the samples the peak torques are read at."""

    arm: Arm
    torque_limit: tuple[float, float] | None = None
    velocity_limit: float | None = None
    samples: int = 401


def run_workspace_sweep(
    arm: Arm,
    cases: Sequence[WorkspaceCase],
    torque_limit: tuple[float, float] | None = None,
    velocity_limit: float | None = None,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    progress: Progress | None = None,
    **where: Any,
) -> SweepTable[WorkspaceRow]:
    """Plan every case on ``arm``; with limits, also the shortest duration within them
    (:func:`~passive_arm.timing.shortest_duration`). ``where`` as for
    :func:`run_robustness_sweep`."""
    check_cases(cases, WorkspaceCase, "workspace_grid(start, x, y)")
    check_timing_limits(torque_limit, velocity_limit)
    setup = WorkspaceSetup(arm_of(arm), torque_limit, velocity_limit)
    rows = run_chunks(workspace_chunk, setup, cases, chunk_size, progress, **where)
    return SweepTable(tuple(sorted(rows, key=lambda row: row.index)))


def workspace_chunk(setup: WorkspaceSetup, cases: Sequence[WorkspaceCase]) -> list[WorkspaceRow]:
    """The rows of a chunk of workspace cases, planned one by one."""
    return [_workspace_row(setup, case) for case in cases]


def _workspace_row(setup: WorkspaceSetup, case: WorkspaceCase) -> WorkspaceRow:
    task = case.task
    ends = (task.start.x, task.start.y, task.start.theta, task.goal.x, task.goal.y)
    head = (case.index, *ends, task.goal.theta, task.duration)
    try:
        plan = task.plan(setup.arm)
        tau = plan.sample(plan.times(setup.samples)).tau
    except Exception as error:  # the refusal is the answer for this case
        nan = math.nan
        return WorkspaceRow(*head, False, type(error).__name__, str(error), nan, nan, nan, nan)
    peak = np.abs(tau[:, :2]).max(axis=0)
    shortest = math.nan
    if setup.torque_limit is not None or setup.velocity_limit is not None:
        try:
            shortest = shortest_duration(
                setup.arm, task.start, task.goal, torque_limit=setup.torque_limit,
                velocity_limit=setup.velocity_limit, xi=task.xi, eta=task.eta,
            ).plan.duration  # fmt: skip
        except Exception:  # no duration within the limits: NaN
            shortest = math.nan
    return WorkspaceRow(
        *head, True, "", "", abs(plan.min_gamma[1]), float(peak[0]), float(peak[1]), shortest
    )
