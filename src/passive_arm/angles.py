"""Angles on the circle: one wrap into [-pi, pi), whole turns towards a reference, continuity.

A revolute joint's coordinate and the link angle theta are defined up to whole turns; the planner,
the trajectory, the tracking set-up and the baselines choose the turn with these functions.
"""

from __future__ import annotations

import math
from typing import overload

import numpy as np

from passive_arm.flat import Array

TWO_PI = 2.0 * math.pi


@overload
def wrap_angle(angle: float) -> float: ...
@overload
def wrap_angle(angle: Array) -> Array: ...
def wrap_angle(angle: float | Array) -> float | Array:
    """The angle [rad] less whole turns, in [-pi, pi); floats or arrays alike."""
    wrapped = angle - TWO_PI * np.floor((angle + math.pi) * (0.5 / math.pi))
    return float(wrapped) if isinstance(angle, float) else np.asarray(wrapped)


@overload
def whole_turns(angle: float, reference: float) -> float: ...
@overload
def whole_turns(angle: Array, reference: Array) -> Array: ...
def whole_turns(angle: float | Array, reference: float | Array) -> float | Array:
    """The multiple 2 pi k [rad] that, added to ``angle``, brings it nearest to ``reference``."""
    turns = TWO_PI * np.round((reference - angle) / TWO_PI)
    return float(turns) if isinstance(angle, float) else np.asarray(turns)


def continuous_angles(raw: Array, start: float) -> Array:
    """Unwrap angles sampled finely along a motion, the first one shifted to equal ``start``."""
    out = np.asarray(np.unwrap(raw), dtype=np.float64)
    return np.asarray(out + whole_turns(float(out[0]), start), dtype=np.float64)


def preferred_turn(value: float, lower: float, upper: float) -> float:
    """The angle value + 2 pi k within [lower, upper] nearest to 0 (nearest to 0 if none is)."""
    candidates = value + TWO_PI * np.arange(-4, 5)
    inside = candidates[(candidates >= lower - 1e-12) & (candidates <= upper + 1e-12)]
    pool = inside if inside.size else candidates
    return float(pool[np.argmin(np.abs(pool))])
