"""The ``passive-arm`` command's arguments: one parser, one function per command or group."""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path
from typing import Any, NoReturn

from passive_arm.controllers import CONTROLLERS
from passive_arm.planner import DEFAULT_XI
from passive_arm.plants import ENGINES
from passive_arm.presets import ROBOT_NAMES
from passive_arm.tasks import REST_TO_REST
from passive_arm.trajectory import check_samples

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


PLAN_OPTIONS = (
    "--robot", "--urdf", "--actuated", "--passive", "--lock", "--gravity", "--start",
    "--start-velocity", "--goal", "--goal-velocity", "--duration", "--xi", "--eta", "--branch",
    "--optimize", "--margin", "--torque-limit", "--velocity-limit", "--keep-path",
    "--allow-over-limits",
)  # fmt: skip


def add_plan_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments that make a plan: the arm, the two states, the timing and the compensator."""
    for add in (add_arm_arguments, _add_state_arguments, _add_compensator_arguments):
        add(parser)
    _add_limit_arguments(parser)


def add_arm_arguments(parser: argparse.ArgumentParser) -> None:
    robot = parser.add_mutually_exclusive_group()
    robot.add_argument(
        "--robot",
        choices=ROBOT_NAMES,
        help="bundled arm or example-robot-data preset (default: rrr)",
    )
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
        action=LockAction,
        type=lock_value,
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


def _add_state_arguments(parser: argparse.ArgumentParser) -> None:
    for end, state in (("start", REST_TO_REST.start), ("goal", REST_TO_REST.goal)):
        position = [state.x, state.y, round(math.degrees(state.theta), 9)]
        parser.add_argument(
            f"--{end}",
            nargs=3,
            type=float,
            metavar=("X", "Y", "THETA_DEG"),
            help=f"{end} of the passive joint (link-3 base) in the plane frame [m] and link "
            f"angle [deg] (default: the paper's {' '.join(f'{v:g}' for v in position)}; for a "
            "preset with gravity, its demo task's)",
        )
        parser.add_argument(
            f"--{end}-velocity",
            nargs=3,
            type=float,
            metavar=("XD", "YD", "THETAD_DEG_S"),
            default=[0.0, 0.0, 0.0],
            help=f"{end} velocity [m/s, m/s, deg/s] (default: rest)",
        )


def _add_compensator_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--duration",
        type=float,
        metavar="T",
        help=f"duration T [s] (default: {REST_TO_REST.duration:g}; for a preset with gravity, its "
        "demo task's)",
    )
    for name, values, unit, default, note in (
        ("xi", DEFAULT_XI, "m/s^2", None, "; with gravity in the plane -e.g at each end, with "
         "which a hanging link's CP starts and ends without acceleration"),
        ("eta", REST_TO_REST.eta, "m/s^3", list(REST_TO_REST.eta), ""),
    ):  # fmt: skip
        parser.add_argument(
            f"--{name}",
            nargs=2,
            type=float,
            default=default,
            metavar=(f"{name.upper()}_S", f"{name.upper()}_G"),
            help=f"compensator {name} at start and goal [{unit}] (default: "
            f"{' '.join(f'{v:g}' for v in values)}{note})",
        )
    parser.add_argument(
        "--branch",
        choices=("auto", "+1", "-1"),
        default="auto",
        help="inverse-kinematics branch: sign of the actuated Jacobian determinant",
    )


def _add_limit_arguments(parser: argparse.ArgumentParser) -> None:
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
        "--allow-over-limits",
        action="store_true",
        help="keep a plan whose torques or joint speeds exceed the URDF's effort or velocity "
        "limits (refused by default), with a warning",
    )
    parser.add_argument(
        "--margin",
        type=float,
        default=0.05,
        help="smallest |gamma| [m/s^2] allowed with --optimize torque (default: 0.05)",
    )


def add_plant_arguments(parser: argparse.ArgumentParser) -> None:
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
        "--plant-passive-damping",
        type=float,
        default=0.0,
        metavar="B",
        help="viscous friction on the plant's passive joint [N m s/rad], added to the URDF's "
        "(default: 0)",
    )
    parser.add_argument(
        "--plant-friction",
        nargs=3,
        type=float,
        default=(0.0, 0.0, 0.0),
        metavar=("F1", "F2", "F3"),
        help="dry (Coulomb) friction on the plant's three joints [N m or N], added to the "
        "URDF's (default: none)",
    )
    parser.add_argument(
        "--plant-rotor-inertia",
        nargs=2,
        type=float,
        default=(0.0, 0.0),
        metavar=("I1", "I2"),
        help="rotor inertia of the plant's two actuators [kg m^2 or kg] (default: none)",
    )
    parser.add_argument(
        "--plant-delay",
        type=int,
        default=0,
        metavar="L",
        help="the plant's torques arrive L control periods late (default: 0)",
    )
    parser.add_argument(
        "--plant-actuator-response",
        type=float,
        default=1.0,
        metavar="K",
        help="first-order actuators: tau <- tau + K (tau_cmd - tau) each period, in (0, 2] "
        "(default: 1, ideal)",
    )
    parser.add_argument(
        "--plant-torque-noise",
        type=float,
        default=0.0,
        metavar="SIGMA",
        help="Gaussian noise on the applied torques [N m or N] (default: 0)",
    )
    parser.add_argument(
        "--plant-encoder-counts",
        type=int,
        metavar="N",
        help="the plant's positions are read by encoders of N counts per revolution",
    )
    parser.add_argument(
        "--plant-urdf-friction",
        choices=("on", "off"),
        default="on",
        help="'off' leaves out the joint damping and friction the URDF declares, which the "
        "plant applies by default",
    )
    parser.add_argument(
        "--noise",
        nargs=2,
        type=float,
        metavar=("SQ", "SQD"),
        help="Gaussian measurement noise: standard deviations on positions [rad or m] and "
        "velocities [rad/s or m/s]",
    )


class LockAction(argparse._AppendAction):
    """``--lock NAME=VALUE``, repeatable, each joint at most once: a second value for the same
    joint is refused (it would silently replace the first)."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        name, value = values
        for locked, first in getattr(namespace, self.dest) or []:
            if locked == name:
                parser.error(
                    f"argument --lock: joint '{name}' is locked twice ({first:g} and "
                    f"{value:g}); lock each joint once"
                )
        super().__call__(parser, namespace, values, option_string)


def sample_count(text: str) -> int:
    try:
        samples = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    try:
        return check_samples(samples)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def lock_value(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not name or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE with a finite number, got '{text}'")
    return name, number
