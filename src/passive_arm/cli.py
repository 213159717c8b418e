"""Command line: plan, track, demo, ur5, robustness, sweep, identify and excite, thin layers
over the public API."""

from __future__ import annotations

import argparse
import math
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

from passive_arm._cli_arguments import PLAN_OPTIONS, plant_from_arguments
from passive_arm._cli_checks import check_outputs, check_run_length
from passive_arm._cli_identify import (
    check_plan_rate,
    check_ros_output,
    is_ros_output,
    write_plan_output,
    write_track_output,
)
from passive_arm._cli_messages import divergence_advice, one_line_warnings
from passive_arm._cli_parser import CONTROLLER_FLAGS, EXIT_USAGE, build_parser
from passive_arm._cli_progress import ProgressBar, fraction_bar, plural
from passive_arm.controllers import CONTROLLERS, controller_options
from passive_arm.exceptions import (
    IgnoredOptionError,
    OverLimitWarning,
    PassiveArmError,
    TimingOptionsError,
    UnknownChoiceError,
)
from passive_arm.export import CSV_BLOCK, STDOUT, stream_plan_csv
from passive_arm.flat import LinkState
from passive_arm.model import Arm, load_arm
from passive_arm.optimize import optimize_compensator
from passive_arm.planner import plan_motion
from passive_arm.summary import summarize
from passive_arm.tasks import REST_TO_REST, TRACKING_START, default_task
from passive_arm.timing import scale_to_limits, shortest_duration
from passive_arm.tracking import track, tracking_summary
from passive_arm.trajectory import Plan
from passive_arm.viewer import ArmViewer, Motion, plan_motion_of, tracking_motion_of

EXIT_FAILED = 1
EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, as shells report a writer whose reader went away


def _state(position: Sequence[float], velocity: Sequence[float]) -> LinkState:
    x, y, theta = position
    xd, yd, thetad = velocity
    return LinkState(x, y, math.radians(theta), xd, yd, math.radians(thetad))


def _end(
    position: Sequence[float] | None, velocity: Sequence[float], default: LinkState
) -> LinkState:
    """The state given on the command line, the default task's position where none is given."""
    if position is None:
        position = (default.x, default.y, math.degrees(default.theta))
    return _state(position, velocity)


def _plan(args: argparse.Namespace) -> Plan:
    arm = load_arm(
        args.urdf if args.urdf is not None else (args.robot or "rrr"),
        actuated=args.actuated,
        passive=args.passive,
        lock=dict(args.lock),
        gravity=args.gravity == "on",
    )
    task = default_task(arm)
    start = _end(args.start, args.start_velocity, task.start)
    goal = _end(args.goal, args.goal_velocity, task.goal)
    duration = task.duration if args.duration is None else args.duration
    branch = None if args.branch == "auto" else int(args.branch)
    if args.torque_limit is not None or args.velocity_limit is not None:
        if args.optimize is not None:
            raise TimingOptionsError("--optimize and the limits cannot be combined yet")
        if args.keep_path:
            base = _plan_motion(args, arm, start, goal, duration, branch)
            timed = scale_to_limits(base, args.torque_limit, args.velocity_limit)
        else:
            timed = shortest_duration(
                arm, start, goal, torque_limit=args.torque_limit,
                velocity_limit=args.velocity_limit, xi=args.xi, eta=args.eta,
            )  # fmt: skip
        _say(args)(
            f"shortest duration within the limits: T = {timed.plan.duration:.4g} s "
            f"({timed.evaluations} plans tried)"
        )
        return timed.plan
    if args.optimize is None:
        return _plan_motion(args, arm, start, goal, duration, branch)
    found = optimize_compensator(
        arm, start, goal, duration, xi=args.xi, eta=args.eta, objective=args.optimize,
        margin=args.margin, branch=branch,
    )  # fmt: skip
    _say(args)(
        f"optimized for {args.optimize}: xi = ({found.plan.xi[0]:.4g}, {found.plan.xi[1]:.4g}) "
        f"m/s^2, eta = ({found.plan.eta[0]:.4g}, {found.plan.eta[1]:.4g}) m/s^3; min |gamma| "
        f"{found.initial_min_gamma:.4g} -> {found.min_gamma:.4g} m/s^2, peak |tau| "
        f"{found.initial_peak_torque:.4g} -> {found.peak_torque:.4g}"
    )
    return found.plan


def _plan_motion(
    args: argparse.Namespace,
    arm: Arm,
    start: LinkState,
    goal: LinkState,
    duration: float,
    branch: int | None,
) -> Plan:
    """plan_motion with the command's options; a plan kept over the URDF's limits
    (--allow-over-limits) is reported as a warning on stderr."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", OverLimitWarning)
        plan = plan_motion(
            arm, start, goal, duration, args.xi, args.eta, branch,
            allow_over_limits=args.allow_over_limits,
        )  # fmt: skip
    for warning in caught:
        print(f"passive-arm {args.command}: warning: {warning.message}", file=sys.stderr)
    return plan


def _run_plan(args: argparse.Namespace) -> None:
    plan = _plan(args)
    arm = plan.arm
    say = _say(args)
    if is_ros_output(args.out):
        say(write_plan_output(plan, args))
    elif args.out is not None:
        progress = fraction_bar("writing") if args.samples > CSV_BLOCK else None
        stream_plan_csv(plan, args.samples, args.out, progress)
        say(f"wrote {args.samples} samples to {_shown(args.out)}")
    if args.html is not None:
        _write_html(arm, plan_motion_of(plan.sample(plan.times(args.samples))), args.html, say)
    say(f"{arm.name} ({arm.kind}), T = {plan.duration:g} s")
    for line in summarize(plan).lines():
        say(f"  {line}")


def _say(args: argparse.Namespace) -> Callable[[str], None]:
    """print, on stderr when the CSV goes to standard output."""
    stream = sys.stderr if args.out is not None and str(args.out) == STDOUT else sys.stdout
    return lambda line: print(line, file=stream)


def _shown(path: Path) -> str:
    return "standard output" if str(path) == STDOUT else str(path)


def _run_track(args: argparse.Namespace, given: set[str]) -> int:
    if args.t_end is None:
        check_run_length("--duration (the run's end without --t-end)", args.duration, args.dt)
    else:
        check_run_length("--t-end", args.t_end, args.dt)
    plan = _plan(args)
    if args.initial is not None:
        initial = _state(args.initial, [0.0, 0.0, 0.0])
    elif given & set(PLAN_OPTIONS):
        initial = LinkState(plan.start.x, plan.start.y, plan.start.theta)
    else:
        initial = TRACKING_START
    plant = plant_from_arguments(plan.arm, args)
    flat = args.controller == "flat"
    period = args.control_period if flat or args.control_period else 1e-3
    values = {
        "xi0": args.initial_xi,
        "eta0": args.initial_eta,
        "poles": [args.poles],
        "measurements": args.measurements,
        "latency": args.latency,
        "velocity_noise": args.velocity_noise,
        "replan_delay": args.replan_delay,
        "replan_worker": args.replan_worker,
        "safety": None if args.safety == "on" else False,
    }
    accepted = controller_options(args.controller)
    options = {name: value for name, value in values.items() if name in accepted}
    if "xi0" in options and options["xi0"] is None:
        del options["xi0"]  # the kind's default: the plan's xi_s
    result = track(
        plan,
        initial,
        controller=args.controller,
        control_period=period,
        dt=args.dt,
        t_end=args.t_end,
        plant=plant,
        integrator=args.integrator,
        progress=fraction_bar("simulating"),
        **options,
    )
    say = _say(args)
    if is_ros_output(args.out):
        say(write_track_output(result, plan.arm, period or args.dt, args.dt, args.out))
    elif args.out is not None:
        result.write_csv(args.out)
        say(f"wrote {result.t.size} samples to {_shown(args.out)}")
    if args.html is not None:
        _write_html(plan.arm, tracking_motion_of(result), args.html, say)
    setting = "continuous" if period is None else f"period {period:g} s"
    say(
        f"{plan.arm.name} ({plan.arm.kind}), T = {plan.duration:g} s, controller {setting} "
        f"({args.controller}), plant: {plant.describe()}"
    )
    for line in tracking_summary(result, plan):
        say(f"  {line}")
    advice = divergence_advice(result, plan.arm)
    if advice is not None:
        print(f"passive-arm track: error: {advice}", file=sys.stderr)
        return EXIT_FAILED
    return 0


def _run_robustness(args: argparse.Namespace) -> None:
    from passive_arm.robustness import MARKDOWN_HEADER, robustness_scenarios, run_robustness

    if args.benchmark:
        from passive_arm._cli_benchmark import run_benchmark

        run_benchmark(args)
        return

    plan = REST_TO_REST.plan(load_arm("rrr"))
    known = [s.name for s in robustness_scenarios(plan.arm, (1.0, 1.0))]
    scenarios = args.scenarios or known
    for name in scenarios:
        if name not in known:
            raise UnknownChoiceError("scenario", name, known)
    runs = len(scenarios) * len(args.controllers)
    print(
        f"passive-arm robustness: {plural(runs, 'run')} ({plural(len(scenarios), 'scenario')} x "
        f"{plural(len(args.controllers), 'controller')}) of the {plan.duration:g} s plan at "
        f"{1 / args.control_period:g} Hz",
        file=sys.stderr,
        flush=True,
    )
    bar = ProgressBar("robustness", runs, "runs")
    started: list[str] = []

    def progress(line: str) -> None:  # a line before each run
        bar(len(started))
        started.append(line)

    rows = run_robustness(
        plan,
        TRACKING_START,
        controllers=args.controllers,
        dt=args.dt,
        control_period=args.control_period,
        progress=progress,
        engine=args.engine,
        scenarios=args.scenarios,
    )
    bar(runs)
    print(MARKDOWN_HEADER)
    for row in rows:
        print(row.markdown_row())


def _write_html(arm: Arm, motion: Motion, path: Path, say: Callable[[str], None]) -> None:
    with ArmViewer(arm) as viewer:
        viewer.animate(motion)
        viewer.save_html(path)
        missing = viewer.missing
    say(f"wrote the animated scene to {path} (open it in a browser; it needs no network)")
    if missing:
        say(f"  meshes not found, left out of the scene: {'; '.join(missing)}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``passive-arm`` command; returns the exit status: 0, 1 for a run that
    failed (diverged), 2 for bad input, 130 when interrupted (Ctrl-C), 141 when standard output
    was closed by its reader (``passive-arm plan --out - | head``)."""
    try:
        status = _main(argv)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
    except BrokenPipeError:
        # the Python docs' pattern (signal module, "Note on SIGPIPE"): stdout to devnull, so that
        # the flush at exit does not fail again
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    return status


def _main(argv: Sequence[str] | None) -> int:
    try:
        argv = list(sys.argv[1:] if argv is None else argv)
        args = build_parser().parse_args(argv)
        given = {a.split("=")[0] for a in argv if a.startswith("--")}
        try:
            with warnings.catch_warnings():
                warnings.formatwarning = one_line_warnings(args.command)
                return _run(args, given)
        except PassiveArmError as error:
            print(f"passive-arm {args.command}: error: {error}", file=sys.stderr)
            return EXIT_USAGE
    except KeyboardInterrupt:
        print(
            "passive-arm: interrupted; files being written were left as they were", file=sys.stderr
        )
        return EXIT_INTERRUPTED


def _run(args: argparse.Namespace, given: set[str]) -> int:
    _check_combinations(args, given)
    check_outputs(args)
    if args.command in ("plan", "track"):
        check_ros_output(args.command, args.out)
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
        return _run_track(args, given)
    elif args.command in ("identify", "excite"):
        from passive_arm._cli_identify import run_excite, run_identify

        return run_identify(args) if args.command == "identify" else run_excite(args)
    else:
        from passive_arm.demo import run_demo

        run_demo(args.out, tracking_progress=fraction_bar("simulating"))
    return 0


def _check_combinations(args: argparse.Namespace, given: set[str]) -> None:
    """Refuse options that the others given would leave without effect."""
    if args.command not in ("plan", "track"):
        return
    limits = args.torque_limit is not None or args.velocity_limit is not None
    if "--keep-path" in given and not limits:
        raise IgnoredOptionError(
            "--keep-path", "re-times a plan only with --torque-limit or --velocity-limit"
        )
    if "--margin" in given and args.optimize != "torque":
        raise IgnoredOptionError("--margin", "is used only by --optimize torque")
    if limits and not args.keep_path:
        for option in ("--duration", "--branch"):
            if option in given:
                raise IgnoredOptionError(
                    option,
                    "is not used when the limits choose the duration (with --keep-path they "
                    "re-time the plan of --duration)",
                )
    if "--allow-over-limits" in given and (args.optimize or (limits and not args.keep_path)):
        raise IgnoredOptionError(
            "--allow-over-limits", "applies to a plan of --duration, not to a searched one"
        )
    if args.command == "plan":
        check_plan_rate(args)
    if args.command == "plan" and "--samples" in given and args.out is None and args.html is None:
        raise IgnoredOptionError("--samples", "sets the samples of --out or --html only")
    if args.command == "track":
        accepted = controller_options(args.controller)
        for flag, option in CONTROLLER_FLAGS.items():
            if flag in given and option not in accepted:
                takers = [k for k in CONTROLLERS if option in controller_options(k)]
                raise IgnoredOptionError(
                    flag,
                    f"is not an option of the {args.controller} controller (it is one of "
                    f"--controller {' or '.join(takers)})",
                )


if __name__ == "__main__":
    raise SystemExit(main())
