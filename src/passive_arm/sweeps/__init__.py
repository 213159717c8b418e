"""Sweeps: many cases of one question, run in chunks in-process or on a Dask cluster.

Two questions: does a plan survive the model errors of the arm (Monte Carlo robustness over
plants and initial errors), and from where to where can the arm move (a workspace map of plans).
A sweep is a tuple of cases, plain frozen dataclasses that carry their own seed; the cases are
split into chunks, each chunk runs where :func:`passive_arm._sweep_runner.run_chunks` sends it
(in-process, a local cluster of processes or a running scheduler), and the rows come back as one
:class:`SweepTable` sorted by case index: the same table whichever way it ran.

A chunk's tracking cases run through :func:`~passive_arm.simulation.simulate_batch`, one
controller per kind: one vectorized loop where the kind and the plant allow it (per-run model
errors on one Pinocchio model are exact), run by run otherwise; a case that fails becomes a row
naming its error class, it never stops the sweep.
"""

from __future__ import annotations

from passive_arm.sweeps.summary import (
    SuccessCurve,
    Summary,
    success_by_error_size,
    summarize_robustness,
)
from passive_arm.sweeps.table import (
    DEFAULT_CHUNK_SIZE,
    Row,
    SweepTable,
)
from passive_arm.sweeps.tracking import (
    RobustnessCase,
    RobustnessRow,
    RobustnessSetup,
    check_tolerance,
    initial_state,
    random_plant_errors,
    robustness_cases,
    robustness_chunk,
    run_robustness_sweep,
    wilson_interval,
)
from passive_arm.sweeps.workspace import (
    WorkspaceCase,
    WorkspaceRow,
    WorkspaceSetup,
    run_workspace_sweep,
    workspace_chunk,
    workspace_grid,
)

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "RobustnessCase",
    "RobustnessRow",
    "RobustnessSetup",
    "Row",
    "SuccessCurve",
    "Summary",
    "SweepTable",
    "WorkspaceCase",
    "WorkspaceRow",
    "WorkspaceSetup",
    "check_tolerance",
    "initial_state",
    "random_plant_errors",
    "robustness_cases",
    "robustness_chunk",
    "run_robustness_sweep",
    "run_workspace_sweep",
    "success_by_error_size",
    "summarize_robustness",
    "wilson_interval",
    "workspace_chunk",
    "workspace_grid",
]
