"""The paper's examples on the bundled 3R arm (planning and tracking): CSVs, figures, summaries.

``run_demo("out")`` is what ``passive-arm demo`` does; notebooks can call it as it is.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from matplotlib.figure import Figure

from passive_arm import plots
from passive_arm._numbers import FRACTION, callback
from passive_arm.export import path_of, staged_folder, write_plan_csv
from passive_arm.model import load_arm
from passive_arm.simulation import TrackingResult
from passive_arm.summary import PlanSummary, summarize
from passive_arm.tasks import MOTION_TO_REST, REST_TO_REST, TRACKING_START, MotionTask
from passive_arm.tracking import track, tracking_summary

DEFAULT_OUTPUT = Path("passive-arm-demo")

# (task, figure number, file stem, plot kind, caption of the paper)
_FIGURES: tuple[tuple[MotionTask, int, str, str], ...] = (
    (REST_TO_REST, 1, "cp", "Rest-to-rest planning: $y_1$ (solid), $y_2$ (dashed)"),
    (REST_TO_REST, 2, "link3", "Rest-to-rest planning: third link motion"),
    (REST_TO_REST, 3, "arm", "Rest-to-rest planning: 3R arm motion"),
    (REST_TO_REST, 4, "joints", "Rest-to-rest planning: joint angles"),
    (REST_TO_REST, 5, "torques", r"Rest-to-rest planning: $\tau_1$, $\tau_2$"),
    (MOTION_TO_REST, 6, "cp", "Motion-to-rest planning: $y_1$ (solid), $y_2$ (dashed)"),
    (MOTION_TO_REST, 7, "link3", "Motion-to-rest planning: third link motion"),
    (MOTION_TO_REST, 8, "arm", "Motion-to-rest planning: 3R arm motion"),
    (MOTION_TO_REST, 9, "joints", "Motion-to-rest planning: joint angles"),
)


@dataclass(frozen=True)
class DemoResult:
    """Files written by :func:`run_demo`, the summary of each planned task, the tracking run."""

    csv_files: tuple[Path, ...]
    figure_files: tuple[Path, ...]
    summaries: tuple[tuple[str, PlanSummary], ...]
    tracking: TrackingResult | None


def run_demo(
    out: str | Path = DEFAULT_OUTPUT,
    robot: str = "rrr",
    samples: int = 1001,
    progress: Callable[[str], None] | None = print,
    tracking_progress: Callable[[float], None] | None = None,
) -> DemoResult:
    """Plan the paper's two examples, track the first; write CSVs and figures to ``out``, all
    moved into it at the end (an interrupted run leaves its files as they were).

    ``progress`` receives one line per step (``None`` for silence); ``tracking_progress`` the
    fraction of the tracking run simulated (default: a line to ``progress`` every quarter).
    """
    callback("tracking_progress", tracking_progress, FRACTION)
    return _staged(
        out,
        progress,
        lambda stage, say: _demo(stage, robot, samples, say, tracking_progress or _quarters(say)),
    )


def _staged(
    out: str | Path,
    progress: Callable[[str], None] | None,
    write: Callable[[Path, Callable[[str], None]], DemoResult],
) -> DemoResult:
    """``write`` into a staged folder of ``out``, then the files moved into ``out``."""
    callback("progress", progress, "a line of text per step")
    folder = path_of(out)
    say = progress or (lambda _message: None)
    with staged_folder(folder) as stage:
        result = write(stage, lambda line: say(line.replace(str(stage), str(folder))))

    def moved(paths: tuple[Path, ...]) -> tuple[Path, ...]:
        return tuple(folder / path.name for path in paths)

    return dataclasses.replace(
        result, csv_files=moved(result.csv_files), figure_files=moved(result.figure_files)
    )


def _demo(
    out: Path,
    robot: str,
    samples: int,
    say: Callable[[str], None],
    tracking_progress: Callable[[float], None],
) -> DemoResult:
    arm = load_arm(robot)
    say(f"loaded '{robot}' ({arm.kind}, K = {arm.K:.4g} m) from {arm.urdf_path}")
    csv_files, figures, summaries = [], [], []
    samples_of, plans_of = {}, {}
    for task in (REST_TO_REST, MOTION_TO_REST):
        plan = plans_of[task.name] = task.plan(arm)
        sample = samples_of[task.name] = plan.sample(plan.times(samples))
        csv_files.append(write_plan_csv(sample, out / f"{task.name}.csv"))
        summary = summarize(plan, sample)
        summaries.append((task.name, summary))
        say(f"planned {task.name} (T = {task.duration:g} s) -> {csv_files[-1]}")
        for line in summary.lines():
            say(f"  {line}")
    for task, number, kind, caption in _FIGURES:
        sample = samples_of[task.name]
        title = f"Fig. {number}: {caption}"
        if kind == "cp":
            fig = plots.cp_outputs(sample, title)
        elif kind == "link3":
            fig = plots.link_motion(sample, arm.K, title)
        elif kind == "arm":
            fig = plots.arm_motion(sample, arm, title)
        elif kind == "joints":
            fig = plots.joint_angles(sample, arm, title)
        else:
            fig = plots.torques(sample, arm, title)
        figures.append(_save(fig, out / f"fig{number:02d}_{task.name}_{kind}.png", say))

    plan = plans_of[REST_TO_REST.name]
    start = TRACKING_START
    say(
        f"tracking the rest-to-rest plan from ({start.x:g} m, {start.y:g} m, "
        f"{math.degrees(start.theta):g} deg), poles at -2, continuous controller, RK4 at 1 ms"
    )
    result = track(plan, start, progress=tracking_progress)
    csv_files.append(out / "tracking.csv")
    result.write_csv(str(csv_files[-1]))
    for line in tracking_summary(result, plan):
        say(f"  {line}")
    tracking_figures = (
        (10, "link3", plots.tracking_link_motion(result, arm, _caption(10))),
        (11, "joints", plots.tracking_joints(result, plan, _caption(11), arm.joint_names)),
        (12, "torques", plots.tracking_torques(result, plan, _caption(12), arm.joint_names)),
        (13, "cp_error", plots.cp_error(result, _caption(13))),
    )
    for number, kind, fig in tracking_figures:
        figures.append(_save(fig, out / f"fig{number:02d}_tracking_{kind}.png", say))
    return DemoResult(tuple(csv_files), tuple(figures), tuple(summaries), result)


def _caption(number: int) -> str:
    return (
        f"Fig. {number}: Trajectory tracking: "
        + {
            10: "actual Cartesian motion of the third link",
            11: "actual vs. nominal joint variables",
            12: "actual vs. nominal joint torques",
            13: "CP error, poles at -2 (not in the paper)",
        }[number]
    )


def _quarters(say: Callable[[str], None]) -> Callable[[float], None]:
    done = {"quarter": -1}

    def report(fraction: float) -> None:
        quarter = int(4 * fraction)
        if quarter > done["quarter"]:
            done["quarter"] = quarter
            say(f"  simulated {25 * quarter}%")

    return report


def run_ur5_demo(
    out: str | Path = Path("passive-arm-ur5"), progress: Callable[[str], None] | None = print
) -> DemoResult:
    """Plan the UR5 sub-arm's two motions (with and without gravity); CSVs, figures, summaries."""
    return _staged(out, progress, _ur5_demo)


def _ur5_demo(out: Path, say: Callable[[str], None]) -> DemoResult:
    from passive_arm import ur5

    csv_files, figures, summaries = [], [], []
    for gravity, make_task in ((True, ur5.rest_to_rest_task), (False, ur5.braking_task)):
        arm = ur5.load_ur5_subarm(gravity)
        task = make_task(arm)
        say(f"UR5 sub-arm, gravity {'on' if gravity else 'off'}: K = {arm.K:.4g} m; {task.name}")
        plan = task.plan(arm)
        sample = plan.sample(plan.times(1001))
        csv_files.append(write_plan_csv(sample, out / f"{task.name}.csv"))
        summary = summarize(plan, sample)
        summaries.append((task.name, summary))
        for line in summary.lines():
            say(f"  {line}")
        caption = _UR5_CAPTIONS[task.name]
        for kind, fig in (
            ("link3", plots.link_motion(sample, arm.K, f"UR5, {caption}: the passive wrist")),
            ("torques", plots.torques(sample, arm, f"UR5, {caption}: torques")),
        ):
            figures.append(_save(fig, out / f"{task.name}_{kind}.png", say))
    return DemoResult(tuple(csv_files), tuple(figures), tuple(summaries), None)


_UR5_CAPTIONS = {
    "ur5_rest_to_rest": "gravity on, the hanging wrist carried at rest in 4 s",
    "ur5_braking": "gravity off, the wrist sliding at 0.1 m/s brought to rest in 4 s",
}


def _save(fig: Figure, path: Path, say: Callable[[str], None]) -> Path:
    plots.save_figure(fig, path)
    say(f"wrote {path}")
    return path
