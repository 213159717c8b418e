"""Command line: plan, track, demo, ur5 and robustness, thin layers over the public API."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

from passive_arm.controllers import CONTROLLERS
from passive_arm.exceptions import PassiveArmError, TimingOptionsError
from passive_arm.export import write_plan_csv
from passive_arm.flat import LinkState
from passive_arm.model import Arm, load_arm
from passive_arm.optimize import optimize_compensator
from passive_arm.planner import plan_motion
from passive_arm.plants import ENGINES, make_plant
from passive_arm.robots import BUNDLED_ROBOTS
from passive_arm.summary import summarize
from passive_arm.tasks import REST_TO_REST, TRACKING_START
from passive_arm.timing import scale_to_limits, shortest_duration
from passive_arm.tracking import track, tracking_summary
from passive_arm.trajectory import Plan
from passive_arm.viewer import ArmViewer, Motion, plan_motion_of, tracking_motion_of

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see --help)\n")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="passive-arm",
        description=(
            "Plan motions of planar arms with a passive last joint (De Luca and Oriolo, 2000)."
        ),
    )
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    plan = commands.add_parser("plan", help="plan a state-to-state motion and export it as CSV")
    _add_plan_arguments(plan)
    plan.add_argument(
        "--samples",
        type=int,
        default=1001,
        metavar="N",
        help="number of samples in [0, T] (default: 1001)",
    )
    plan.add_argument("--out", type=Path, metavar="FILE.csv", help="write the samples as CSV")
    plan.add_argument(
        "--html", type=Path, metavar="FILE.html", help="write the animated 3D scene (offline)"
    )

    track = commands.add_parser(
        "track", help="simulate the closed-loop tracking of a plan (Section 5 of the paper)"
    )
    _add_plan_arguments(track)
    track.add_argument(
        "--initial",
        nargs=3,
        type=float,
        metavar=("X", "Y", "THETA_DEG"),
        help="start of the arm, at rest (default: the plan's start; with no plan arguments, "
        "the paper's tracking case 0.5 0.9 15)",
    )
    track.add_argument("--initial-xi", type=float, metavar="XI0", help="default: XI_S")
    track.add_argument("--initial-eta", type=float, default=0.0, metavar="ETA0")
    track.add_argument(
        "--poles", type=float, default=-2.0, metavar="P", help="one pole for all [1/s] (-2)"
    )
    track.add_argument("--dt", type=float, default=1e-3, help="integration step [s] (1e-3)")
    track.add_argument(
        "--control-period",
        type=float,
        metavar="P",
        help="sampled-data controller period [s] (default: continuous)",
    )
    track.add_argument("--integrator", choices=("rk4", "rk45"), default="rk4")
    track.add_argument(
        "--controller",
        choices=tuple(CONTROLLERS),
        default="flat",
        help="tracking controller (default: flat, the paper's; others need --control-period, "
        "default 1 ms for them)",
    )
    _add_plant_arguments(track)
    track.add_argument("--t-end", type=float, metavar="T_END", help="end time [s] (default: T)")
    track.add_argument("--out", type=Path, metavar="FILE.csv", help="write the run as CSV")
    track.add_argument(
        "--html", type=Path, metavar="FILE.html", help="write the animated 3D scene (offline)"
    )

    robustness = commands.add_parser(
        "robustness",
        help="track the paper's plan on plants that differ from the model; print a table",
    )
    robustness.add_argument("--dt", type=float, default=1e-3, help="integration step [s]")
    robustness.add_argument(
        "--control-period",
        type=float,
        default=1e-3,
        metavar="P",
        help="sampled-data period [s] (default: 1e-3)",
    )
    robustness.add_argument(
        "--controllers",
        nargs="+",
        choices=tuple(CONTROLLERS),
        default=list(CONTROLLERS),
        metavar="KIND",
        help=f"controllers side by side (default: all: {' '.join(CONTROLLERS)})",
    )
    robustness.add_argument(
        "--engine", choices=ENGINES, default="pinocchio", help="the plants' rigid-body engine"
    )

    ur5 = commands.add_parser(
        "ur5",
        help="the UR5 of example-robot-data with a passive wrist_1: plans with/without gravity",
    )
    ur5.add_argument(
        "--out",
        type=Path,
        default=Path("passive-arm-ur5"),
        metavar="DIR",
        help="output folder (default: ./passive-arm-ur5)",
    )

    demo = commands.add_parser("demo", help="the paper's two planning examples on the 3R arm")
    demo.add_argument(
        "--out",
        type=Path,
        default=Path("passive-arm-demo"),
        metavar="DIR",
        help="output folder for CSVs and figures (default: ./passive-arm-demo)",
    )
    return parser


PLAN_OPTIONS = (
    "--robot", "--urdf", "--actuated", "--passive", "--lock", "--gravity", "--start",
    "--start-velocity", "--goal", "--goal-velocity", "--duration", "--xi", "--eta", "--branch",
    "--optimize", "--margin", "--torque-limit", "--velocity-limit", "--keep-path",
)  # fmt: skip


def _add_plan_arguments(parser: argparse.ArgumentParser) -> None:
    robot = parser.add_mutually_exclusive_group()
    robot.add_argument("--robot", choices=BUNDLED_ROBOTS, help="bundled arm (default: rrr)")
    robot.add_argument("--urdf", type=Path, metavar="PATH", help="your own URDF file")
    parser.add_argument(
        "--actuated",
        nargs=2,
        metavar=("J1", "J2"),
        help="the two actuated joints (default: the two movable joints before the passive one)",
    )
    parser.add_argument(
        "--passive", metavar="J3", help='the passive joint (default: the one with effort="0")'
    )
    parser.add_argument(
        "--lock",
        action="append",
        type=_lock_value,
        default=[],
        metavar="NAME=VALUE",
        help="lock another joint at VALUE [rad or m] (repeatable; default: 0)",
    )
    parser.add_argument(
        "--gravity",
        choices=("on", "off"),
        default="on",
        help="'off' models a horizontally mounted arm (default: the URDF's gravity)",
    )
    for end, state in (("start", REST_TO_REST.start), ("goal", REST_TO_REST.goal)):
        position = [state.x, state.y, round(math.degrees(state.theta), 9)]
        parser.add_argument(
            f"--{end}",
            nargs=3,
            type=float,
            metavar=("X", "Y", "THETA_DEG"),
            default=position,
            help=f"{end} of the link-3 base [m] and link angle [deg] (default: the paper's "
            f"{' '.join(f'{v:g}' for v in position)})",
        )
        parser.add_argument(
            f"--{end}-velocity",
            nargs=3,
            type=float,
            metavar=("XD", "YD", "THETAD_DEG_S"),
            default=[0.0, 0.0, 0.0],
            help=f"{end} velocity [m/s, m/s, deg/s] (default: rest)",
        )
    parser.add_argument(
        "--duration",
        type=float,
        default=REST_TO_REST.duration,
        metavar="T",
        help="duration T [s] (default: 10)",
    )
    for name, values, unit in (
        ("xi", REST_TO_REST.xi, "m/s^2"),
        ("eta", REST_TO_REST.eta, "m/s^3"),
    ):
        parser.add_argument(
            f"--{name}",
            nargs=2,
            type=float,
            default=list(values),
            metavar=(f"{name.upper()}_S", f"{name.upper()}_G"),
            help=f"compensator {name} at start and goal [{unit}] (default: "
            f"{' '.join(f'{v:g}' for v in values)})",
        )
    parser.add_argument(
        "--branch",
        choices=("auto", "+1", "-1"),
        default="auto",
        help="inverse-kinematics branch: sign of the actuated Jacobian determinant",
    )
    parser.add_argument(
        "--optimize",
        choices=("margin", "torque"),
        help="choose xi and eta (starting from --xi, --eta): 'margin' maximizes min |gamma|, "
        "'torque' minimizes the peak torque keeping |gamma| >= --margin",
    )
    parser.add_argument(
        "--torque-limit",
        nargs=2,
        type=float,
        metavar=("TAU1", "TAU2"),
        help="choose the shortest duration whose actuated torques stay within these [N m or N]",
    )
    parser.add_argument(
        "--velocity-limit",
        type=float,
        metavar="QD",
        help="choose the shortest duration whose joint speeds stay within this [rad/s or m/s]",
    )
    parser.add_argument(
        "--keep-path",
        action="store_true",
        help="with limits: re-time the CP path planned in --duration instead of re-planning "
        "(exact without gravity; xi and eta scale with the timing)",
    )
    parser.add_argument(
        "--margin",
        type=float,
        default=0.05,
        help="smallest |gamma| [m/s^2] allowed with --optimize torque (default: 0.05)",
    )


def _add_plant_arguments(parser: argparse.ArgumentParser) -> None:
    """The simulated plant: its engine and how it differs from the controller's model."""
    parser.add_argument(
        "--engine",
        choices=ENGINES,
        default="pinocchio",
        help="the simulated plant's rigid-body engine (mujoco needs the mujoco extra)",
    )
    parser.add_argument(
        "--plant-mass-scale",
        type=float,
        default=1.0,
        metavar="S",
        help="the plant's masses and inertias are S times the model's (default: 1)",
    )
    parser.add_argument(
        "--plant-K-scale",
        type=float,
        default=1.0,
        metavar="S",
        help="the plant's passive link has S times the model's K (default: 1)",
    )
    parser.add_argument(
        "--plant-friction",
        type=float,
        default=0.0,
        metavar="B",
        help="viscous friction on the plant's passive joint [N m s/rad] (default: 0)",
    )
    parser.add_argument(
        "--noise",
        nargs=2,
        type=float,
        metavar=("SQ", "SQD"),
        help="Gaussian measurement noise: standard deviations on positions [rad or m] and "
        "velocities [rad/s or m/s]",
    )


def _lock_value(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not name or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE with a finite number, got '{text}'")
    return name, number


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
    args = _build_parser().parse_args(argv)
    try:
        if args.command == "plan":
            _run_plan(args)
        elif args.command == "ur5":
            from passive_arm.demo import run_ur5_demo

            run_ur5_demo(args.out)
        elif args.command == "robustness":
            _run_robustness(args)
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
