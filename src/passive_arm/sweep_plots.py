"""Figures of sweeps, drawn with matplotlib from a :class:`~passive_arm.sweeps.SweepTable`.

Like :mod:`passive_arm.plots`, each function returns a :class:`matplotlib.figure.Figure` built
without pyplot (headless and in notebooks alike).
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from passive_arm.sweeps import RobustnessRow, SweepTable, WorkspaceRow, success_by_error_size

MAP_VALUES = {
    "min_gamma": "min |gamma| [m/s^2]",
    "peak_tau1": "peak |tau1| [N m or N]",
    "peak_tau2": "peak |tau2| [N m or N]",
    "shortest_duration": "shortest duration within the limits [s]",
}
_REFUSAL_COLOURS = ("#d62728", "#7f7f7f", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22")


def success_curves(
    table: SweepTable[RobustnessRow], tolerance: float = 0.01, bins: int = 5, title: str = ""
) -> Figure:
    """Success rate within ``tolerance`` [m] against the size of the model error (binned, with
    the Wilson 95 % interval as error bars), one curve per controller."""
    fig = Figure(figsize=(6.4, 4.0), layout="constrained")
    ax = fig.add_subplot()
    for kind in dict.fromkeys(row.case.controller for row in table.rows):
        size, rate, low, high = success_by_error_size(table, kind, bins, tolerance)
        ax.errorbar(
            100 * size, 100 * rate, yerr=100 * np.array([rate - low, high - rate]),
            marker="o", capsize=3, label=kind,
        )  # fmt: skip
    ax.set(
        xlabel="model error max(|mass scale - 1|, |K scale - 1|) [%]",
        ylabel=f"runs within {100 * tolerance:g} cm at T [%]",
        ylim=(-5, 105),
        title=title or "success rate against the size of the model error",
    )
    ax.grid(True, alpha=0.3)
    ax.legend(title="controller")
    return fig


def workspace_map(
    table: SweepTable[WorkspaceRow], value: str = "min_gamma", title: str = ""
) -> Figure:
    """Heat map over the goal positions of ``value`` (one of :data:`MAP_VALUES`) where the
    plan exists, refused goals coloured by the refusal's class, the start marked."""
    if value not in MAP_VALUES:
        raise ValueError(f"unknown map value '{value}'; choose one of {', '.join(MAP_VALUES)}")
    x = np.unique(table.column("goal_x"))
    y = np.unique(table.column("goal_y"))
    shown = np.full((y.size, x.size), np.nan)
    refusal = np.full((y.size, x.size), np.nan)
    reasons = sorted({row.refusal for row in table.rows if not row.feasible})
    for row in table.rows:
        i, j = np.searchsorted(y, row.goal_y), np.searchsorted(x, row.goal_x)
        if row.feasible:
            shown[i, j] = getattr(row, value)
        else:
            refusal[i, j] = reasons.index(row.refusal)
    fig = Figure(figsize=(6.4, 5.0), layout="constrained")
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(x, y, shown, shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=MAP_VALUES[value])
    if reasons:
        colours = ListedColormap([_REFUSAL_COLOURS[k % len(_REFUSAL_COLOURS)]
                                  for k in range(len(reasons))])  # fmt: skip
        ax.pcolormesh(x, y, refusal, shading="nearest", cmap=colours, vmin=-0.5,
                      vmax=len(reasons) - 0.5, alpha=0.6)  # fmt: skip
    start = table.rows[0]
    ax.plot(start.start_x, start.start_y, "w*", ms=14, mec="k", label="start")
    handles = [Patch(color=colours(k), alpha=0.6, label=f"refused: {reason}")
               for k, reason in enumerate(reasons)] if reasons else []  # fmt: skip
    ax.legend(handles=[*ax.get_legend_handles_labels()[0], *handles], fontsize="small",
              loc="upper left", framealpha=0.8)  # fmt: skip
    ax.set(xlabel="goal x [m]", ylabel="goal y [m]", aspect="equal",
           title=title or "where the arm can go, and at what cost")  # fmt: skip
    return fig
