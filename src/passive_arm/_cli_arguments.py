"""The ``passive-arm`` command's argument groups shared by several commands: the plan, the arm,
its states, the compensator, the limits and the plant (:mod:`passive_arm._cli_parser` builds the
commands from them)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from passive_arm.model import Arm
from passive_arm.planner import DEFAULT_XI
from passive_arm.plants import ENGINES, Plant, make_plant
from passive_arm.presets import ROBOT_NAMES
from passive_arm.tasks import REST_TO_REST
from passive_arm.trajectory import check_samples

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


def plant_from_arguments(arm: Arm, args: argparse.Namespace, seed: int = 0) -> Plant:
    """The plant that :func:`add_plant_arguments`' options describe, for ``arm``."""
    return make_plant(
        arm,
        engine=args.engine,
        mass_scale=args.plant_mass_scale,
        K_scale=args.plant_K_scale,
        passive_damping=args.plant_passive_damping,
        friction=tuple(args.plant_friction),
        rotor_inertia=tuple(args.plant_rotor_inertia),
        delay=args.plant_delay,
        actuator_response=args.plant_actuator_response,
        torque_noise=args.plant_torque_noise,
        encoder_counts=args.plant_encoder_counts,
        urdf_friction=args.plant_urdf_friction == "on",
        noise=None if args.noise is None else (args.noise[0], args.noise[1]),
        seed=seed,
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
