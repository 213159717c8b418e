"""Every figure, rendered, checked for what a reader needs, from the artists' extents on the
canvas: text (titles included) inside it, legends beside the data and not on it, a colour bar
with its unit where colour encodes a value, the start and the goal marked, each joint's unit.

The plans are the paper's (sampled coarsely); the tracking runs are made up from the plan (the
figures are the subject here, not the controller: the tracking tests simulate).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import QuadMesh
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

from passive_arm import REST_TO_REST, load_arm, plots, ur5
from passive_arm.exceptions import InvalidSweepError
from passive_arm.model import Arm
from passive_arm.results import TrackingResult
from passive_arm.sweep_plots import REFUSALS, benchmark_curves, success_curves, workspace_map
from passive_arm.sweeps import RobustnessCase, RobustnessRow, SweepTable, WorkspaceRow
from passive_arm.trajectory import Plan, PlanSample

TIME = "time [s]"


def _rendered(fig: Figure) -> Figure:
    fig.set_dpi(60)
    FigureCanvasAgg(fig).draw()
    return fig


def _inside(box: Bbox, canvas: Bbox) -> bool:
    return bool(
        canvas.x0 <= box.x0 and box.x1 <= canvas.x1 and canvas.y0 <= box.y0 and box.y1 <= canvas.y1
    )


def _check_reader_needs(fig: Figure, colour_label: str | None) -> None:
    """Text inside the canvas; every legend outside its axes' plotting area; a colour bar
    labelled ``colour_label`` (None: no colour bar)."""
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox.padded(1.0)
    assert fig.get_suptitle(), "the figure has a title"
    drawn = [fig._suptitle.get_window_extent(renderer)]
    drawn += [ax.get_tightbbox(renderer) for ax in fig.axes if ax.get_visible()]  # + its text
    for box in drawn:
        assert box is not None and _inside(box, canvas), (box, canvas)
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    if colour_label is None:
        assert not bars
    else:
        assert len(bars) == 1 and colour_label in bars[0].get_ylabel()
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None:
            overlap = Bbox.intersection(legend.get_window_extent(renderer), ax.bbox)
            assert overlap is None or overlap.width * overlap.height < 1.0, "legend on the data"
    for legend in fig.legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            overlap = Bbox.intersection(box, ax.bbox) if ax.get_visible() else None
            assert overlap is None or overlap.width * overlap.height < 1.0, "legend on a panel"


def _labels(fig: Figure) -> list[str]:
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]


@pytest.fixture(scope="module")
def rrr() -> Arm:
    return load_arm("rrr")


@pytest.fixture(scope="module")
def plan(rrr: Arm) -> Plan:
    return REST_TO_REST.plan(rrr)


@pytest.fixture(scope="module")
def sample(plan: Plan) -> PlanSample:
    return plan.sample(plan.times(201))


@pytest.fixture(scope="module")
def run(plan: Plan) -> TrackingResult:
    """The plan's own motion, with a CP error decaying as exp(-2 t) from 7.6 cm."""
    t = plan.times(201)
    joints = plan.joints(t)
    reference = plan.sample(t).flat[:, 0]
    error = 0.076 * np.exp(-2.0 * t)[:, None] * np.array([0.3, -0.95])
    modes = np.zeros(t.size, dtype=np.int8)
    return TrackingResult(
        t, joints.q, joints.qd, plan.torques(t)[:, :2], reference - error, reference, modes, ()
    )


def _time_figures(
    rrr: Arm, plan: Plan, sample: PlanSample, run: TrackingResult
) -> dict[str, Callable[[], Figure]]:
    return {
        "cp": lambda: plots.cp_outputs(sample, "Fig. 1: rest-to-rest planning: CP outputs"),
        "joints": lambda: plots.joint_angles(sample, rrr, "Fig. 4: joint angles"),
        "torques": lambda: plots.torques(sample, rrr, "Fig. 5: torques with the singularity"),
        "tracking joints": lambda: plots.tracking_joints(run, plan, "Fig. 11: joints"),
        "tracking torques": lambda: plots.tracking_torques(run, plan, "Fig. 12: torques"),
        "cp error": lambda: plots.cp_error(run, "Fig. 13: CP tracking error (poles at -2)"),
    }


def test_every_time_figure_has_its_title_legend_and_units(
    rrr: Arm, plan: Plan, sample: PlanSample, run: TrackingResult
) -> None:
    for name, draw in _time_figures(rrr, plan, sample, run).items():
        fig = _rendered(draw())
        _check_reader_needs(fig, None)
        labels = " ".join(ax.get_ylabel() for ax in fig.axes) + " ".join(_labels(fig))
        assert "rad or m" not in labels and "N m] or" not in labels, name
    torques = plots.torques(sample, rrr, "Fig. 5")
    assert [ax.get_ylabel() for ax in torques.axes] == ["torque [N m]", r"$|\gamma|$ [m/s$^2$]"]
    gamma = torques.axes[1].lines[0].get_ydata()
    assert np.ptp(torques.axes[1].get_ylim()) < 1.2 * np.max(gamma)  # |gamma| fills its panel


def test_joint_units_follow_the_joint_kind() -> None:
    rpr = load_arm("rpr")
    sample = REST_TO_REST.plan(rpr).sample(np.linspace(0.0, 10.0, 51))
    joints = plots.joint_angles(sample, rpr, "joints of the RPR arm")
    labels = _labels(joints)
    assert "[rad]" in labels[0] and "[m]" in labels[1] and "[rad]" in labels[2]
    assert joints.axes[0].get_ylabel() == "joint coordinate (units in the legend)"
    efforts = _labels(plots.torques(sample, rpr, "efforts of the RPR arm"))
    assert "[N m]" in efforts[0] and "[N]" in efforts[1]


@pytest.mark.parametrize("kind", ["link", "arm", "tracking link"])
def test_plane_figures_show_time_by_a_colour_bar_and_mark_start_and_goal(
    kind: str, rrr: Arm, plan: Plan, sample: PlanSample, run: TrackingResult
) -> None:
    long_title = "Fig. 10: Trajectory tracking: actual Cartesian motion of the third link"
    fig = {
        "link": lambda: plots.link_motion(sample, rrr.K, "Fig. 2: third link motion"),
        "arm": lambda: plots.arm_motion(sample, rrr, "Fig. 3: Rest-to-rest: 3R arm motion"),
        "tracking link": lambda: plots.tracking_link_motion(run, rrr, long_title),
    }[kind]()
    _check_reader_needs(_rendered(fig), TIME)
    labels = _labels(fig)
    assert any(t.startswith("start") for t in labels) and any(t.startswith("goal") for t in labels)


def test_the_arm_poses_are_few_their_links_told_apart_and_fading(
    rrr: Arm, sample: PlanSample
) -> None:
    ax = plots.arm_motion(sample, rrr, "Fig. 3").axes[0]
    widths = [line.get_linewidth() for line in ax.lines]
    poses = widths.count(plots.LINK_STYLES[0]["lw"]) - 1  # one more in the legend's handles
    assert poses <= 8
    assert len({style["lw"] for style in plots.LINK_STYLES}) == 3
    link_one = [ln for ln in ax.lines if ln.get_linewidth() == plots.LINK_STYLES[0]["lw"]]
    alphas = [ln.get_color()[3] for ln in link_one if len(ln.get_xdata()) == 2]
    assert alphas == sorted(alphas) and alphas[0] < 0.5 < alphas[-1] == pytest.approx(1.0)


@pytest.mark.parametrize("gravity", [True, False])
def test_the_ur5_figures_are_square_and_show_gamma(gravity: bool) -> None:
    arm = ur5.load_ur5_subarm(gravity)
    task = (ur5.rest_to_rest_task if gravity else ur5.braking_task)(arm)
    plan = task.plan(arm)
    sample = plan.sample(plan.times(101))
    link = _rendered(plots.link_motion(sample, arm.K, "UR5: the passive wrist"))
    _check_reader_needs(link, TIME)
    box = link.axes[0].get_window_extent()
    assert 0.8 < box.width / box.height < 1.25, "a square panel, not a strip"
    torques = _rendered(plots.torques(sample, arm, "UR5: torques"))
    _check_reader_needs(torques, None)
    low, high = torques.axes[1].get_ylim()
    gamma = np.abs(sample.link.gamma)
    assert low <= gamma.min() and gamma.max() < high  # inside the panel, not on its edge


def _workspace_table(reasons: dict[tuple[int, int], str], n: int = 3) -> SweepTable[WorkspaceRow]:
    rows = []
    for i in range(n):
        for j in range(n):
            refusal = reasons.get((i, j), "")
            gamma = math.nan if refusal else 0.01 * (1 + i + j)
            rows.append(WorkspaceRow(
                len(rows), 0.5, 1.0, 0.0, 0.5 + 0.5 * j, 1.0 + 0.5 * i, math.radians(45.0),
                10.0, not refusal, refusal, "", gamma, 10.0 * i, 3.0 * j, math.nan,
            ))  # fmt: skip
    return SweepTable(tuple(rows))


def _patch_colours(fig: Figure) -> dict[str, tuple[float, ...]]:
    legend = fig.axes[0].get_legend()
    return {
        text.get_text(): tuple(handle.get_facecolor())
        for text, handle in zip(legend.get_texts(), legend.legend_handles, strict=True)
        if text.get_text() != "start"
    }


def test_workspace_maps_name_what_they_show_and_give_each_reason_one_colour(rrr: Arm) -> None:
    first = _rendered(workspace_map(_workspace_table({(0, 0): "WorkspaceError"}), arm=rrr))
    second = _rendered(
        workspace_map(
            _workspace_table({(1, 1): "SingularityError", (2, 2): "WorkspaceError"}), arm=rrr
        ),
    )
    for fig in (first, second):
        _check_reader_needs(fig, "m/s$^2$")
        heading = fig.get_suptitle()
        assert heading.startswith("rrr: plans from rest at (0.5 m, 1 m, 0°)")
        assert "link at 45°" in heading and "T = 10 s" in heading
        assert not any("Error" in label for label in _labels(fig))
    words = REFUSALS["WorkspaceError"][0]
    assert _patch_colours(first)[words] == _patch_colours(second)[words]
    assert len(set(_patch_colours(second).values())) == 2
    assert r"$|\gamma|$" in first.axes[1].get_ylabel()  # gamma typeset, the colour bar's unit


def test_a_map_of_one_goal_draws_its_cell_and_a_blank_map_is_refused(rrr: Arm) -> None:
    one = SweepTable((_workspace_table({}, n=1).rows[0],))
    fig = workspace_map(one, arm=rrr)
    mesh = next(c for c in fig.axes[0].collections if isinstance(c, QuadMesh))
    cell = mesh.get_coordinates()
    assert np.isfinite(mesh.get_array()).sum() == 1
    assert np.ptp(cell[..., 0]) > 0 and np.ptp(cell[..., 1]) > 0
    with pytest.raises(InvalidSweepError, match="a sweep run with torque_limit or velocity"):
        workspace_map(_workspace_table({}), "shortest_duration")


def _robustness_table(sizes: list[float]) -> SweepTable[RobustnessRow]:
    """Made-up runs of the flat controller: within 1 cm where the model error is below 2 %."""
    rows = []
    for k, s in enumerate(sizes):
        case = RobustnessCase(k, k, 1.0 + s, 1.0 - s, 0.004 * k / len(sizes), 0.01, 0.0, "flat", k)
        ok = s < 0.02
        event = "end_of_plan" if ok else "singularity"
        row = RobustnessRow(
            case=case, final_error=0.001 if ok else 1.0, max_error=0.1, first_event=event,
            first_event_time=1.0, stopped=not ok, outcome="tracked" if ok else "held",
            peak_tau1=1.0, peak_tau2=1.0, peak_speed=1.0,
        )  # fmt: skip
        rows.append(row)
    return SweepTable(tuple(rows))


def test_success_curves_say_robot_runs_ranges_and_interval() -> None:
    fig = _rendered(success_curves(_robustness_table([0.01, 0.03, 0.05, 0.07]), robot="panda"))
    _check_reader_needs(fig, None)
    heading = fig.get_suptitle().replace("\u00a0", " ")
    assert heading.startswith("panda: success against the model error, 4 random plants")
    assert "mass within ±7 %" in heading and "damping 0 to 0.003 N m s/rad" in heading
    assert "Wilson 95 %" in fig.axes[0].get_legend().get_title().get_text().replace("\n", " ")
    exact = success_curves(_robustness_table([0.0, 0.0, 0.0]), robot="rrr")
    points = exact.axes[0].lines[0].get_xdata()
    assert list(points) == [0.0]  # zero model error at 0 %, not at 1e-11 %
    assert "mass within" not in exact.get_suptitle() and "K within" not in exact.get_suptitle()


def test_the_benchmark_curves_keep_their_legend_off_the_panels() -> None:
    """Made-up results of two controllers on five axes (the benchmark's runs are tested in
    tests/test_robustness.py): one legend, under the panels; each panel's scores in its title."""
    from passive_arm.robustness.axes import Axis
    from passive_arm.robustness.benchmark import BenchmarkResult

    axes = tuple(Axis(f"axis {k}", "m", (0.0, 0.5, 1.0), 1.0, "mass_scale") for k in range(5))
    results = []
    for kind, worst in (("flat", 1), ("robust", 3)):
        rows = tuple(
            SimpleNamespace(case=SimpleNamespace(axis=a.name, step=j, value=v), success=j < worst)
            for a in axes
            for j, v in enumerate(a.values)
        )
        results.append(BenchmarkResult(kind, "panda", axes, rows))
    fig = _rendered(benchmark_curves(results))
    _check_reader_needs(fig, None)
    assert len(fig.legends) == 1 and [t.get_text() for t in fig.legends[0].get_texts()] == [
        "flat", "robust",
    ]  # fmt: skip
    assert fig.axes[0].get_title() == "score: flat 0.33, robust 1.00"
