"""Figures like the paper's, drawn with matplotlib from a :class:`PlanSample`.

Each function returns a :class:`matplotlib.figure.Figure` built without pyplot, so it works
headless and in notebooks alike (``display(fig)`` or ``fig.savefig(...)``).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from passive_arm.trajectory import PlanSample

_SIZE = (6.4, 4.0)


def cp_outputs(sample: PlanSample, title: str) -> Figure:
    """CP position y1 (solid) and y2 (dashed) against time, as Figs. 1 and 6."""
    fig = Figure(figsize=_SIZE, layout="constrained")
    ax = fig.add_subplot()
    ax.plot(sample.t, sample.flat[:, 0, 0], "-", label="$y_1$ (CP x)")
    ax.plot(sample.t, sample.flat[:, 0, 1], "--", label="$y_2$ (CP y)")
    ax.set(xlabel="time [s]", ylabel="CP position [m]", title=title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def link_motion(sample: PlanSample, K: float, title: str, strokes: int = 40) -> Figure:
    """Stroboscopic view of the passive link in the plane, as Figs. 2 and 7.

    Each stroke joins the link's joint (dot) to its centre of percussion, a distance K [m] along
    the link; the CP path is drawn as a line.
    """
    fig = Figure(figsize=(5.6, 5.6), layout="constrained")
    ax = fig.add_subplot()
    link = sample.link
    index = np.linspace(0, sample.t.size - 1, strokes).round().astype(int)
    ex, ey = np.cos(link.theta[index]), np.sin(link.theta[index])
    for k, i in enumerate(index):
        colour = (0.95 * k / strokes, 0.35, 1.0 - 0.9 * k / strokes)
        ax.plot(
            [link.x[i], link.x[i] + K * ex[k]], [link.y[i], link.y[i] + K * ey[k]], color=colour
        )
        ax.plot(link.x[i], link.y[i], "o", color=colour, markersize=3)
    ax.plot(sample.flat[:, 0, 0], sample.flat[:, 0, 1], "k:", lw=1, label="CP path")
    ax.plot(link.x, link.y, color="0.6", lw=0.8, label="joint path")
    ax.set(xlabel="x [m]", ylabel="y [m]", title=title, aspect="equal")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return fig


def joint_angles(sample: PlanSample, names: tuple[str, str, str], title: str) -> Figure:
    """Joint coordinates against time, as Figs. 4 and 9 (q3 relative to link 2, continuous)."""
    fig = Figure(figsize=_SIZE, layout="constrained")
    ax = fig.add_subplot()
    for k, style in enumerate((":", "--", "-")):
        ax.plot(sample.t, sample.joints.q[:, k], style, label=f"$q_{k + 1}$ ({names[k]})")
    ax.set(xlabel="time [s]", ylabel="joint coordinate [rad or m]", title=title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def torques(sample: PlanSample, names: tuple[str, str, str], title: str) -> Figure:
    """Actuated torques against time, as Fig. 5, with |gamma| on a second axis.

    The torque peaks sit where |gamma| dips: the link then spins fast about its CP.
    """
    fig = Figure(figsize=_SIZE, layout="constrained")
    ax = fig.add_subplot()
    ax.plot(sample.t, sample.tau[:, 0], ":", label=rf"$\tau_1$ ({names[0]})")
    ax.plot(sample.t, sample.tau[:, 1], "--", label=rf"$\tau_2$ ({names[1]})")
    ax.set(xlabel="time [s]", ylabel="torque [N m] or force [N]", title=title)
    ax.grid(True, alpha=0.3)
    right = ax.twinx()
    right.plot(sample.t, np.abs(sample.link.gamma), color="tab:red", alpha=0.5, lw=1)
    right.set_ylabel(r"singularity index $|\gamma|$ [m/s$^2$]", color="tab:red")
    right.set_ylim(bottom=0.0)
    ax.plot([], [], color="tab:red", alpha=0.5, label=r"$|\gamma|$ (right axis)")
    ax.legend(loc="upper left")
    return fig
