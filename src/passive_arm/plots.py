"""Figures like the paper's, drawn with matplotlib from a :class:`PlanSample`.

Each function returns a :class:`matplotlib.figure.Figure` built without pyplot, so it works
headless and in notebooks alike (``display(fig)`` or ``fig.savefig(...)``). Where colour shows
time, a colour bar reads it [s]; the start and the goal are marked; legends sit beside or under
the data, never on it; each joint's values carry its unit (rad or m, N m or N).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import NDArray

from passive_arm import kinematics
from passive_arm._plot_parts import (
    coordinate_label,
    coordinate_unit,
    effort_label,
    effort_unit,
    joint_names,
    joint_types,
    legend_below,
    legend_beside,
    mark_ends,
    new_figure,
    square_view,
    time_colorbar,
    time_mappable,
)
from passive_arm._plot_parts import title as set_title
from passive_arm.exceptions import UnsupportedFormatError
from passive_arm.export import atomic_write
from passive_arm.model import Arm
from passive_arm.results import TrackingResult
from passive_arm.trajectory import Plan, PlanSample

Array = NDArray[np.float64]
Joints = Arm | Sequence[str]
"""The arm (its joints' names and kinds), or the three names alone (then units are unknown)."""

WIDE, PLANE = (7.4, 4.0), (6.4, 6.2)  # [in]: time plots, plane views


def cp_outputs(sample: PlanSample, title: str) -> Figure:
    """CP position y1 (solid) and y2 (dashed) against time, as Figs. 1 and 6."""
    fig = new_figure(*WIDE)
    ax = fig.add_subplot()
    ax.plot(sample.t, sample.flat[:, 0, 0], "-", label="$y_1$ (CP x)")
    ax.plot(sample.t, sample.flat[:, 0, 1], "--", label="$y_2$ (CP y)")
    ax.set(xlabel="time [s]", ylabel="CP position [m]")
    set_title(fig, title, WIDE[0])
    ax.grid(True, alpha=0.3)
    legend_beside(ax)
    return fig


def link_motion(sample: PlanSample, K: float, title: str, strokes: int = 30) -> Figure:
    """Stroboscopic view of the passive link in the plane, as Figs. 2 and 7: each stroke joins
    the link's joint (dot) to its centre of percussion, a distance K [m] along the link,
    coloured by time; the CP path is drawn as a line."""
    link = sample.link
    return _strokes(
        sample.t, link.x, link.y, link.theta, K, title, strokes, sample.flat[:, 0]
    )  # fmt: skip


def tracking_link_motion(result: TrackingResult, arm: Arm, title: str, strokes: int = 30) -> Figure:
    """Actual motion of the passive link in closed loop, as Fig. 10, with the desired CP path."""
    base = kinematics.base_position(arm, result.q[:, :2])
    theta = kinematics.link_angle(arm, result.q)
    reference = result.cp_reference
    return _strokes(
        result.t, base[:, 0], base[:, 1], theta, arm.K, title, strokes, result.cp, reference
    )  # fmt: skip


def _strokes(
    t: Array, x: Array, y: Array, theta: Array, K: float, title: str, strokes: int,
    cp: Array, desired: Array | None = None,
) -> Figure:  # fmt: skip
    """Strokes from the joint towards the CP, coloured by time; when the CP lies far outside
    the motion (K larger than twice the joint path's extent) they are shortened and the CP path
    left out."""
    fig = new_figure(*PLANE)
    ax = fig.add_subplot()
    extent = max(float(np.ptp(x)), float(np.ptp(y)), 1e-3)
    far = 2.0 * extent < K
    length = 0.25 * extent if far else K
    colours = time_mappable(t)
    index = np.linspace(0, x.size - 1, strokes).round().astype(int)
    for i in index:
        colour = colours.to_rgba(t[i])
        ex, ey = np.cos(theta[i]), np.sin(theta[i])
        ax.plot([x[i], x[i] + length * ex], [y[i], y[i] + length * ey], color=colour, lw=1.2)
        ax.plot(x[i], y[i], "o", color=colour, markersize=3)
    ax.plot(x, y, color="0.55", lw=0.8, label="joint path (link-3 base)")
    shown_x, shown_y = [x, x + length * np.cos(theta)], [y, y + length * np.sin(theta)]
    if far:
        ax.plot([], [], color="0.3", label=f"link direction (CP {K:.3g} m away)")
    else:
        ax.plot(cp[:, 0], cp[:, 1], "k:", lw=1.2, label="CP path")
        shown_x.append(cp[:, 0])
        shown_y.append(cp[:, 1])
    if desired is not None and not far:
        ax.plot(*desired.T, "--", color="tab:red", lw=1.2, label="desired CP path")
        shown_x.append(desired[:, 0])
        shown_y.append(desired[:, 1])
    mark_ends(ax, (x[0], y[0]), (x[-1], y[-1]), "joint")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    square_view(ax, np.concatenate(shown_x), np.concatenate(shown_y))
    set_title(fig, title, PLANE[0])
    ax.grid(True, alpha=0.3)
    time_colorbar(fig, ax, colours)
    legend_below(ax, fontsize="small")
    return fig


def joint_angles(
    sample: PlanSample, joints: Joints, title: str, kinds: Sequence[str] | None = None
) -> Figure:
    """Joint coordinates against time, as Figs. 4 and 9 (q3 relative to link 2, continuous),
    each in its unit (give the arm, or the names and their ``kinds``, 'R' or 'P')."""
    names, types = joint_names(joints), joint_types(joints, kinds)
    fig = new_figure(*WIDE)
    ax = fig.add_subplot()
    for k, style in enumerate((":", "--", "-")):
        label = f"$q_{k + 1}$ ({names[k]}) [{coordinate_unit(types[k])}]"
        ax.plot(sample.t, sample.joints.q[:, k], style, label=label)
    ax.set(xlabel="time [s]", ylabel=coordinate_label(types))
    set_title(fig, title, WIDE[0])
    ax.grid(True, alpha=0.3)
    legend_beside(ax)
    return fig


def torques(
    sample: PlanSample, joints: Joints, title: str, kinds: Sequence[str] | None = None
) -> Figure:
    """Actuated torques against time, as Fig. 5, over |gamma| in a panel of its own.

    The torque peaks sit where |gamma| dips: the link then spins fast about its CP.
    """
    names, types = joint_names(joints), joint_types(joints, kinds)
    fig = new_figure(WIDE[0], 5.2)
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    for k, style in enumerate((":", "--")):
        label = rf"$\tau_{k + 1}$ ({names[k]}) [{effort_unit(types[k])}]"
        top.plot(sample.t, sample.tau[:, k], style, lw=1.6, label=label)
    top.set(ylabel=effort_label(types[:2]))
    gamma = np.abs(sample.link.gamma)
    k = int(np.argmin(gamma))
    bottom.plot(sample.t, gamma, color="tab:red", lw=1.6, label=r"$|\gamma|$")
    lowest = f"min {gamma[k]:.3g} m/s$^2$ at t = {sample.t[k]:.3g} s"
    bottom.plot(sample.t[k], gamma[k], "v", color="tab:red", label=lowest)
    bottom.set(xlabel="time [s]", ylabel=r"$|\gamma|$ [m/s$^2$]", ylim=(0.0, 1.08 * gamma.max()))
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        legend_beside(ax)
    set_title(fig, title, WIDE[0])
    return fig


def tracking_joints(
    result: TrackingResult, plan: Plan, title: str, names: Sequence[str] | None = None
) -> Figure:
    """Actual (solid) against nominal (dashed) joint coordinates, as Fig. 11."""
    t = result.t[result.t <= plan.duration]
    names = plan.arm.joint_names if names is None else tuple(names)
    types = plan.arm.joint_types
    labels = [f"$q_{k + 1}$ ({names[k]}) [{coordinate_unit(types[k])}]" for k in range(3)]
    return _actual_vs_nominal(
        result.t, result.q, t, plan.joints(t).q, labels, coordinate_label(types), title
    )


def tracking_torques(
    result: TrackingResult, plan: Plan, title: str, names: Sequence[str] | None = None
) -> Figure:
    """Actual (solid) against nominal (dashed) actuated torques, as Fig. 12."""
    t = result.t[result.t <= plan.duration]
    names = plan.arm.joint_names if names is None else tuple(names)
    types = plan.arm.joint_types
    labels = [rf"$\tau_{k + 1}$ ({names[k]}) [{effort_unit(types[k])}]" for k in range(2)]
    return _actual_vs_nominal(
        result.t, result.tau, t, plan.torques(t)[:, :2], labels, effort_label(types[:2]),
        title,
    )  # fmt: skip


def _actual_vs_nominal(
    t: Array, actual: Array, t_nominal: Array, nominal: Array, labels: list[str], ylabel: str,
    title: str,
) -> Figure:  # fmt: skip
    fig = new_figure(*WIDE)
    ax = fig.add_subplot()
    for k, label in enumerate(labels):
        (line,) = ax.plot(t, actual[:, k], label=label)
        ax.plot(t_nominal, nominal[:, k], "--", color=line.get_color(), lw=1)
    ax.plot([], [], "k--", lw=1, label="nominal (plan)")
    ax.set(xlabel="time [s]", ylabel=ylabel)
    set_title(fig, title, WIDE[0])
    ax.grid(True, alpha=0.3)
    legend_beside(ax, fontsize="small")
    return fig


def cp_error(result: TrackingResult, title: str, pole: float = -2.0) -> Figure:
    """CP error components and their norm on a log scale, with the slope of exp(pole t)."""
    fig = new_figure(WIDE[0], 5.6)
    top, bottom = fig.subplots(2, 1, sharex=True)
    error = result.cp_error
    top.plot(result.t, error[:, 0], label="$e_1 = y_{1d} - y_1$")
    top.plot(result.t, error[:, 1], "--", label="$e_2 = y_{2d} - y_2$")
    top.set(ylabel="CP error [m]")
    set_title(fig, title, WIDE[0])
    norm = np.linalg.norm(error, axis=1)
    bottom.semilogy(result.t, np.maximum(norm, 1e-16), label="|e|")
    envelope = norm[0] * np.exp(pole * result.t)
    bottom.semilogy(result.t, envelope, ":", color="0.4", label=f"slope of exp({pole:g} t)")
    bottom.set(xlabel="time [s]", ylabel="|CP error| [m]")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3, which="both")
        legend_beside(ax)
    return fig


LINK_STYLES = (
    {"lw": 3.2, "ls": "-", "label": "link 1"},
    {"lw": 1.8, "ls": "-", "label": "link 2"},
    {"lw": 1.2, "ls": (0, (4, 2)), "label": "passive link 3, to its CP"},
)


def arm_motion(sample: PlanSample, arm: Arm, title: str, poses: int = 7) -> Figure:
    """Stroboscopic view of the whole arm, as Figs. 3 and 8: the joints' positions by
    Pinocchio's frame kinematics, joined by straight links (each link its own line), the passive
    link to its CP; poses coloured by time and fading into the past."""
    fig = new_figure(*PLANE)
    ax = fig.add_subplot()
    colours = time_mappable(sample.t)
    index = np.linspace(0, sample.t.size - 1, poses).round().astype(int)
    points = [_pose(arm, sample.joints.q[i], sample.flat[i, 0]) for i in index]
    for k, (i, xy) in enumerate(zip(index, points, strict=True)):
        fade = 0.3 + 0.7 * k / max(poses - 1, 1)
        colour = colours.to_rgba(sample.t[i], alpha=fade)
        ax.plot(xy[:2, 0], xy[:2, 1], color="0.6", lw=1.0)  # base to joint 1 (a rail's stroke)
        for j, style in enumerate(LINK_STYLES):
            segment = xy[j + 1 : j + 3]
            ax.plot(segment[:, 0], segment[:, 1], color=colour, lw=style["lw"], ls=style["ls"])
        ax.plot(xy[1:4, 0], xy[1:4, 1], "o", color=colour, markersize=4)
    ax.plot(sample.flat[:, 0, 0], sample.flat[:, 0, 1], "k:", lw=1, label="CP path")
    handles = [Line2D([], [], color="0.2", **style) for style in LINK_STYLES]  # type: ignore[arg-type]
    mark_ends(ax, points[0][3], points[-1][3], "passive joint")
    all_points = np.concatenate([*points, sample.flat[:, 0]])
    ax.set(xlabel="x [m]", ylabel="y [m]")
    square_view(ax, all_points[:, 0], all_points[:, 1])
    set_title(fig, title, PLANE[0])
    ax.grid(True, alpha=0.3)
    time_colorbar(fig, ax, colours)
    ax.legend(
        handles=[*handles, *ax.get_legend_handles_labels()[0]], loc="upper center",
        bbox_to_anchor=(0.5, -0.14), borderaxespad=0.0, ncols=2, fontsize="small",
    )  # fmt: skip
    return fig


def _pose(arm: Arm, q: Array, cp: Array) -> Array:
    """The points (5, 2) [m] of one pose: the base, the three joints and the CP."""
    model, data = arm.model, arm.model.createData()
    ids = [model.getJointId(name) for name in arm.joint_names]
    pin.forwardKinematics(model, data, arm.configuration(q))
    points = [arm.plane.to_plane(data.oMi[model.parents[ids[0]]].translation)]
    points += [arm.plane.to_plane(data.oMi[j].translation) for j in ids]
    points.append(cp)  # the CP, on the passive link's line
    return np.array(points)


def figure_format(path: str | Path) -> str:
    """The format of a figure file from the suffix of ``path`` (PNG without one), refused with
    :class:`~passive_arm.exceptions.UnsupportedFormatError` if matplotlib cannot write it: checked
    before the work whose result it is to hold."""
    from matplotlib.backend_bases import FigureCanvasBase

    suffix = Path(path).suffix.lstrip(".").lower()
    formats = FigureCanvasBase.get_supported_filetypes()
    if suffix and suffix not in formats:
        raise UnsupportedFormatError(Path(path), sorted(formats))
    return suffix or "png"


def save_figure(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix, PNG by default), atomically."""
    target = Path(path)
    file_format = figure_format(target)
    with atomic_write(target, binary=True) as handle:
        fig.savefig(handle, format=file_format, dpi=dpi)
    return target
