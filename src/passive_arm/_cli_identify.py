"""``passive-arm identify`` and ``passive-arm excite``, and the ROS 2 outputs of ``plan`` and
``track`` (``--out`` ending in .yaml or .mcap): thin layers over :mod:`passive_arm.identify` and
:mod:`passive_arm.recordings`."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from passive_arm._cli_arguments import (
    add_arm_arguments,
    add_plant_arguments,
    plant_from_arguments,
)
from passive_arm._cli_parser import Parser
from passive_arm.exceptions import IgnoredOptionError, OutputPathError
from passive_arm.export import STDOUT, check_output_path, write_csv
from passive_arm.identify import identify
from passive_arm.identify.excitation import ExcitationPlan, excitation_plan, sine_sweep
from passive_arm.identify.filtering import DEFAULT_CUTOFF
from passive_arm.identify.fit import MIN_SPEED
from passive_arm.identify.passive_response import passive_response
from passive_arm.identify.recording import record_excitation
from passive_arm.model import Arm, load_arm
from passive_arm.recordings import (
    DEFAULT_RATE,
    JointTrajectory,
    from_tracking,
    plan_trajectory,
    read_run,
    write_run,
    write_trajectory_bag,
    write_trajectory_yaml,
)
from passive_arm.recordings.joint_trajectory import ARGUMENT_LIMIT, sample_times
from passive_arm.simulation import TrackingResult
from passive_arm.trajectory import Plan

TRAJECTORY_SUFFIXES = (".yaml", ".yml", ".mcap")
"""``--out`` suffixes written as a JointTrajectory (plan, excite) or a bag (track, .mcap)."""
ROS_SUFFIXES = (*TRAJECTORY_SUFFIXES, ".db3")
"""``--out`` suffixes of ROS 2 files (a .db3 is refused: it needs its rosbag2 folder)."""
EXCITE_COLUMNS = ("t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "q3_nominal", "tau1", "tau2")
"""Columns of ``passive-arm excite --out FILE.csv``."""


def add_identify_commands(commands: argparse._SubParsersAction[Parser]) -> None:
    """Register ``identify`` and ``excite``."""
    _add_identify(commands)
    _add_excite(commands)


def _add_identify(commands: argparse._SubParsersAction[Parser]) -> None:
    found = commands.add_parser(
        "identify",
        help="identify the arm's inertial parameters, friction and K from a recorded run",
    )
    found.add_argument(
        "run",
        type=Path,
        metavar="RUN",
        help="the run: .csv (t,q1,q2,q3,tau1,tau2), .mcap, .db3 or a rosbag2 folder",
    )
    add_arm_arguments(found)
    found.add_argument(
        "--topic",
        help="the bag's sensor_msgs/JointState topic (default: /joint_states, or the only one)",
    )
    found.add_argument(
        "--cutoff",
        type=float,
        default=DEFAULT_CUTOFF,
        metavar="HZ",
        help=f"the zero-phase filter's cutoff (default: {DEFAULT_CUTOFF:g})",
    )
    found.add_argument(
        "--min-speed",
        type=float,
        default=MIN_SPEED,
        metavar="V",
        help=f"leave out a joint's equations below this speed (default: {MIN_SPEED:g})",
    )
    found.add_argument(
        "--torque-delay",
        type=float,
        metavar="S",
        help="how long after it is logged a torque acts (default: half a period)",
    )
    found.add_argument(
        "--out",
        type=Path,
        metavar="FILE.urdf",
        help="write the URDF with the identified values, everything else untouched",
    )


def _add_excite(commands: argparse._SubParsersAction[Parser]) -> None:
    excite = commands.add_parser(
        "excite", help="an excitation motion for the identification; optionally record it"
    )
    add_arm_arguments(excite)
    excite.add_argument("--duration", type=float, default=20.0, help="[s] (default: 20)")
    excite.add_argument("--harmonics", type=int, default=5, help="Fourier harmonics (default: 5)")
    excite.add_argument("--candidates", type=int, default=12, help="random tries (default: 12)")
    excite.add_argument("--seed", type=int, default=0, help="of the tries (default: 0)")
    excite.add_argument(
        "--velocity-limit",
        nargs=2,
        type=float,
        metavar=("QD1", "QD2"),
        help="default: half the URDF's",
    )
    excite.add_argument(
        "--torque-limit",
        nargs=2,
        type=float,
        metavar=("TAU1", "TAU2"),
        help="on the nominal model (default: the URDF's efforts)",
    )
    excite.add_argument(
        "--rate",
        type=float,
        metavar="HZ",
        help="samples per second of --out (default: 1000 for CSV, 20 otherwise)",
    )
    excite.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="FILE",
        help=".csv (the actuated motion, its derivatives and the nominal torques), "
        "or a JointTrajectory of the actuated joints (.yaml, .mcap)",
    )
    excite.add_argument(
        "--record",
        type=Path,
        metavar="RUN",
        help="also record it on a simulated plant (the plant options) as a run: .csv or .mcap",
    )
    add_plant_arguments(excite)


def _arm(args: argparse.Namespace) -> Arm:
    return load_arm(
        args.urdf if args.urdf is not None else (args.robot or "rrr"),
        actuated=args.actuated,
        passive=args.passive,
        lock=dict(args.lock),
        gravity=args.gravity == "on",
    )


def run_identify(args: argparse.Namespace) -> int:
    """Identify, print the table, write the URDF."""
    if args.out is not None:
        if args.out.suffix != ".urdf":
            raise OutputPathError(args.out, "the identified arm is a URDF", "end it with .urdf")
        check_output_path(args.out)
    arm = _arm(args)
    run = read_run(args.run, arm, args.topic)
    found = identify(arm, run, args.cutoff, args.min_speed, args.torque_delay)
    for line in found.lines():
        print(line)
    if args.out is not None:
        found.write_urdf(args.out)
        print(f"wrote the identified arm to {args.out}")
    return 0


def run_excite(args: argparse.Namespace) -> int:
    """Make the excitation, print its conditioning against a sine sweep, write it (and its
    recording on a simulated plant)."""
    for path in (args.out, args.record):
        if path is not None:
            check_output_path(path)
    if args.rate is not None and args.out.suffix not in (*TRAJECTORY_SUFFIXES, ".csv"):
        raise IgnoredOptionError("--rate", "sets the samples of --out only")
    arm = _arm(args)
    limits = {"velocity_limits": args.velocity_limit, "torque_limits": args.torque_limit}
    plan = excitation_plan(
        arm,
        args.duration,
        harmonics=args.harmonics,
        candidates=args.candidates,
        seed=args.seed,
        **limits,
    )
    sweep = sine_sweep(arm, args.duration, **limits)
    print(
        f"{arm.name}: excitation of {plan.duration:g} s, condition number {plan.condition:.3g} "
        f"(a sine sweep within the same limits: {sweep.condition:.3g})"
    )
    if args.out.suffix in TRAJECTORY_SUFFIXES:
        rate = DEFAULT_RATE if args.rate is None else args.rate
        _write_trajectory(excitation_trajectory(plan, rate), args.out)
    else:
        _write_excitation_csv(plan, 1000.0 if args.rate is None else args.rate, args.out)
    print(f"wrote the excitation to {args.out}")
    if args.record is not None:
        plant = plant_from_arguments(arm, args, seed=args.seed)
        run = record_excitation(plan, plant)
        write_run(run, args.record)
        print(f"recorded it on {plant.describe()}: {run.samples} samples to {args.record}")
    return 0


def _write_excitation_csv(plan: ExcitationPlan, rate: float, path: Path) -> None:
    response = passive_response(plan, rate)
    table = np.column_stack(
        [
            response.t,
            response.q[:, :2],
            response.qd[:, :2],
            response.qdd[:, :2],
            response.q[:, 2],
            response.tau[:, :2],
        ]
    )
    write_csv(path, EXCITE_COLUMNS, table)


def excitation_trajectory(plan: ExcitationPlan, rate: float) -> JointTrajectory:
    """The actuated joints of ``plan`` as a JointTrajectory (the passive joint is not commanded:
    its motion is what the excitation measures), with the nominal torques as feed-forward."""
    times = sample_times(plan.duration, rate)
    q, qd, qdd = plan.actuated(times)
    response = passive_response(plan, 1000.0)
    effort = np.column_stack(
        [np.interp(times, response.t, column) for column in response.tau[:, :2].T]
    )
    return JointTrajectory(
        (plan.arm.joint_names[0], plan.arm.joint_names[1]), times, q, qd, qdd, effort
    )


def _write_trajectory(trajectory: JointTrajectory, path: Path) -> None:
    if path.suffix not in TRAJECTORY_SUFFIXES:
        raise OutputPathError(
            path, "a JointTrajectory is written as YAML or MCAP", "end it with .yaml or .mcap"
        )
    if path.suffix == ".mcap":
        write_trajectory_bag(trajectory, path)
        return
    write_trajectory_yaml(trajectory, path)
    size = path.stat().st_size
    if size > ARGUMENT_LIMIT:
        print(
            f"note: {path} has {size // 1024} KiB, more than one command-line argument holds "
            f"({ARGUMENT_LIMIT // 1024} KiB): lower --rate, or write .mcap and ros2 bag play it"
        )


def is_ros_output(path: Path | None) -> bool:
    """Whether ``--out`` names a JointTrajectory or bag file (by its suffix)."""
    return path is not None and str(path) != STDOUT and path.suffix in ROS_SUFFIXES


def check_ros_output(command: str, path: Path | None) -> None:
    """Refuse, before the work, a ROS 2 ``--out`` that ``command`` does not write: a plan is a
    JointTrajectory (.yaml, .mcap), a run a bag (.mcap)."""
    if path is None or not is_ros_output(path):
        return
    if command == "plan" and path.suffix not in TRAJECTORY_SUFFIXES:
        raise OutputPathError(
            path, "a JointTrajectory is written as YAML or MCAP", "end it with .yaml or .mcap"
        )
    if command == "track" and path.suffix != ".mcap":
        raise OutputPathError(
            path, "a run is written as CSV or as a ROS 2 bag", "end it with .csv or .mcap"
        )


def write_plan_output(plan: Plan, args: argparse.Namespace) -> str:
    """Write ``plan`` to ``args.out`` as a JointTrajectory; the line to print."""
    rate = DEFAULT_RATE if args.rate is None else args.rate
    trajectory = plan_trajectory(plan, rate)
    _write_trajectory(trajectory, args.out)
    return f"wrote a JointTrajectory of {trajectory.time_from_start.size} points to {args.out}"


def check_plan_rate(args: argparse.Namespace) -> None:
    """``--rate`` applies to a .yaml or .mcap ``--out`` only."""
    if args.rate is not None and not is_ros_output(args.out):
        raise IgnoredOptionError("--rate", "sets the points of a .yaml or .mcap --out only")
    if args.rate is not None and not (math.isfinite(args.rate) and args.rate > 0.0):
        raise IgnoredOptionError("--rate", f"must be a positive number of Hz, got {args.rate}")


def write_track_output(
    result: TrackingResult, arm: Arm, period: float, dt: float, out: Path
) -> str:
    """Write a tracking run to ``out`` as a ROS 2 bag at the control rate; the line to print."""
    if out.suffix != ".mcap":
        raise OutputPathError(
            out, "a run is written as CSV or as a ROS 2 bag", "end it with .csv or .mcap"
        )
    run = from_tracking(result, arm, max(1, round(period / dt)))
    write_run(run, out)
    return f"wrote {run.samples} samples (sensor_msgs/JointState and the CP) to {out}"
