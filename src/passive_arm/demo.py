"""The paper's planning examples on the bundled 3R arm: CSVs, figures and summaries in one call.

``run_demo("out")`` is what ``passive-arm demo`` does; notebooks can call it as it is.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from passive_arm import plots
from passive_arm.exceptions import OutputPathError
from passive_arm.export import write_plan_csv
from passive_arm.model import load_arm
from passive_arm.summary import PlanSummary, summarize
from passive_arm.tasks import MOTION_TO_REST, REST_TO_REST, MotionTask

DEFAULT_OUTPUT = Path("passive-arm-demo")

# (task, figure number, file stem, plot kind, caption of the paper)
_FIGURES: tuple[tuple[MotionTask, int, str, str], ...] = (
    (REST_TO_REST, 1, "cp", "Rest-to-rest planning: $y_1$ (solid), $y_2$ (dashed)"),
    (REST_TO_REST, 2, "link3", "Rest-to-rest planning: third link motion"),
    (REST_TO_REST, 4, "joints", "Rest-to-rest planning: joint angles"),
    (REST_TO_REST, 5, "torques", r"Rest-to-rest planning: $\tau_1$, $\tau_2$"),
    (MOTION_TO_REST, 6, "cp", "Motion-to-rest planning: $y_1$ (solid), $y_2$ (dashed)"),
    (MOTION_TO_REST, 7, "link3", "Motion-to-rest planning: third link motion"),
    (MOTION_TO_REST, 9, "joints", "Motion-to-rest planning: joint angles"),
)


@dataclass(frozen=True)
class DemoResult:
    """Files written by :func:`run_demo` and the summary of each planned task."""

    csv_files: tuple[Path, ...]
    figure_files: tuple[Path, ...]
    summaries: tuple[tuple[str, PlanSummary], ...]


def run_demo(
    out: str | Path = DEFAULT_OUTPUT,
    robot: str = "rrr",
    samples: int = 1001,
    progress: Callable[[str], None] | None = print,
) -> DemoResult:
    """Plan the paper's rest-to-rest and motion-to-rest examples; write CSVs and figures to ``out``.

    ``progress`` receives one line per step (``None`` for silence).
    """
    say = progress or (lambda _message: None)
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OutputPathError(out, error.strerror or str(error)) from None
    arm = load_arm(robot)
    say(f"loaded '{robot}' ({arm.kind}, K = {arm.K:.4g} m) from {arm.urdf_path}")
    csv_files, figures, summaries = [], [], []
    samples_of = {}
    for task in (REST_TO_REST, MOTION_TO_REST):
        plan = task.plan(arm)
        sample = plan.sample(plan.times(samples))
        samples_of[task.name] = sample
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
        elif kind == "joints":
            fig = plots.joint_angles(sample, arm.joint_names, title)
        else:
            fig = plots.torques(sample, arm.joint_names, title)
        path = out / f"fig{number:02d}_{task.name}_{kind}.png"
        fig.savefig(path, dpi=110)
        figures.append(path)
        say(f"wrote {path}")
    return DemoResult(tuple(csv_files), tuple(figures), tuple(summaries))
