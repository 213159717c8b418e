"""Figures of sweeps, drawn with matplotlib from a :class:`~passive_arm.sweeps.SweepTable`.

Like :mod:`passive_arm.plots`, each function returns a :class:`matplotlib.figure.Figure` built
without pyplot (headless and in notebooks alike), its title saying what was swept, its legend
beside or under the data.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from numpy.typing import NDArray

from passive_arm._plot_parts import (
    START_STYLE,
    effort_unit,
    legend_beside,
    new_figure,
)
from passive_arm._plot_parts import title as set_title
from passive_arm.exceptions import InvalidSweepError, UnknownChoiceError
from passive_arm.model import Arm
from passive_arm.robustness.benchmark import BenchmarkResult
from passive_arm.sweeps import RobustnessRow, SweepTable, WorkspaceRow, success_by_error_size

MAP_VALUES = {
    "min_gamma": r"min $|\gamma|$ [m/s$^2$]",
    "peak_tau1": r"peak $|\tau_1|$ [{unit1}]",
    "peak_tau2": r"peak $|\tau_2|$ [{unit2}]",
    "shortest_duration": "shortest duration within the limits [s]",
}
"""What a workspace map can colour, and its colour bar's label."""

REFUSALS: dict[str, tuple[str, str]] = {
    "WorkspaceError": ("out of reach or beyond a joint limit", "#8c8c8c"),
    "ArmSingularityError": ("through a singularity of the arm", "#8c564b"),
    "SingularityError": (r"$|\gamma|$ falls to zero on the way", "#d62728"),
    "CompensatorSignError": (r"$\gamma$ of two signs at start and goal", "#ff7f0e"),
    "OverLimitError": ("beyond the URDF's torque or speed limits", "#e377c2"),
    "UntrustedPlanError": ("a plan the checks cannot trust", "#17becf"),
}
"""Each refusal of a workspace map in words, with its colour, the same on every map."""
OTHER_REFUSAL = "#bcbd22"

_SIZE = (7.6, 5.6)  # [in]


def success_curves(
    table: SweepTable[RobustnessRow],
    tolerance: float = 0.01,
    bins: int = 5,
    title: str = "",
    robot: str = "",
) -> Figure:
    """Success rate within ``tolerance`` [m] against the size of the model error (binned, with
    the Wilson 95 % interval as error bars), one curve per controller; the title gives the
    ``robot``, the number of runs and the ranges of the plants' errors."""
    fig = new_figure(_SIZE[0], 4.4)
    ax = fig.add_subplot()
    cases = [row.case for row in table.rows]
    for kind in dict.fromkeys(case.controller for case in cases):
        size, rate, low, high = success_by_error_size(table, kind, bins, tolerance)
        if not any(c.error_size > 1e-9 for c in cases if c.controller == kind):
            size = np.zeros_like(size)  # no model error: one point at 0 %, not at a bin centre
        runs = sum(c.controller == kind for c in cases)
        ax.errorbar(
            100 * size, 100 * rate, yerr=100 * np.array([rate - low, high - rate]),
            marker="o", capsize=3, label=f"{kind} ({runs} runs)",
        )  # fmt: skip
    ax.set(
        xlabel="model error max(|mass scale - 1|, |K scale - 1|) [%]",
        ylabel=f"runs within {100 * tolerance:g} cm of the goal at T [%]",
        ylim=(-5, 105),
    )
    exact = all(case.error_size <= 1e-9 for case in cases)
    right = 1.0 if exact else ax.get_xlim()[1]
    ax.set_xlim(-0.05 * right, right)
    ax.grid(True, alpha=0.3)
    legend_beside(ax, title="controller\n(Wilson 95 %\nintervals)")
    set_title(fig, title or _robustness_title(table, robot), _SIZE[0])
    return fig


def _robustness_title(table: SweepTable[RobustnessRow], robot: str) -> str:
    cases = [row.case for row in table.rows]
    plants = len({c.run for c in cases})
    mass = max((abs(c.mass_scale - 1.0) for c in cases), default=0.0)
    k = max((abs(c.K_scale - 1.0) for c in cases), default=0.0)
    friction = max((c.passive_damping for c in cases), default=0.0)
    offset = max((math.hypot(c.offset_x, c.offset_y) for c in cases), default=0.0)
    errors = [
        f"mass within ±{100 * mass:.2g}\u00a0%" if mass > 1e-9 else "",
        f"K within ±{100 * k:.2g}\u00a0%" if k > 1e-9 else "",
        f"passive damping 0 to {friction:.2g}\u00a0N\u00a0m\u00a0s/rad" if friction > 0 else "",
    ]
    plant = ", ".join(e for e in errors if e) or "the exact model"
    who = f"{robot}: " if robot else ""
    return (
        f"{who}success against the model error, {plants} random plants ({plant}), initial "
        f"offset {offset:.3g}\u00a0m"
    )


def workspace_map(
    table: SweepTable[WorkspaceRow],
    value: str = "min_gamma",
    title: str = "",
    arm: Arm | None = None,
) -> Figure:
    """Heat map over the goal positions of ``value`` (one of :data:`MAP_VALUES`) where the
    plan exists, refused goals coloured by the reason (:data:`REFUSALS`, one colour per reason
    on every map), the start marked; the title names the ``arm``, the start, T and the goal
    angle. A ``shortest_duration`` map of a sweep made without limits is refused: it would be
    blank."""
    if value not in MAP_VALUES:
        raise UnknownChoiceError("map value", value, tuple(MAP_VALUES))
    rows = table.rows
    if not rows:
        raise InvalidSweepError("the table", "empty", "the rows of a workspace sweep")
    shown = np.array([getattr(row, value) for row in rows if row.feasible], dtype=float)
    if value == "shortest_duration" and shown.size and not np.isfinite(shown).any():
        raise InvalidSweepError(
            "a map of the shortest duration", "a sweep without limits (all NaN)",
            "the map of a sweep run with torque_limit or velocity_limit (--torque-limit)",
        )  # fmt: skip
    x, y = np.unique(table.column("goal_x")), np.unique(table.column("goal_y"))
    values, reasons = _grids(rows, x, y, value)
    fig = new_figure(*_SIZE)
    ax = fig.add_subplot()
    x_edges, y_edges = _edges(x, y), _edges(y, x)
    mesh = ax.pcolormesh(x_edges, y_edges, values, cmap="viridis", shading="flat")
    units = ("N m", "N m") if arm is None else tuple(effort_unit(k) for k in arm.joint_types[:2])
    label = MAP_VALUES[value].format(unit1=units[0], unit2=units[1])
    fig.colorbar(mesh, ax=ax, label=label, shrink=0.85)
    handles = _draw_refusals(ax, x_edges, y_edges, reasons)
    start = rows[0]
    (marker,) = ax.plot([start.start_x], [start.start_y], label="start", zorder=5, **START_STYLE)  # type: ignore[arg-type]
    ax.set(xlabel="goal x [m]", ylabel="goal y [m]", aspect="equal")
    ax.legend(
        handles=[marker, *handles], loc="upper center", bbox_to_anchor=(0.5, -0.12),
        borderaxespad=0.0, ncols=2, fontsize="small",
    )  # fmt: skip
    set_title(fig, title or _workspace_title(rows, arm), _SIZE[0])
    return fig


def _grids(
    rows: tuple[WorkspaceRow, ...], x: NDArray[np.float64], y: NDArray[np.float64], value: str
) -> tuple[NDArray[np.float64], NDArray[np.object_]]:
    """The value (NaN where refused) and the refusal's class name ("" where not) on the grid."""
    values = np.full((y.size, x.size), np.nan)
    reasons = np.full((y.size, x.size), "", dtype=object)
    for row in rows:
        i, j = np.searchsorted(y, row.goal_y), np.searchsorted(x, row.goal_x)
        if row.feasible:
            values[i, j] = getattr(row, value)
        else:
            reasons[i, j] = row.refusal
    return values, reasons


def _edges(centres: NDArray[np.float64], other: NDArray[np.float64]) -> NDArray[np.float64]:
    """Cell edges [m] around grid centres; a single centre gets the other axis's spacing, or
    0.1 m, so that a 1 x 1 grid still draws its cell."""
    if centres.size > 1:
        middle = 0.5 * (centres[1:] + centres[:-1])
        first, last = 2 * centres[0] - middle[0], 2 * centres[-1] - middle[-1]
        return np.concatenate([[first], middle, [last]])
    step = float(np.min(np.diff(other))) if other.size > 1 else 0.1
    return np.array([centres[0] - 0.5 * step, centres[0] + 0.5 * step])


def _draw_refusals(
    ax: object, x_edges: NDArray[np.float64], y_edges: NDArray[np.float64],
    reasons: NDArray[np.object_],
) -> list[Patch]:  # fmt: skip
    """Refused cells in the colour of their reason; the legend's patches, one per reason."""
    found = sorted({str(r) for r in reasons.flat if r}, key=lambda r: (r not in REFUSALS, r))
    handles = []
    for reason in found:
        words, colour = REFUSALS.get(reason, (f"refused: {reason}", OTHER_REFUSAL))
        mask = np.where(reasons == reason, 1.0, np.nan)
        ax.pcolormesh(x_edges, y_edges, mask, cmap=ListedColormap([colour]), shading="flat")  # type: ignore[attr-defined]
        handles.append(Patch(color=colour, label=words))
    return handles


def _workspace_title(rows: tuple[WorkspaceRow, ...], arm: Arm | None) -> str:
    start = rows[0]
    thetas = sorted({round(math.degrees(row.goal_theta), 6) for row in rows})
    goal = f"{thetas[0]:.4g}°" if len(thetas) == 1 else f"{thetas[0]:.4g}° to {thetas[-1]:.4g}°"
    durations = sorted({row.duration for row in rows})
    duration = f"{durations[0]:.4g} s" if len(durations) == 1 else "several durations"
    who = f"{arm.name}: " if arm is not None else ""
    return (
        f"{who}plans from rest at ({start.start_x:.3g} m, {start.start_y:.3g} m, "
        f"{math.degrees(start.start_theta):.4g}°) to goals at rest, link at {goal}, T = {duration}"
    )


def benchmark_curves(results: Sequence[BenchmarkResult]) -> Figure:
    """The robustness benchmark: for each axis, which levels each controller succeeded at (1)
    or not (0), one curve per controller; each panel's title gives the axis's scores, one legend
    under the panels names the controllers."""
    axes = results[0].axes
    columns = 4
    rows = -(-len(axes) // columns)
    fig = new_figure(3.2 * columns, 2.4 * rows + 0.8)
    grid = fig.subplots(rows, columns, squeeze=False)
    for k, axis in enumerate(axes):
        ax = grid[k // columns][k % columns]
        for n, result in enumerate(results):
            values, success = result.curve(axis.name)
            ax.step(values, success + 0.04 * n, where="mid", marker="o", ms=3, label=result.kind)
        ax.set(ylim=(-0.15, 1.25), yticks=(0, 1), yticklabels=("fail", "ok"))
        ax.set_xlabel(f"{axis.name}" + (f" [{axis.unit}]" if axis.unit else ""), fontsize=8)
        if axis.kind == "encoder":
            ax.set_xscale("log", base=2)
        scores = ", ".join(f"{r.kind} {r.score(axis.name):.2f}" for r in results)
        ax.set_title(f"score: {scores}", fontsize=7)
        ax.tick_params(labelsize=7)
    for k in range(len(axes), rows * columns):
        grid[k // columns][k % columns].set_visible(False)
    handles, labels = grid[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(results), fontsize="small")
    overall = ", ".join(f"{r.kind} {r.overall:.2f}" for r in results)
    set_title(fig, f"robustness benchmark, {results[0].arm}: overall {overall}", 3.2 * columns)
    return fig
