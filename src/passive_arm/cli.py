"""Command line: plan, track, demo, ur5, robustness and sweep, thin layers over the public API."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from passive_arm._cli_parser import EXIT_USAGE, PLAN_OPTIONS, build_parser
from passive_arm.exceptions import PassiveArmError, TimingOptionsError
from passive_arm.export import write_plan_csv
from passive_arm.flat import LinkState
from passive_arm.model import Arm, load_arm
from passive_arm.optimize import optimize_compensator
from passive_arm.planner import plan_motion
from passive_arm.plants import make_plant
from passive_arm.summary import summarize
from passive_arm.tasks import REST_TO_REST, TRACKING_START
from passive_arm.timing import scale_to_limits, shortest_duration
from passive_arm.tracking import track, tracking_summary
from passive_arm.trajectory import Plan
from passive_arm.viewer import ArmViewer, Motion, plan_motion_of, tracking_motion_of


def _state(position: Sequence[float], velocity: Sequence[float]) -> LinkState:
    x, y, theta = position
    xd, yd, thetad = velocity
    return LinkState(x, y, math.radians(theta), xd, yd, math.radians(thetad))


def _plan(args: argparse.Namespace) -> Plan:
    arm = load_arm(
        args.urdf if args.urdf is not None else (args.robot or "rrr"),
        actuated=args.actuated,
        passive=args.passive,
        lock=dict(args.lock),
        gravity=args.gravity == "on",
    )
    start, goal = _state(args.start, args.start_velocity), _state(args.goal, args.goal_velocity)
    branch = None if args.branch == "auto" else int(args.branch)
    if args.torque_limit is not None or args.velocity_limit is not None:
        if args.optimize is not None:
            raise TimingOptionsError("--optimize and the limits cannot be combined yet")
        if args.keep_path:
            base = plan_motion(arm, start, goal, args.duration, args.xi, args.eta, branch)
            timed = scale_to_limits(base, args.torque_limit, args.velocity_limit)
        else:
            timed = shortest_duration(
                arm, start, goal, args.torque_limit, args.velocity_limit, args.xi, args.eta
            )
        print(
            f"shortest duration within the limits: T = {timed.plan.duration:.4g} s "
            f"({timed.evaluations} plans tried)"
        )
        return timed.plan
    if args.optimize is None:
        return plan_motion(arm, start, goal, args.duration, args.xi, args.eta, branch)
    found = optimize_compensator(
        arm, start, goal, args.duration, args.xi, args.eta, args.optimize, args.margin, branch
    )
    print(
        f"optimized for {args.optimize}: xi = ({found.plan.xi[0]:.4g}, {found.plan.xi[1]:.4g}) "
        f"m/s^2, eta = ({found.plan.eta[0]:.4g}, {found.plan.eta[1]:.4g}) m/s^3; min |gamma| "
        f"{found.initial_min_gamma:.4g} -> {found.min_gamma:.4g} m/s^2, peak |tau| "
        f"{found.initial_peak_torque:.4g} -> {found.peak_torque:.4g}"
    )
    return found.plan


def _run_plan(args: argparse.Namespace) -> None:
    plan = _plan(args)
    arm = plan.arm
    sample = plan.sample(plan.times(args.samples))
    if args.out is not None:
        write_plan_csv(sample, args.out)
        print(f"wrote {sample.t.size} samples to {args.out}")
    if args.html is not None:
        _write_html(arm, plan_motion_of(sample), args.html)
    print(f"{arm.name} ({arm.kind}), T = {plan.duration:g} s")
    for line in summarize(plan, sample).lines():
        print(f"  {line}")


def _run_track(args: argparse.Namespace, argv: Sequence[str]) -> None:
    plan = _plan(args)
    if args.initial is not None:
        initial = _state(args.initial, [0.0, 0.0, 0.0])
    elif any(a.split("=")[0] in PLAN_OPTIONS for a in argv):
        initial = LinkState(plan.start.x, plan.start.y, plan.start.theta)
    else:
        initial = TRACKING_START
    plant = make_plant(
        plan.arm,
        engine=args.engine,
        mass_scale=args.plant_mass_scale,
        K_scale=args.plant_K_scale,
        passive_friction=args.plant_friction,
        noise=None if args.noise is None else (args.noise[0], args.noise[1]),
    )
    flat = args.controller == "flat"
    period = args.control_period if flat or args.control_period else 1e-3
    options = {"xi0": args.initial_xi, "eta0": args.initial_eta, "poles": [args.poles]}
    result = track(
        plan,
        initial,
        controller=args.controller,
        control_period=period,
        dt=args.dt,
        t_end=args.t_end,
        plant=plant,
        integrator=args.integrator,
        progress=_progress_bar("simulating"),
        **(options if flat else {}),
    )
    if args.out is not None:
        result.write_csv(args.out)
        print(f"wrote {result.t.size} samples to {args.out}")
    if args.html is not None:
        _write_html(plan.arm, tracking_motion_of(result), args.html)
    setting = "continuous" if period is None else f"period {period:g} s"
    print(
        f"{plan.arm.name} ({plan.arm.kind}), T = {plan.duration:g} s, controller {setting} "
        f"({args.controller}), plant: {plant.describe()}"
    )
    for line in tracking_summary(result, plan):
        print(f"  {line}")


def _run_robustness(args: argparse.Namespace) -> None:
    from passive_arm.robustness import MARKDOWN_HEADER, run_robustness

    plan = REST_TO_REST.plan(load_arm("rrr"))
    rows = run_robustness(
        plan,
        TRACKING_START,
        controllers=args.controllers,
        dt=args.dt,
        control_period=args.control_period,
        progress=lambda line: print(line, file=sys.stderr, flush=True),
        engine=args.engine,
    )
    print(MARKDOWN_HEADER)
    for row in rows:
        print(row.markdown_row())


def _write_html(arm: Arm, motion: Motion, path: Path) -> None:
    with ArmViewer(arm) as viewer:
        viewer.animate(motion)
        viewer.save_html(path)
        missing = viewer.missing
    print(f"wrote the animated scene to {path} (open it in a browser; it needs no network)")
    if missing:
        print(f"  meshes not found, left out of the scene: {'; '.join(missing)}")


def _progress_bar(label: str) -> Callable[[float], None]:
    """Progress on stderr: a bar redrawn in place on a terminal, a line every 10 % elsewhere."""
    state = {"last": -1}

    def show(fraction: float) -> None:
        percent = int(100 * fraction)
        if sys.stderr.isatty():
            bar = "#" * (percent // 5)
            end = "\n" if percent >= 100 else ""
            print(f"\r{label} [{bar:<20}] {percent:3d}%", end=end, file=sys.stderr, flush=True)
        elif percent // 10 > state["last"]:
            state["last"] = percent // 10
            print(f"{label}: {10 * state['last']}%", file=sys.stderr, flush=True)

    return show


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``passive-arm`` command; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        if args.command == "plan":
            _run_plan(args)
        elif args.command == "ur5":
            from passive_arm.demo import run_ur5_demo

            run_ur5_demo(args.out)
        elif args.command == "robustness":
            _run_robustness(args)
        elif args.command == "sweep":
            from passive_arm._cli_sweep import run_sweep

            return run_sweep(args)
        elif args.command == "track":
            _run_track(args, list(sys.argv[1:] if argv is None else argv))
        else:
            from passive_arm.demo import run_demo

            run_demo(args.out)
    except PassiveArmError as error:
        print(f"passive-arm {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
