"""Phased plans: segments joined at via states, with the compensator reset between them.

The compensator state (xi, eta) belongs to the controller, so it may jump where two segments meet
(Section 4 of the paper): the link-3 base acceleration jumps with it, the state (positions and
velocities) stays continuous. This is the way out when one segment would have to cross gamma = 0,
as a pure translation of the passive link does: :func:`pure_translation` accelerates with xi of one
sign and decelerates with the other.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.angles import whole_turns, wrap_angle
from passive_arm.exceptions import NotATranslationError
from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.planner import DEFAULT_ETA, plan_motion
from passive_arm.trajectory import Plan, PlanSample

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Segment:
    """One phase: from ``start`` to ``goal`` in ``duration`` [s] with its own compensator values."""

    start: LinkState
    goal: LinkState
    duration: float
    xi: tuple[float, float]
    eta: tuple[float, float] = DEFAULT_ETA


@dataclass(frozen=True)
class PhasedPlan:
    """Consecutive plans; ``times(samples)`` and ``sample(t)`` span all of them."""

    plans: tuple[Plan, ...]

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(sum(p.duration for p in self.plans))

    @property
    def boundaries(self) -> Array:
        """Start time of each segment and the end time (len(plans) + 1,) [s]."""
        return np.concatenate([[0.0], np.cumsum([p.duration for p in self.plans])])

    def times(self, samples: int) -> Array:
        """``samples`` equally spaced times over the whole motion [s]."""
        return np.linspace(0.0, self.duration, samples)

    def sample(self, t: ArrayLike) -> list[tuple[Array, PlanSample]]:
        """Each segment's sample at the given times that fall in it: (times, sample) pairs.

        Revolute joint angles are shifted by whole turns so that they continue across segments.
        """
        times = np.asarray(t, dtype=float).reshape(-1)
        edges = self.boundaries
        index = np.clip(np.searchsorted(edges, times, side="right") - 1, 0, len(self.plans) - 1)
        out = []
        for k, plan in enumerate(self.plans):
            mine = times[index == k]
            if mine.size:
                sample = plan.sample(np.clip(mine - edges[k], 0.0, plan.duration))
                sample = _shift_turns(sample, self._turns(k))
                out.append((mine, sample))
        return out

    def _turns(self, k: int) -> Array:
        """Whole turns to add to segment k's joint angles for continuity with segment k - 1."""
        turns = np.zeros(3)
        arm = self.plans[0].arm
        for j in range(1, k + 1):
            end = self.plans[j - 1].joints([self.plans[j - 1].duration]).q[0]
            begin = self.plans[j].joints([0.0]).q[0]
            for axis in range(3):
                if arm.joint_types[axis] == "R":
                    turns[axis] += whole_turns(float(begin[axis]), float(end[axis]))
        return turns


def _shift_turns(sample: PlanSample, turns: Array) -> PlanSample:
    if not np.any(turns):
        return sample
    joints = dataclasses.replace(sample.joints, q=sample.joints.q + turns)
    return dataclasses.replace(sample, joints=joints)


def plan_phases(arm: Arm, segments: Sequence[Segment], branch: int | None = None) -> PhasedPlan:
    """Plan every segment; each starts where the previous one ended (theta continuous)."""
    plans: list[Plan] = []
    for segment in segments:
        start = segment.start
        if plans:
            end = plans[-1].link([plans[-1].duration])
            start = dataclasses.replace(start, theta=float(end.theta[0]))
            branch = plans[-1].branch
        plans.append(
            plan_motion(arm, start, segment.goal, segment.duration, segment.xi, segment.eta, branch)
        )
    return PhasedPlan(tuple(plans))


def pure_translation(arm: Arm, start: LinkState, goal: LinkState, duration: float) -> PhasedPlan:
    """A rest-to-rest translation of the passive link along its own axis, in two phases.

    The CP accelerates uniformly over the first half and decelerates over the second, so gamma is
    +-4 d / T^2 throughout (d the distance) and xi changes sign at the midpoint. Raises
    :class:`~passive_arm.exceptions.NotATranslationError` if the displacement is not along the
    link (theta must stay constant).
    """
    e = np.array([math.cos(start.theta), math.sin(start.theta)])
    d = np.array([goal.x - start.x, goal.y - start.y])
    distance = float(np.linalg.norm(d))
    turned = wrap_angle(goal.theta - start.theta)
    if distance == 0.0 or abs(turned) > 1e-9 or abs(e[0] * d[1] - e[1] * d[0]) > 1e-9 * distance:
        raise NotATranslationError(start.as_array(), goal.as_array())
    along = float(e @ d) / distance  # +1 forwards along the link, -1 backwards
    acceleration = 4.0 * distance / duration**2
    speed = 0.5 * acceleration * duration
    middle = LinkState(
        start.x + 0.5 * d[0], start.y + 0.5 * d[1], start.theta,
        speed * d[0] / distance, speed * d[1] / distance, 0.0,
    )  # fmt: skip
    first = along * acceleration
    return plan_phases(
        arm,
        [
            Segment(start, middle, 0.5 * duration, (first, first)),
            Segment(middle, goal, 0.5 * duration, (-first, -first)),
        ],
    )
