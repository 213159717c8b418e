"""The planned trajectory: evaluates CP derivatives, link motion, joints and torques at any times.

A :class:`Plan` is made by :func:`passive_arm.planner.plan_motion`. Every method takes an array of
times in [0, T] and is vectorized over it: the flat outputs are polynomials, the link motion comes
from the inverse flat map, the joints from the closed-form inverse kinematics of the actuated pair
and the torques from Pinocchio's RNEA. Angles are continuous: a reference grid built with the plan
fixes how many turns theta and the revolute joints have made at any time.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics, polynomial
from passive_arm.angles import preferred_turn, whole_turns
from passive_arm.dynamics import default_threads, inverse_dynamics
from passive_arm.exceptions import (
    InvalidNumberError,
    InvalidSamplesError,
    InvalidShapeError,
    InvalidTimesError,
    InvalidTypeError,
)
from passive_arm.flat import LinkMotion, LinkState, link_from_flat
from passive_arm.model import Arm

Array = NDArray[np.float64]

FLAT_ORDERS = 5  # CP derivatives 0..4: the flat flags and the input v
_BLOCK = 4096  # samples evaluated together (see Plan._evaluate)

MAX_SAMPLES = 10_000_000
"""Most samples a plan is evaluated at in one call or written with (a CSV of about 4 GB)."""


@dataclass(frozen=True)
class Reference:
    """Continuous theta and actuated coordinates on a fine grid of times (see the planner)."""

    times: Array
    theta: Array
    qa: Array


@dataclass(frozen=True)
class RawMotion:
    """Motion at some times before the angles are made continuous (the planner's building block)."""

    flags: Array
    link: LinkMotion
    ik: kinematics.InverseKinematics


@dataclass(frozen=True)
class JointMotion:
    """Joint coordinates, velocities and accelerations (N, 3), chain order, q3 the passive joint."""

    q: Array
    qd: Array
    qdd: Array


@dataclass(frozen=True)
class PlanSample:
    """Everything a plan gives at an array of N times.

    ``flat`` (N, 5, 2) holds the CP position and its derivatives up to the fourth (the last is the
    open-loop input v of eq. (13)); ``link`` the passive link and compensator motion with theta
    continuous; ``joints`` the joint motion; ``tau`` (N, 3) the RNEA torques, whose third column
    is the passive-joint torque (zero up to rounding along a correct plan).
    """

    t: Array
    flat: Array
    link: LinkMotion
    joints: JointMotion
    tau: Array

    @property
    def v(self) -> Array:
        """Open-loop input v = y^(4) (N, 2) [m/s^4], eq. (13)."""
        return self.flat[:, 4]


@dataclass(frozen=True)
class Plan:
    """A planned state-to-state motion of an arm with a passive third joint (Section 4).

    ``coefficients`` (2, 8) are a_0..a_7 of y_1 and y_2 in lambda = t/T; ``sign`` is the sign of
    gamma along the plan; ``branch`` the sign of the actuated Jacobian's determinant;
    ``min_gamma`` = (t, gamma) where |gamma| is smallest.
    """

    arm: Arm = field(repr=False)
    start: LinkState
    goal: LinkState
    duration: float
    xi: tuple[float, float]
    eta: tuple[float, float]
    coefficients: Array = field(repr=False)
    sign: float
    branch: int
    min_gamma: tuple[float, float]
    reference: Reference = field(repr=False)

    def times(self, samples: int) -> Array:
        """``samples`` equally spaced times from 0 to T [s]."""
        return np.linspace(0.0, self.duration, check_samples(samples))

    def flat(self, t: ArrayLike, orders: int = 5) -> Array:
        """CP derivatives 0..orders-1 (N, orders, 2) at times t [s]."""
        times = self._check_times(t)
        if orders > FLAT_ORDERS:
            return polynomial.evaluate(self.coefficients, times, self.duration, orders)
        return self._flat(times)[:, :orders]

    def _flat(self, times: Array) -> Array:
        return polynomial.evaluate_table(self._derivatives, times, self.duration)

    def flat_at(self, t: float) -> Array:
        """CP derivatives 0..4 (5, 2) at one time t [s], clamped to [0, T]: the controller's
        reference, cheap enough to call at every control step."""
        if not math.isfinite(t):
            raise InvalidTimesError(self.duration, t, t)
        return polynomial.flat_at(self._derivative_rows, self.duration, t)

    @cached_property
    def _derivatives(self) -> Array:
        return polynomial.derivative_table(self.coefficients, self.duration, FLAT_ORDERS)

    @cached_property
    def _derivative_rows(self) -> Array:
        return self._derivatives.reshape(polynomial.DEGREE + 1, -1)

    def link(self, t: ArrayLike) -> LinkMotion:
        """Passive-link and compensator motion at times t, with theta continuous."""
        return self._evaluate(self._check_times(t))[1]

    def _flat_and_link(self, times: Array) -> tuple[Array, LinkMotion]:
        flags = self._flat(times)
        link = link_from_flat(flags, self.arm.K, self.sign, self.arm.gravity)
        theta = self._align(times, link.theta, self.reference.theta)
        return flags, dataclasses.replace(link, theta=theta)

    def joints(self, t: ArrayLike) -> JointMotion:
        """Joint positions, velocities and accelerations (N, 3) by inverse kinematics."""
        return self._evaluate(self._check_times(t), joints=True)[2]

    def torques(self, t: ArrayLike) -> Array:
        """Joint torques (N, 3) [N m or N] along the plan by Pinocchio's RNEA."""
        motion = self.joints(t)
        return inverse_dynamics(self.arm, motion.q, motion.qd, motion.qdd)

    def sample(self, t: ArrayLike) -> PlanSample:
        """Everything at times t [s] in [0, T]; see :class:`PlanSample`."""
        times = self._check_times(t)
        flags, link, joints, tau = self._evaluate(times, joints=True, torques=True)
        return PlanSample(t=times, flat=flags, link=link, joints=joints, tau=tau)

    def _evaluate(
        self, times: Array, joints: bool = False, torques: bool = False
    ) -> tuple[Array, LinkMotion, JointMotion, Array]:
        """Flat outputs, link motion and, if asked, joint motion and RNEA torques, block by block
        of _BLOCK samples: every sample is computed on its own, and a block's arrays stay in the
        processor's cache through the few tens of numpy passes and RNEA, then are written into
        the outputs (a whole 10^5-sample plan at once runs at about half the speed)."""
        threads = default_threads(times.size)
        first = self._block(times[:_BLOCK], joints, torques, threads)
        if times.size <= _BLOCK:
            return first
        flags, link, motion, tau = first
        arrays = [flags, *_arrays(link), *_arrays(motion), tau]
        outputs = [np.empty((times.size, *a.shape[1:])) if a.size else a for a in arrays]
        split = 1 + len(_arrays(link))  # outputs: flags, the link's fields, the joints', tau
        for start in range(0, times.size, _BLOCK):
            block = slice(start, start + _BLOCK)
            if start:
                flags, link, motion, tau = self._block(times[block], joints, torques, threads)
                arrays = [flags, *_arrays(link), *_arrays(motion), tau]
            for out, values in zip(outputs, arrays, strict=True):
                if values.size:
                    out[block] = values
        return (
            outputs[0],
            _with(link, outputs[1:split]),
            _with(motion, outputs[split:-1]),
            outputs[-1],
        )

    def _block(
        self, times: Array, joints: bool, torques: bool, threads: int
    ) -> tuple[Array, LinkMotion, JointMotion, Array]:
        flags, link = self._flat_and_link(times)
        motion = self._joints(times, link) if joints or torques else _NO_JOINTS
        tau = _NO_TORQUES
        if torques:
            tau = inverse_dynamics(self.arm, motion.q, motion.qd, motion.qdd, threads)
        return flags, link, motion, tau

    def _joints(self, t: Array, link: LinkMotion) -> JointMotion:
        arm, ref = self.arm, self.reference
        p = np.column_stack([link.x, link.y])
        qa, _ = kinematics.branch_positions(arm, p, self.branch)
        for k in range(2):
            if arm.joint_types[k] == "R":
                qa[:, k] = self._align(t, qa[:, k], ref.qa[:, k])
        pd = np.column_stack([link.xd, link.yd])
        q, qd, qdd = kinematics.joint_motion(
            arm, qa, pd, link.base_acceleration, link.theta, link.thetad, link.thetadd
        )
        q[:, 2] += self._passive_offset()
        return JointMotion(q=q, qd=qd, qdd=qdd)

    def _passive_offset(self) -> float:
        """Whole turns added to q3 so that it starts nearest to 0 (within its limits, if any)."""
        arm, ref = self.arm, self.reference
        t1, t2, t3 = arm.twists
        q3_start = (
            ref.theta[0] - arm.theta_zero - t1.omega * ref.qa[0, 0] - t2.omega * ref.qa[0, 1]
        ) / t3.omega
        return preferred_turn(float(q3_start), arm.lower_limits[2], arm.upper_limits[2]) - float(
            q3_start
        )

    def _align(self, t: ArrayLike, raw: Array, reference: Array) -> Array:
        ref = np.interp(np.asarray(t, dtype=float).reshape(-1), self.reference.times, reference)
        return np.asarray(raw + whole_turns(raw, ref))

    def _check_times(self, t: ArrayLike) -> Array:
        return _check_times(t, self.duration)


def raw_motion(
    arm: Arm, coefficients: Array, duration: float, sign: float, t: ArrayLike
) -> RawMotion:
    """Link motion and both inverse-kinematics branches at times t [s] in [0, T] of the CP
    polynomials ``coefficients`` (2, 8) over ``duration`` T [s] with gamma of ``sign``, angles
    not yet continuous: what the planner checks, and builds a plan's reference from."""
    times = _check_times(t, duration)
    derivatives = polynomial.derivative_table(coefficients, duration, FLAT_ORDERS)
    flags = polynomial.evaluate_table(derivatives, times, duration)
    link = link_from_flat(flags, arm.K, sign, arm.gravity)
    ik = kinematics.solve_positions(arm, np.column_stack([link.x, link.y]))
    return RawMotion(flags, link, ik)


def plan_of(value: object) -> Plan:
    """``value`` if it is a :class:`Plan`, else :class:`InvalidTypeError` (before any work)."""
    if not isinstance(value, Plan):
        inner = isinstance(getattr(value, "plan", None), Plan)
        remedy = (
            "pass its .plan"
            if inner
            else "make one with passive_arm.plan_motion(arm, start, goal, T)"
        )
        raise InvalidTypeError("plan", value, "a Plan", remedy)
    return value


def check_samples(samples: int) -> int:
    """``samples`` if it is an integer in [2, :data:`MAX_SAMPLES`], refused before allocating."""
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)):
        raise InvalidSamplesError(samples)
    if not 2 <= samples <= MAX_SAMPLES:
        raise InvalidSamplesError(int(samples), MAX_SAMPLES)
    return int(samples)


def _check_times(t: ArrayLike, duration: float) -> Array:
    """Times t as an array (N,), refused unless finite and in [0, T] (up to rounding)."""
    try:
        array = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise InvalidNumberError("each time", t, "s") from None
    if array.ndim > 1:
        raise InvalidShapeError(
            "times t", t, "(N,)", array.shape, "one time or a list of times [s]"
        )
    times = array.reshape(-1)
    if not np.all(np.isfinite(times)):
        raise InvalidTimesError(duration, float(times.min()), float(times.max()))
    tolerance = 1e-9 * max(duration, 1.0)
    if times.size and (times.min() < -tolerance or times.max() > duration + tolerance):
        raise InvalidTimesError(duration, float(times.min()), float(times.max()))
    return np.asarray(np.clip(times, 0.0, duration), dtype=np.float64)


def select_branch(ik: kinematics.InverseKinematics, branch: int) -> tuple[Array, Array]:
    """The inverse-kinematics root (N, 2) whose Jacobian determinant has sign ``branch``."""
    pick = np.where(np.sign(ik.det[0]) == branch, 0, 1)
    index = np.arange(pick.size)
    return np.asarray(ik.candidates[pick, index]), np.asarray(ik.conditioning[pick, index])


_NO_JOINTS = JointMotion(q=np.zeros((0, 3)), qd=np.zeros((0, 3)), qdd=np.zeros((0, 3)))
_NO_TORQUES = np.zeros((0, 3))

_Fields = TypeVar("_Fields", LinkMotion, JointMotion)


def _arrays(result: LinkMotion | JointMotion) -> list[Array]:
    return [getattr(result, f.name) for f in dataclasses.fields(result)]


def _with(result: _Fields, arrays: list[Array]) -> _Fields:
    names = [f.name for f in dataclasses.fields(result)]
    return dataclasses.replace(result, **dict(zip(names, arrays, strict=True)))
