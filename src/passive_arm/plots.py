"""Figures like the paper's, drawn with matplotlib from a :class:`PlanSample`.

Each function returns a :class:`matplotlib.figure.Figure` built without pyplot, so it works
headless and in notebooks alike (``display(fig)`` or ``fig.savefig(...)``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from matplotlib.figure import Figure
from numpy.typing import NDArray

from passive_arm import kinematics
from passive_arm.exceptions import UnsupportedFormatError
from passive_arm.export import atomic_write
from passive_arm.model import Arm
from passive_arm.simulation import TrackingResult
from passive_arm.trajectory import Plan, PlanSample

Array = NDArray[np.float64]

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
    link = sample.link
    return _strokes(link.x, link.y, link.theta, K, title, strokes, sample.flat[:, 0])


def tracking_link_motion(result: TrackingResult, arm: Arm, title: str, strokes: int = 40) -> Figure:
    """Actual motion of the passive link in closed loop, as Fig. 10, with the desired CP path."""
    base = kinematics.base_position(arm, result.q[:, :2])
    theta = kinematics.link_angle(arm, result.q)
    fig = _strokes(base[:, 0], base[:, 1], theta, arm.K, title, strokes, result.cp)
    fig.axes[0].plot(*result.cp_reference.T, "--", color="tab:green", lw=1, label="desired CP")
    fig.axes[0].legend(loc="best", fontsize="small")
    return fig


def _strokes(
    x: Array, y: Array, theta: Array, K: float, title: str, strokes: int, cp: Array
) -> Figure:
    """Strokes from the joint towards the CP; when the CP lies far outside the motion (K larger
    than twice the joint path's extent) they are shortened and the CP path left out."""
    fig = Figure(figsize=(5.6, 5.6), layout="constrained")
    ax = fig.add_subplot()
    extent = max(float(np.ptp(x)), float(np.ptp(y)), 1e-3)
    far = 2.0 * extent < K
    length = 0.25 * extent if far else K
    index = np.linspace(0, x.size - 1, strokes).round().astype(int)
    ex, ey = np.cos(theta[index]), np.sin(theta[index])
    for k, i in enumerate(index):
        colour = (0.95 * k / strokes, 0.35, 1.0 - 0.9 * k / strokes)
        ax.plot([x[i], x[i] + length * ex[k]], [y[i], y[i] + length * ey[k]], color=colour)
        ax.plot(x[i], y[i], "o", color=colour, markersize=3)
    if far:
        ax.plot([], [], color="tab:purple", label=f"link direction (CP {K:.3g} m away)")
    else:
        ax.plot(cp[:, 0], cp[:, 1], "k:", lw=1, label="CP path")
    ax.plot(x, y, color="0.6", lw=0.8, label="joint path")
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


def tracking_joints(
    result: TrackingResult, plan: Plan, title: str, names: tuple[str, str, str]
) -> Figure:
    """Actual (solid) against nominal (dashed) joint coordinates, as Fig. 11."""
    t = result.t[result.t <= plan.duration]
    labels = [f"$q_{k + 1}$ ({names[k]})" for k in range(3)]
    return _actual_vs_nominal(
        result.t, result.q, t, plan.joints(t).q, labels, "joint coordinate [rad or m]", title
    )


def tracking_torques(
    result: TrackingResult, plan: Plan, title: str, names: tuple[str, str, str]
) -> Figure:
    """Actual (solid) against nominal (dashed) actuated torques, as Fig. 12."""
    t = result.t[result.t <= plan.duration]
    labels = [rf"$\tau_{k + 1}$ ({names[k]})" for k in range(2)]
    return _actual_vs_nominal(
        result.t, result.tau, t, plan.torques(t)[:, :2], labels, "torque [N m] or force [N]", title
    )


def _actual_vs_nominal(
    t: Array, actual: Array, t_nominal: Array, nominal: Array, labels: list[str], ylabel: str,
    title: str,
) -> Figure:  # fmt: skip
    fig = Figure(figsize=_SIZE, layout="constrained")
    ax = fig.add_subplot()
    for k, label in enumerate(labels):
        (line,) = ax.plot(t, actual[:, k], label=label)
        ax.plot(t_nominal, nominal[:, k], "--", color=line.get_color(), lw=1)
    ax.plot([], [], "k--", lw=1, label="nominal (plan)")
    ax.set(xlabel="time [s]", ylabel=ylabel, title=title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def cp_error(result: TrackingResult, title: str, pole: float = -2.0) -> Figure:
    """CP error components and their norm on a log scale, with the slope of exp(pole t)."""
    fig = Figure(figsize=(6.4, 5.6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    error = result.cp_error
    top.plot(result.t, error[:, 0], label="$e_1 = y_{1d} - y_1$")
    top.plot(result.t, error[:, 1], "--", label="$e_2 = y_{2d} - y_2$")
    top.set(ylabel="CP error [m]", title=title)
    top.grid(True, alpha=0.3)
    top.legend()
    norm = np.linalg.norm(error, axis=1)
    bottom.semilogy(result.t, np.maximum(norm, 1e-16), label="|e|")
    envelope = norm[0] * np.exp(pole * result.t)
    bottom.semilogy(result.t, envelope, ":", color="0.4", label=f"slope of exp({pole:g} t)")
    bottom.set(xlabel="time [s]", ylabel="|CP error| [m]")
    bottom.grid(True, alpha=0.3, which="both")
    bottom.legend()
    return fig


def arm_motion(sample: PlanSample, arm: Arm, title: str, poses: int = 12) -> Figure:
    """Stroboscopic view of the whole arm, as Figs. 3 and 8: the joints' positions by
    Pinocchio's frame kinematics, joined by straight links, and the passive link to its CP."""
    fig = Figure(figsize=(5.6, 5.6), layout="constrained")
    ax = fig.add_subplot()
    model, data = arm.model, arm.model.createData()
    ids = [model.getJointId(name) for name in arm.joint_names]
    index = np.linspace(0, sample.t.size - 1, poses).round().astype(int)
    for k, i in enumerate(index):
        pin.forwardKinematics(model, data, arm.configuration(sample.joints.q[i]))
        points = [arm.plane.to_plane(data.oMi[j].translation) for j in [ids[0], *ids]]
        points[0] = arm.plane.to_plane(data.oMi[model.parents[ids[0]]].translation)
        points.append(sample.flat[i, 0])  # the CP, on the passive link's line
        xy = np.array(points)
        colour = (0.95 * k / poses, 0.35, 1.0 - 0.9 * k / poses)
        ax.plot(xy[:, 0], xy[:, 1], "-o", color=colour, lw=1.5, markersize=3)
    ax.plot(sample.flat[:, 0, 0], sample.flat[:, 0, 1], "k:", lw=1, label="CP path")
    ax.plot([], [], "-o", color="tab:blue", markersize=3, label="arm (joints, CP)")
    ax.set(xlabel="x [m]", ylabel="y [m]", title=title, aspect="equal")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return fig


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
