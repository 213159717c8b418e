"""``passive-arm robustness --benchmark``: the robustness benchmark (one real-arm condition at a
time, :mod:`passive_arm.robustness.benchmark`), a thin layer over its public API."""

from __future__ import annotations

import argparse
import collections
import csv
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from passive_arm.export import atomic_write, check_output_path
from passive_arm.flat import LinkState
from passive_arm.model import load_arm
from passive_arm.presets import PRESETS
from passive_arm.robustness import (
    BenchmarkResult,
    BenchmarkRow,
    benchmark,
    benchmark_axes,
    combined,
)
from passive_arm.tasks import REST_TO_REST, TRACKING_START, preset_task
from passive_arm.trajectory import Plan


def add_benchmark_arguments(parser: argparse.ArgumentParser) -> None:
    """The benchmark's options of the robustness command."""
    parser.add_argument(
        "--benchmark", action="store_true",
        help="run the robustness benchmark (one condition at a time, a score per axis) instead "
        "of the scenario table",
    )  # fmt: skip
    parser.add_argument(
        "--robot", choices=("rrr", *PRESETS), default="rrr",
        help="the arm: rrr (the paper's plan from its off-path start) or a preset's demo task",
    )  # fmt: skip
    parser.add_argument("--steps", type=int, default=21, help="levels per axis (default: 21)")
    parser.add_argument(
        "--combined", type=int, default=0, metavar="RUNS",
        help="also the Monte Carlo of RUNS plants combining moderate levels of every axis",
    )  # fmt: skip
    parser.add_argument(
        "--hostile", type=int, default=0, metavar="RUNS",
        help="also the hostile sweep: RUNS plants combining up to twice the benchmark's ranges, "
        "the safety layer on",
    )  # fmt: skip
    parser.add_argument("--workers", type=int, metavar="W", help="W local worker processes")
    parser.add_argument("--seed", type=int, default=0, help="of the pushes, noise and plants")
    parser.add_argument("--out", type=Path, metavar="FILE.csv", help="every run, as CSV")
    parser.add_argument("--plot", type=Path, metavar="FILE.png", help="success against each axis")


def benchmark_plan(robot: str) -> tuple[Plan, LinkState]:
    """The benchmark's plan and start: the paper's tracking case on rrr, a preset's demo task."""
    arm = load_arm(robot)
    if robot == "rrr":
        return REST_TO_REST.plan(arm), TRACKING_START
    plan = preset_task(arm).plan(arm)
    return plan, plan.start


def run_benchmark(args: argparse.Namespace) -> None:
    """Print the score table (and the combined Monte Carlo) of each controller; write the rows
    and the figure where asked. The outputs are checked before the runs."""
    for path in (args.out, args.plot):
        if path is not None:
            check_output_path(path)
    plan, start = benchmark_plan(args.robot)
    axes = benchmark_axes(plan, args.steps)
    total = len(axes) * args.steps * len(args.controllers)
    print(
        f"{plan.arm.name}: {len(axes)} axes x {args.steps} levels x {len(args.controllers)} "
        f"controllers = {total} runs of {plan.duration:g} s", file=sys.stderr, flush=True,
    )  # fmt: skip
    results = []
    for kind in args.controllers:
        result = benchmark(
            plan, kind, start, steps=args.steps, seed=args.seed, workers=args.workers,
            period=args.control_period, dt=args.dt, progress=_progress(kind),
        )  # fmt: skip
        results.append(result)
    print(score_table(results))
    studies: list[tuple[str, str, Sequence[BenchmarkRow]]] = []  # (kind, study, rows)
    for kind in args.controllers if args.combined else ():
        rows, (low, high) = combined(
            plan, kind, start, runs=args.combined, seed=args.seed, workers=args.workers,
            period=args.control_period, dt=args.dt, progress=_progress(f"{kind}, combined"),
        )  # fmt: skip
        studies.append((kind, "combined", rows))
        successes = sum(r.success for r in rows)
        print(
            f"{kind}: combined Monte Carlo {successes}/{len(rows)} "
            f"({100 * successes / len(rows):.1f} %, 95 % interval {100 * low:.1f} to "
            f"{100 * high:.1f} %)"
        )
    for kind in args.controllers if args.hostile else ():
        rows, _ = combined(
            plan, kind, start, runs=args.hostile, seed=args.seed, workers=args.workers,
            period=args.control_period, dt=args.dt, severity="hostile",
            progress=_progress(f"{kind}, hostile"),
        )  # fmt: skip
        studies.append((kind, "hostile", rows))
        print(hostile_summary(kind, rows))
    if args.out is not None:
        write_rows(results, studies, args.out)
    if args.plot is not None:
        from passive_arm.plots import save_figure
        from passive_arm.sweep_plots import benchmark_curves

        save_figure(benchmark_curves(results), args.plot)


def score_table(results: list[BenchmarkResult]) -> str:
    """The scores as Markdown: one row per axis, one column per controller, then overall."""
    kinds = [r.kind for r in results]
    lines = ["| axis | " + " | ".join(kinds) + " |", "|---|" + "---|" * len(kinds)]
    for axis in results[0].axes:
        scores = " | ".join(f"{r.score(axis.name):.2f}" for r in results)
        unit = f" [{axis.unit}]" if axis.unit else ""
        span = f"{axis.values[0]:.3g} to {axis.values[-1]:.3g}{unit}"
        lines.append(f"| {axis.name}, {span} | {scores} |")
    lines.append("| **overall** | " + " | ".join(f"**{r.overall:.2f}**" for r in results) + " |")
    return "\n".join(lines)


def hostile_summary(kind: str, rows: Sequence[BenchmarkRow]) -> str:
    """What the safety layer did on the hostile sweep: how the runs ended, the largest
    commanded torque against its limit, the largest speeds and travel after a stop."""
    ended = collections.Counter(r.outcome for r in rows)
    finite = [r for r in rows if not r.error]
    worst = max((r.peak_command for r in finite), default=math.nan)
    speed = max((r.peak_speed for r in finite), default=math.nan)
    passive = max((r.peak_passive_speed for r in finite), default=math.nan)
    travel = max((r.travel for r in finite), default=math.nan)
    not_at_rest = sum(not r.at_rest for r in rows if r.outcome != "tracked")
    return (
        f"{kind}: hostile sweep of {len(rows)} plants: "
        + ", ".join(f"{n} {name}" for name, n in ended.most_common())
        + f"; largest commanded torque {worst:.3g} of its limit, largest actuated speed "
        f"{speed:.3g}, passive {passive:.3g}; largest travel after a safe stop {travel:.3g}; "
        f"{not_at_rest} stopped runs not at rest at the end"
    )


def write_rows(
    results: list[BenchmarkResult],
    studies: Sequence[tuple[str, str, Sequence[BenchmarkRow]]],
    path: Path,
) -> None:
    """Every run of the benchmark as CSV (atomically), then those of the combined Monte Carlo
    and the hostile sweep (``studies``: kind, "combined" or "hostile", rows), whose axis column
    names the study and whose step is the run's index."""
    with atomic_write(path) as stream:
        writer = csv.writer(stream)
        writer.writerow(
            ["controller", "axis", "step", "value", "success", "final_error", "outcome", "stop",
             "stop_time", "peak_tau1", "peak_tau2", "peak_command", "peak_speed",
             "peak_passive_speed", "travel", "at_rest", "error"]
        )  # fmt: skip
        every = [(result.kind, "", result.rows) for result in results] + list(studies)
        for kind, study, rows in every:
            for r in rows:
                writer.writerow(
                    [kind, study or r.case.axis, r.case.step, repr(r.case.value), r.success,
                     repr(r.final_error), r.outcome, r.stop, repr(r.stop_time),
                     repr(r.peak_tau1), repr(r.peak_tau2), repr(r.peak_command),
                     repr(r.peak_speed), repr(r.peak_passive_speed), repr(r.travel), r.at_rest,
                     r.error]
                )  # fmt: skip


def _progress(label: str) -> Callable[[int, int], None]:
    def show(done: int, total: int) -> None:
        print(f"{label}: {done}/{total} runs", file=sys.stderr, flush=True)

    return show
