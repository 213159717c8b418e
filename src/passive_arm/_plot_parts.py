"""What every figure of :mod:`passive_arm.plots` and :mod:`passive_arm.sweep_plots` shares: a
title that fits its canvas, legends beside the data rather than on it, time as colour with its
colour bar, the start and the goal marked, and each joint's unit."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from numpy.typing import NDArray

from passive_arm.model import Arm

Array = NDArray[np.float64]

TIME_COLOURS = "viridis"
"""The colour map of time in every figure (dark: the start, yellow: the end)."""

START_STYLE = {"marker": "o", "ms": 13, "mfc": "none", "mec": "black", "mew": 1.8, "ls": "none"}
GOAL_STYLE = {"marker": "*", "ms": 14, "mfc": "gold", "mec": "black", "mew": 1.0, "ls": "none"}

_UNITS = {"R": ("rad", "N m", "joint angle", "torque"), "P": ("m", "N", "joint position", "force")}


def new_figure(width: float, height: float) -> Figure:
    """A figure [in] laid out by matplotlib's constrained layout, without pyplot."""
    return Figure(figsize=(width, height), layout="constrained")


def title(owner: Axes | Figure, text: str, width: float, size: float = 11.0) -> None:
    """``text`` as the title of an axes (or the figure's), wrapped to lines that fit ``width``
    [in] of canvas at ``size`` points (about 0.55 of a point per character)."""
    if not text:
        return
    characters = max(int(width * 72.0 / (0.55 * size)), 20)
    wrapped = "\n".join(textwrap.wrap(text, characters))
    if isinstance(owner, Figure):
        owner.suptitle(wrapped, fontsize=size)
    else:
        owner.set_title(wrapped, fontsize=size)


def legend_beside(ax: Axes, **options: object) -> None:
    """The axes' legend to the right of its plotting area, never over the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, **options)


def legend_below(ax: Axes, columns: int = 2, **options: object) -> None:
    """The axes' legend under its x axis, never over the data."""
    ax.legend(
        loc="upper center", bbox_to_anchor=(0.5, -0.14), borderaxespad=0.0, ncols=columns,
        **options,
    )  # fmt: skip


def time_mappable(t: Array) -> ScalarMappable:
    """The colours of the times ``t`` [s] (from the first to the last), for strokes and poses
    and for the colour bar that reads them."""
    low, high = float(np.min(t)), float(np.max(t))
    return ScalarMappable(Normalize(low, high if high > low else low + 1.0), TIME_COLOURS)


def time_colorbar(fig: Figure, ax: Axes, mappable: ScalarMappable) -> None:
    """A colour bar of time [s] beside ``ax``."""
    fig.colorbar(mappable, ax=ax, label="time [s]", shrink=0.85)


def mark_ends(ax: Axes, start: Sequence[float], goal: Sequence[float], what: str = "") -> None:
    """The start (a ring, drawn over the goal where they meet) and the goal (a gold star) of a
    motion, labelled in the legend."""
    suffix = f" ({what})" if what else ""
    ax.plot([goal[0]], [goal[1]], label=f"goal{suffix}", zorder=5, **GOAL_STYLE)  # type: ignore[arg-type]
    ax.plot([start[0]], [start[1]], label=f"start{suffix}, t = 0", zorder=6, **START_STYLE)  # type: ignore[arg-type]


def square_view(ax: Axes, x: Array, y: Array, margin: float = 0.08) -> None:
    """Equal axis scales on a square window around the points (x, y) [m]: a motion along a
    line is shown in a square panel, not in a thin strip."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    cx, cy = 0.5 * (np.nanmin(x) + np.nanmax(x)), 0.5 * (np.nanmin(y) + np.nanmax(y))
    half = 0.5 * max(float(np.nanmax(x) - np.nanmin(x)), float(np.nanmax(y) - np.nanmin(y)), 1e-3)
    half *= 1.0 + 2.0 * margin
    ax.set(xlim=(cx - half, cx + half), ylim=(cy - half, cy + half), aspect="equal")


def joint_types(joints: Arm | Sequence[str], kinds: Sequence[str] | None) -> tuple[str, ...]:
    """The joint kinds ('R' or 'P') of an arm, or as given; '?' where nobody said."""
    if isinstance(joints, Arm):
        return tuple(joints.joint_types)
    return tuple(kinds) if kinds is not None else ("?",) * len(joints)


def joint_names(joints: Arm | Sequence[str]) -> tuple[str, ...]:
    return tuple(joints.joint_names) if isinstance(joints, Arm) else tuple(joints)


def coordinate_unit(kind: str) -> str:
    """The unit of a joint coordinate: rad for a revolute joint, m for a prismatic one."""
    return _UNITS[kind][0] if kind in _UNITS else "rad or m"


def effort_unit(kind: str) -> str:
    """The unit of a joint's effort: N m for a revolute joint, N for a prismatic one."""
    return _UNITS[kind][1] if kind in _UNITS else "N m or N"


def coordinate_label(kinds: Sequence[str]) -> str:
    """The y label of joint coordinates: its unit if they share one, else each in the legend."""
    if len(set(kinds)) == 1 and kinds[0] in _UNITS:
        return f"{_UNITS[kinds[0]][2]} [{_UNITS[kinds[0]][0]}]"
    return "joint coordinate (units in the legend)"


def effort_label(kinds: Sequence[str]) -> str:
    """The y label of actuated efforts: torque [N m], force [N], or each unit in the legend."""
    if len(set(kinds)) == 1 and kinds[0] in _UNITS:
        return f"{_UNITS[kinds[0]][3]} [{_UNITS[kinds[0]][1]}]"
    return "torque or force (units in the legend)"
