"""One model error at a time, for one controller kind: the issue-19 axes on rrr (the paper's
off-path start) and on the UR5 and Panda presets' demo tasks (from the plan's start).

    python benchmarks/tvlqr_robustness.py --kind tvlqr --steps 11 --out tvlqr.json
    python benchmarks/tvlqr_robustness.py --summary tvlqr.json [other.json ...]

A run succeeds when it neither stops (singularity, safe stop) nor diverges and ends with the CP
(of the controller's model) within 1 cm of the goal at T; sampled at 1 kHz, RK4 at 1 ms,
Pinocchio's plant, the controllers' defaults (their safety layer included). The ranges are the
issue's, not scaled to an arm. Run it once per version of the code to compare versions
(PYTHONPATH selects the package); the robustness benchmark of issue 19, item 5, supersedes it.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from typing import Any

import numpy as np

from passive_arm import (
    REST_TO_REST,
    TRACKING_START,
    EventKind,
    load_arm,
    make_controller,
    make_plant,
    simulate,
)
from passive_arm.tasks import preset_task
from passive_arm.tracking import initial_joints

AXES: dict[str, tuple[float, float]] = {
    "mass_scale": (0.75, 1.25),
    "K_scale": (0.8, 1.2),
    "passive_damping": (0.0, 0.05),
    "passive_coulomb": (0.0, 0.05),
    "rotor_inertia": (0.0, 0.1),
    "latency": (0.0, 20.0),
}
"""Each axis's range: scales, N m s/rad, N m, kg m^2 (both actuated joints), control periods."""

ARMS = ("rrr", "ur5", "panda")
TOLERANCE = 0.01


def plant_options(axis: str, value: float) -> dict[str, Any]:
    """make_plant's keywords for one step of an axis."""
    if axis == "passive_coulomb":
        return {"friction": (0.0, 0.0, value)}
    if axis == "rotor_inertia":
        return {"rotor_inertia": (value, value)}
    if axis == "latency":
        return {"delay": round(value)}
    return {axis: value}


def one_run(
    arm_name: str, kind: str, axis: str, value: float, options: dict[str, Any]
) -> dict[str, Any]:
    """The run's CP error at T [m], its first stopping event and whether it succeeded."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arm = load_arm(arm_name)
    plan = REST_TO_REST.plan(arm) if arm_name == "rrr" else preset_task(arm).plan(arm)
    start = TRACKING_START if arm_name == "rrr" else plan.start
    q0, qd0 = initial_joints(plan, start)
    plant = make_plant(arm, **plant_options(axis, value))
    controller = make_controller(plan, kind, 1e-3, **options)
    result = simulate(controller, q0, qd0, plan.duration, plant=plant)
    stopping = (EventKind.SINGULARITY, EventKind.DIVERGED, EventKind.SAFE_STOP)
    stops = [e for e in result.events if e.kind in stopping]
    reached = result.t[-1] >= plan.duration - 1e-9
    error = result.error_at(plan.duration) if reached else math.inf
    return {
        "arm": arm_name, "axis": axis, "value": value, "error": error,
        "stop": f"{stops[0].kind} at {stops[0].time:.3f} s" if stops else None,
        "success": bool(not stops and error <= TOLERANCE),
        "peak_tau": np.abs(result.tau).max(axis=0).round(2).tolist(),
    }  # fmt: skip


def measure(
    kind: str, steps: int, arms: tuple[str, ...], options: dict[str, Any]
) -> list[dict[str, Any]]:
    rows = []
    for arm_name in arms:
        for axis, (low, high) in AXES.items():
            for value in np.linspace(low, high, steps).tolist():
                start = time.perf_counter()
                rows.append(one_run(arm_name, kind, axis, value, options))
                row = rows[-1]
                print(
                    f"{arm_name} {axis}={value:.4g}: {row['error']:.3g} m {row['stop'] or ''} "
                    f"({time.perf_counter() - start:.1f} s)",
                    file=sys.stderr,
                    flush=True,
                )
    return rows


def summary(files: list[str]) -> str:
    """Markdown: successes per axis and arm, one column per file."""
    tables = {}
    for path in files:
        with open(path) as file:
            tables[path] = json.load(file)
    lines = ["| arm | axis | " + " | ".join(tables) + " |", "|---|---|" + "---|" * len(tables)]
    for arm_name in ARMS:
        for axis in AXES:
            cells = []
            for rows in tables.values():
                mine = [r for r in rows["rows"] if r["arm"] == arm_name and r["axis"] == axis]
                if mine:
                    ok = sum(r["success"] for r in mine)
                    stops = sum(
                        r["stop"] is not None or not math.isfinite(r["error"]) for r in mine
                    )
                    cells.append(f"{ok}/{len(mine)}" + (f" ({stops} stopped)" if stops else ""))
                else:
                    cells.append("-")
            lines.append(f"| {arm_name} | {axis} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", default="tvlqr")
    parser.add_argument("--steps", type=int, default=11)
    parser.add_argument("--arms", nargs="+", default=list(ARMS))
    parser.add_argument("--options", default="{}", help="the controller's options, as JSON")
    parser.add_argument("--out")
    parser.add_argument("--summary", nargs="+")
    args = parser.parse_args()
    if args.summary:
        print(summary(args.summary))
        return
    options = json.loads(args.options)
    rows = measure(args.kind, args.steps, tuple(args.arms), options)
    result = {"kind": args.kind, "options": options, "steps": args.steps, "rows": rows}
    text = json.dumps(result, indent=1)
    if args.out:
        with open(args.out, "w") as out:
            out.write(text)
    else:
        print(text)


if __name__ == "__main__":
    main()
