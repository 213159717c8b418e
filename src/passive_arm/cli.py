"""Command line: ``passive-arm plan`` and ``passive-arm demo``, thin layers over the public API."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from passive_arm.exceptions import PassiveArmError
from passive_arm.export import write_plan_csv
from passive_arm.flat import LinkState
from passive_arm.model import load_arm
from passive_arm.planner import plan_motion
from passive_arm.robots import BUNDLED_ROBOTS
from passive_arm.summary import summarize
from passive_arm.tasks import REST_TO_REST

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
    robot = plan.add_mutually_exclusive_group()
    robot.add_argument("--robot", choices=BUNDLED_ROBOTS, help="bundled arm (default: rrr)")
    robot.add_argument("--urdf", type=Path, metavar="PATH", help="your own URDF file")
    for end, state in (("start", REST_TO_REST.start), ("goal", REST_TO_REST.goal)):
        position = [state.x, state.y, round(math.degrees(state.theta), 9)]
        plan.add_argument(
            f"--{end}",
            nargs=3,
            type=float,
            metavar=("X", "Y", "THETA_DEG"),
            default=position,
            help=f"{end} of the link-3 base [m] and link angle [deg] (default: the paper's "
            f"{' '.join(f'{v:g}' for v in position)})",
        )
        plan.add_argument(
            f"--{end}-velocity",
            nargs=3,
            type=float,
            metavar=("XD", "YD", "THETAD_DEG_S"),
            default=[0.0, 0.0, 0.0],
            help=f"{end} velocity [m/s, m/s, deg/s] (default: rest)",
        )
    plan.add_argument(
        "--duration",
        type=float,
        default=REST_TO_REST.duration,
        metavar="T",
        help="duration T [s] (default: 10)",
    )
    plan.add_argument(
        "--xi",
        nargs=2,
        type=float,
        default=list(REST_TO_REST.xi),
        metavar=("XI_S", "XI_G"),
        help="compensator xi at start and goal [m/s^2]",
    )
    plan.add_argument(
        "--eta",
        nargs=2,
        type=float,
        default=list(REST_TO_REST.eta),
        metavar=("ETA_S", "ETA_G"),
        help="compensator eta at start and goal [m/s^3]",
    )
    plan.add_argument(
        "--branch",
        choices=("auto", "+1", "-1"),
        default="auto",
        help="inverse-kinematics branch: sign of the actuated Jacobian determinant",
    )
    plan.add_argument(
        "--samples",
        type=int,
        default=1001,
        metavar="N",
        help="number of samples in [0, T] (default: 1001)",
    )
    plan.add_argument("--out", type=Path, metavar="FILE.csv", help="write the samples as CSV")

    demo = commands.add_parser("demo", help="the paper's two planning examples on the 3R arm")
    demo.add_argument(
        "--out",
        type=Path,
        default=Path("passive-arm-demo"),
        metavar="DIR",
        help="output folder for CSVs and figures (default: ./passive-arm-demo)",
    )
    return parser


def _state(position: Sequence[float], velocity: Sequence[float]) -> LinkState:
    x, y, theta = position
    xd, yd, thetad = velocity
    return LinkState(x, y, math.radians(theta), xd, yd, math.radians(thetad))


def _run_plan(args: argparse.Namespace) -> None:
    arm = load_arm(args.urdf if args.urdf is not None else (args.robot or "rrr"))
    plan = plan_motion(
        arm,
        _state(args.start, args.start_velocity),
        _state(args.goal, args.goal_velocity),
        args.duration,
        xi=args.xi,
        eta=args.eta,
        branch=None if args.branch == "auto" else int(args.branch),
    )
    sample = plan.sample(plan.times(args.samples))
    if args.out is not None:
        write_plan_csv(sample, args.out)
        print(f"wrote {sample.t.size} samples to {args.out}")
    print(f"{arm.name} ({arm.kind}), T = {plan.duration:g} s")
    for line in summarize(plan, sample).lines():
        print(f"  {line}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``passive-arm`` command; returns the exit status."""
    args = _build_parser().parse_args(argv)
    try:
        if args.command == "plan":
            _run_plan(args)
        else:
            from passive_arm.demo import run_demo

            run_demo(args.out)
    except PassiveArmError as error:
        print(f"passive-arm {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
