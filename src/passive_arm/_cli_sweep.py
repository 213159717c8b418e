"""``passive-arm sweep robustness|workspace``: a thin layer over :mod:`passive_arm.sweeps`."""

from __future__ import annotations

import argparse
import collections
import dataclasses
import math
import os
import sys
from typing import Any

import numpy as np

from passive_arm import kinematics, sweeps
from passive_arm.exceptions import InvalidSweepError, OutputPathError
from passive_arm.export import STDOUT, check_output_path
from passive_arm.flat import LinkState
from passive_arm.model import Arm, load_arm
from passive_arm.planner import DEFAULT_ETA
from passive_arm.sweeps import DEFAULT_CHUNK_SIZE
from passive_arm.tasks import default_task

EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report Ctrl-C


def run_sweep(args: argparse.Namespace) -> int:
    """Run the sweep of ``args``; Ctrl-C cancels the cases left and returns 130. The output
    paths are checked first: a bad one fails before the sweep, not after it."""
    if str(args.out) == STDOUT:
        raise OutputPathError(
            args.out,
            "a sweep prints its summary on standard output",
            "give the table a file name",
        )
    check_output_path(args.out)
    if args.plot is not None:
        from passive_arm.plots import figure_format

        check_output_path(args.plot)
        figure_format(args.plot)
        if args.plot.resolve() == args.out.resolve():
            raise OutputPathError(args.out, "--out and --plot name the same file", "give two names")
    try:
        if args.sweep == "robustness":
            _robustness(args)
        else:
            _workspace(args)
    except KeyboardInterrupt:
        print("\ninterrupted: the remaining cases were cancelled", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


def _where(args: argparse.Namespace) -> dict[str, Any]:
    scheduler = args.scheduler
    if scheduler is None and args.workers is None:
        scheduler = os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    return {
        "workers": args.workers,
        "scheduler": scheduler,
        "timeout": args.timeout,
        "chunk_size": DEFAULT_CHUNK_SIZE if args.chunk_size is None else args.chunk_size,
        "progress": _progress,
    }


def _progress(done: int, total: int) -> None:
    """Cases done on stderr: redrawn in place on a terminal, a line per chunk elsewhere."""
    bar = "#" * (20 * done // total)
    line = f"sweep [{bar:<20}] {done}/{total} cases"
    if sys.stderr.isatty():
        print(f"\r{line}", end="\n" if done == total else "", file=sys.stderr, flush=True)
    else:
        print(line, file=sys.stderr, flush=True)


def _robustness(args: argparse.Namespace) -> None:
    arm = load_arm(args.robot)
    task = default_task(arm)
    if args.duration is not None:
        task = dataclasses.replace(task, duration=args.duration)
    plan = task.plan(arm)
    cases = sweeps.robustness_cases(
        args.runs, args.seed, mass_spread=args.mass_spread, K_spread=args.K_spread,
        damping_max=args.damping_max, initial_error=args.initial_error,
        controllers=args.controller,
    )  # fmt: skip
    noise = None if args.noise is None else (args.noise[0], args.noise[1])
    table = sweeps.run_robustness_sweep(plan, cases, noise=noise, **_where(args))
    table.write_csv(args.out)
    print(f"wrote {len(table.rows)} runs to {args.out}")
    print(f"{arm.name}: {plan.duration:g} s plan, initial error {args.initial_error:g} m")
    for summary in sweeps.summarize_robustness(table, args.tolerance):
        for line in summary.lines():
            print(f"  {line}")
    if args.plot is not None:
        from passive_arm.plots import save_figure
        from passive_arm.sweep_plots import success_curves

        save_figure(success_curves(table, args.tolerance), args.plot)
        print(f"wrote the success curves to {args.plot}")


def _workspace(args: argparse.Namespace) -> None:
    arm = load_arm(
        args.urdf if args.urdf is not None else (args.robot or "rrr"),
        actuated=args.actuated, passive=args.passive, lock=dict(args.lock),
        gravity=args.gravity == "on",
    )  # fmt: skip
    task = default_task(arm)
    if args.start is None:
        start = task.start
    else:
        start = LinkState(args.start[0], args.start[1], math.radians(args.start[2]))
    nx, ny = args.grid
    if nx < 1 or ny < 1:
        raise InvalidSweepError("the grid", f"{nx} x {ny}", "at least 1 x 1")
    box = _reach_box(arm)
    (x0, x1), (y0, y1) = args.x_range or box[0], args.y_range or box[1]
    x, y = np.linspace(x0, x1, nx), np.linspace(y0, y1, ny)
    cases = sweeps.workspace_grid(
        start,
        x,
        y,
        None if args.goal_theta is None else math.radians(args.goal_theta),
        task.duration if args.duration is None else args.duration,
        _given(args.xi) or (task.xi if args.start is None else None),
        _given(args.eta) or (task.eta if args.start is None else DEFAULT_ETA),
    )
    torque = None if args.torque_limit is None else (args.torque_limit[0], args.torque_limit[1])
    table = sweeps.run_workspace_sweep(arm, cases, torque, args.velocity_limit, **_where(args))
    table.write_csv(args.out)
    print(f"wrote {len(table.rows)} goals to {args.out}")
    feasible = [row for row in table.rows if row.feasible]
    refusals = collections.Counter(row.refusal for row in table.rows if not row.feasible)
    print(
        f"{arm.name}: {len(feasible)}/{len(table.rows)} goals plan from ({start.x:.4g} m, "
        f"{start.y:.4g} m, {math.degrees(start.theta):.4g} deg)"
    )
    for reason, count in refusals.most_common():
        print(f"  refused: {count} by {reason}")
    if feasible:
        gammas = [row.min_gamma for row in feasible]
        print(f"  min |gamma| from {min(gammas):.3g} to {max(gammas):.3g} m/s^2")
    if args.plot is not None:
        from passive_arm.plots import save_figure
        from passive_arm.sweep_plots import workspace_map

        save_figure(workspace_map(table, args.value), args.plot)
        print(f"wrote the map to {args.plot}")


def _given(values: list[float] | None) -> tuple[float, float] | None:
    """A pair given on the command line, None where the option was not given."""
    return None if values is None else (values[0], values[1])


def _reach_box(arm: Arm, samples: int = 41) -> tuple[tuple[float, float], tuple[float, float]]:
    """The box [m] around the link-3 base positions the actuated joints reach within their
    limits (a revolute joint's range capped at one turn)."""
    low = np.maximum(arm.lower_limits[:2], -math.pi)
    high = np.minimum(arm.upper_limits[:2], math.pi)
    grid = np.stack(np.meshgrid(*(np.linspace(low[k], high[k], samples) for k in range(2))), -1)
    points = kinematics.base_position(arm, grid.reshape(-1, 2))
    return (
        (float(points[:, 0].min()), float(points[:, 0].max())),
        (float(points[:, 1].min()), float(points[:, 1].max())),
    )
