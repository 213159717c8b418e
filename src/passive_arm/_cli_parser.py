"""The ``passive-arm`` command's arguments: one parser, one function per command or group."""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any, NoReturn

from passive_arm._cli_arguments import (
    add_arm_arguments,
    add_plan_arguments,
    add_plant_arguments,
    sample_count,
)
from passive_arm.controllers import CONTROLLERS
from passive_arm.plants import ENGINES
from passive_arm.presets import ROBOT_NAMES

EXIT_USAGE = 2


_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)
"""A negative number, e-notation included: a value, never an option."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2; options are
    never abbreviated and negative numbers (``-1e-1``) are values."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs["allow_abbrev"] = False
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NUMBER

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="passive-arm",
        description=(
            "Plan motions of planar arms with a passive last joint (De Luca and Oriolo, 2000)."
        ),
    )
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)

    for add in (_add_plan, _add_track, _add_robustness, _add_ur5, _add_demo, _add_sweep):
        add(commands)
    from passive_arm._cli_identify import add_identify_commands

    add_identify_commands(commands)
    return parser


def _add_plan(commands: argparse._SubParsersAction[Parser]) -> None:
    plan = commands.add_parser("plan", help="plan a state-to-state motion and export it as CSV")
    add_plan_arguments(plan)
    plan.add_argument(
        "--samples",
        type=sample_count,
        default=1001,
        metavar="N",
        help="number of samples in [0, T] (default: 1001)",
    )
    plan.add_argument(
        "--out", type=Path, metavar="FILE",
        help="write the samples as CSV, or a JointTrajectory (.yaml for ros2 action send_goal, "
        ".mcap for ros2 bag play)",
    )  # fmt: skip
    plan.add_argument("--rate", type=float, metavar="HZ", help="points per second of a .yaml "
                      "or .mcap --out (default: 20)")  # fmt: skip
    plan.add_argument(
        "--html", type=Path, metavar="FILE.html", help="write the animated 3D scene (offline)"
    )


def _add_track(commands: argparse._SubParsersAction[Parser]) -> None:
    track = commands.add_parser(
        "track", help="simulate the closed-loop tracking of a plan (Section 5 of the paper)"
    )
    add_plan_arguments(track)
    track.add_argument(
        "--initial",
        nargs=3,
        type=float,
        metavar=("X", "Y", "THETA_DEG"),
        help="start of the arm, at rest (default: the plan's start; with no plan arguments, "
        "the paper's tracking case 0.5 0.9 15)",
    )
    track.add_argument(
        "--initial-xi",
        type=float,
        metavar="XI0",
        help="the flat controller's initial xi [m/s^2] (default: XI_S)",
    )
    track.add_argument(
        "--initial-eta",
        type=float,
        default=0.0,
        metavar="ETA0",
        help="the flat controller's initial eta [m/s^3] (default: 0)",
    )
    track.add_argument(
        "--poles", type=float, default=-2.0, metavar="P", help="one pole for all [1/s] (-2)"
    )
    track.add_argument(
        "--measurements", choices=("state", "positions"), default="state",
        help="what the controller reads: the joint state, or the positions only (velocities "
        "estimated by its observer) (default: state)",
    )  # fmt: skip
    track.add_argument(
        "--latency", type=int, default=0, metavar="L",
        help="the controller predicts L periods ahead, the latency of your arm's loop (with "
        "--plant-delay L the plant has it) (default: 0)",
    )  # fmt: skip
    track.add_argument(
        "--velocity-noise", type=float, default=None, metavar="S",
        help="the measured velocities' noise [rad/s]: the controller filters them with its "
        "observer, weighed against the positions (default: taken as exact)",
    )  # fmt: skip
    track.add_argument(
        "--replan-delay", type=int, default=0, metavar="D",
        help="the robust controller adopts each periodic re-plan D periods after its request "
        "(default: 0, in the same period)",
    )  # fmt: skip
    track.add_argument(
        "--replan-worker", action="store_true",
        help="the robust controller's periodic re-plans in a worker process (with "
        "--replan-delay D >= 1): the update calls then meet a 1 ms deadline",
    )  # fmt: skip
    track.add_argument(
        "--safety", choices=("on", "off"), default="on",
        help="the safety layer: the URDF's limits and a safe stop (default: on)",
    )  # fmt: skip
    track.add_argument("--dt", type=float, default=1e-3, help="integration step [s] (1e-3)")
    track.add_argument(
        "--control-period",
        type=float,
        metavar="P",
        help="sampled-data controller period [s] (default: continuous)",
    )
    track.add_argument(
        "--integrator",
        choices=("rk4", "rk45"),
        default="rk4",
        help="the plant's integrator: fixed-step RK4 or adaptive Dormand-Prince (default: rk4)",
    )
    track.add_argument(
        "--controller",
        choices=tuple(CONTROLLERS),
        default="flat",
        help="tracking controller (default: flat, the paper's; others need --control-period, "
        "default 1 ms for them)",
    )
    add_plant_arguments(track)
    track.add_argument("--t-end", type=float, metavar="T_END", help="end time [s] (default: T)")
    track.add_argument(
        "--out", type=Path, metavar="FILE",
        help="write the run as CSV, or as a ROS 2 bag (.mcap: sensor_msgs/JointState at the "
        "control rate, the CP on topics of its own)",
    )  # fmt: skip
    track.add_argument(
        "--html", type=Path, metavar="FILE.html", help="write the animated 3D scene (offline)"
    )


def _add_robustness(commands: argparse._SubParsersAction[Parser]) -> None:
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
    robustness.add_argument(
        "--scenarios", nargs="+", metavar="NAME",
        help="only these rows of the table, by name ('exact', 'mass x1.1', ...; default: all)",
    )  # fmt: skip
    from passive_arm._cli_benchmark import add_benchmark_arguments

    add_benchmark_arguments(robustness)


def _add_ur5(commands: argparse._SubParsersAction[Parser]) -> None:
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


def _add_demo(commands: argparse._SubParsersAction[Parser]) -> None:
    demo = commands.add_parser("demo", help="the paper's two planning examples on the 3R arm")
    demo.add_argument(
        "--out",
        type=Path,
        default=Path("passive-arm-demo"),
        metavar="DIR",
        help="output folder for CSVs and figures (default: ./passive-arm-demo)",
    )


CONTROLLER_FLAGS = {
    "--initial-xi": "xi0",
    "--initial-eta": "eta0",
    "--poles": "poles",
    "--measurements": "measurements",
    "--latency": "latency",
    "--velocity-noise": "velocity_noise",
    "--replan-delay": "replan_delay",
    "--replan-worker": "replan_worker",
    "--safety": "safety",
}
"""The track command's controller flags and the controller option each sets; a flag is passed to
every kind that takes the option (:func:`~passive_arm.controllers.controller_options`)."""


def _add_sweep(commands: argparse._SubParsersAction[Parser]) -> None:
    sweep = commands.add_parser(
        "sweep", help="many runs or plans at once, in-process or on a Dask cluster; CSV and plot"
    )
    kinds = sweep.add_subparsers(dest="sweep", required=True, parser_class=Parser)
    robustness = kinds.add_parser(
        "robustness", help="Monte Carlo: track a plan on random plants from offset starts"
    )
    robustness.add_argument(
        "--robot", choices=ROBOT_NAMES, default="rrr",
        help="the arm; its task: the paper's rest-to-rest plan, or a preset's demo (default: rrr)",
    )  # fmt: skip
    for flag, kind, default, help_text in (
        ("--runs", int, 100, "random plants (default: 100)"),
        ("--seed", int, 0, "seed of the whole sweep; each run has its own (default: 0)"),
        ("--mass-spread", float, 0.1, "masses and inertias x U(1-S, 1+S) (default: 0.1)"),
        ("--K-spread", float, 0.05, "K x U(1-S, 1+S) (default: 0.05)"),
        ("--damping-max", float, 0.01, "passive damping U(0, B) [N m s/rad] (default: 0.01)"),
        ("--initial-error", float, 0.0, "initial offset of the link-3 base [m] (default: 0)"),
        ("--tolerance", float, 0.01, "success: CP error at T within this [m] (default: 0.01)"),
        ("--duration", float, None, "the task's duration T [s] (default: the task's)"),
    ):
        robustness.add_argument(flag, type=kind, default=default, help=help_text)
    robustness.add_argument(
        "--controller", nargs="+", choices=tuple(CONTROLLERS), default=["flat"], metavar="K",
        help=f"controllers side by side ({', '.join(CONTROLLERS)}; default: flat)",
    )  # fmt: skip
    robustness.add_argument(
        "--noise", nargs=2, type=float, metavar=("SQ", "SQD"),
        help="measurement noise std on positions and velocities (runs one by one)",
    )  # fmt: skip
    workspace = kinds.add_parser(
        "workspace", help="a map of plans from one start to a grid of goals at rest"
    )
    add_arm_arguments(workspace)
    workspace.add_argument(
        "--start", nargs=3, type=float, metavar=("X", "Y", "THETA_DEG"),
        help="start at rest (default: the paper's, or the preset demo's)",
    )  # fmt: skip
    workspace.add_argument("--goal-theta", type=float, metavar="DEG", help="default: the start's")
    workspace.add_argument("--duration", type=float, metavar="T", help="[s] (default: 10 or demo)")
    for name in ("xi", "eta"):
        workspace.add_argument(
            f"--{name}", nargs=2, type=float, metavar=("START", "GOAL"),
            help=f"compensator {name} (default: the demo's; with --start, the planner's)",
        )  # fmt: skip
    for axis in ("x", "y"):
        workspace.add_argument(
            f"--{axis}-range", nargs=2, type=float, metavar=("LOW", "HIGH"),
            help=f"goal {axis} [m] (default: the box the arm reaches)",
        )  # fmt: skip
    workspace.add_argument(
        "--grid", nargs=2, type=int, default=[21, 21], metavar=("NX", "NY"),
        help="goals along x and y (default: 21 21)",
    )  # fmt: skip
    workspace.add_argument("--torque-limit", nargs=2, type=float, metavar=("TAU1", "TAU2"),
                           help="also the shortest duration within these limits")  # fmt: skip
    workspace.add_argument("--velocity-limit", type=float, metavar="QD", help="[rad/s or m/s]")
    workspace.add_argument(
        "--value", choices=("min_gamma", "peak_tau1", "peak_tau2", "shortest_duration"),
        default="min_gamma", help="what --plot colours (default: min_gamma)",
    )  # fmt: skip
    for sub in (robustness, workspace):
        where = sub.add_mutually_exclusive_group()
        where.add_argument("--workers", type=int, metavar="W", help="W local worker processes")
        where.add_argument(
            "--scheduler", metavar="ADDR",
            help="a running Dask scheduler, tcp://host:port (default: $DASK_SCHEDULER_ADDRESS; "
            "neither: in-process)",
        )  # fmt: skip
        sub.add_argument("--timeout", type=float, default=10.0, help="to reach it [s] (10)")
        sub.add_argument("--chunk-size", type=int, metavar="N", help="cases per chunk")
        sub.add_argument(
            "--out", type=Path, required=True, metavar="FILE.csv", help="the table, as CSV"
        )
        sub.add_argument(
            "--plot", type=Path, metavar="FILE.png", help="write the sweep's picture as PNG"
        )
