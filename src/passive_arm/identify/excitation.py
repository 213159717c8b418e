"""An excitation motion: actuated joints that make the identification well conditioned (D15).

The actuated joints follow finite Fourier series (Swevers et al., 1997) about a centre, faded in
and out over ``ramp`` seconds so that the motion starts and ends at rest; the passive link swings
as it will. It needs no flat output, so any joint-position controller can run it (a robot's
``joint_trajectory_controller``, or :func:`~passive_arm.identify.recording.record_excitation` on a
simulated plant). The coefficients are chosen by random search: each candidate is scaled into the
position, velocity and torque limits, the passive joint's response is predicted on the nominal
model, and the candidate whose stacked regressor (base parameters and friction, columns
normalized) has the smallest condition number wins.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm._numbers import arm_of, real, whole_number
from passive_arm.exceptions import InvalidDurationError, InvalidNumberError
from passive_arm.identify.base_parameters import base_parameters
from passive_arm.identify.passive_response import passive_responses
from passive_arm.identify.regressor import friction_regressor, torque_regressor
from passive_arm.model import Arm

Array = NDArray[np.float64]

Motion = TypeVar("Motion", bound="ActuatedMotion")
Plan = TypeVar("Plan", bound="ExcitationPlan")
Sweep = TypeVar("Sweep", bound="SineSweep")

PREDICTION_RATE = 100.0
"""Steps per second [Hz] of the passive joint's predicted response to a candidate (RK4), at
which its torques and its regressor's condition number are evaluated."""


@dataclass(frozen=True)
class ActuatedMotion:
    """q_i(t) = centre_i + w(t) s_i(t) for the two actuated joints, w a quintic fade over
    ``ramp`` [s] at each end, so that the motion starts and ends at rest; the passive joint
    starts at rest at ``passive_start`` [rad]. ``condition`` is the condition number of the
    nominal model's regressor along it (:func:`condition_number`)."""

    arm: Arm = field(repr=False)
    duration: float
    centre: Array
    ramp: float
    passive_start: float
    condition: float

    def shape(self, t: Array) -> tuple[Array, Array, Array]:
        """s(t) and its first two derivatives (N, 2)."""
        raise NotImplementedError

    def scaled(self: Motion, factor: float, condition: float = math.inf) -> Motion:
        """The motion with s times ``factor``, and the given condition number."""
        raise NotImplementedError

    def actuated(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """Positions, velocities and accelerations (N, 2) of the actuated joints at times t."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        s, sd, sdd = self.shape(times)
        w, wd, wdd = (v[:, None] for v in fade(times, self.duration, self.ramp))
        return self.centre + w * s, wd * s + w * sd, wdd * s + 2.0 * wd * sd + w * sdd

    def times(self, rate: float) -> Array:
        """Times from 0 to T at ``rate`` [Hz]."""
        return np.linspace(0.0, self.duration, round(self.duration * rate) + 1)

    def start(self) -> tuple[Array, Array]:
        """The arm's joint positions and velocities (3,) at t = 0 (at rest)."""
        q, _, _ = self.actuated(0.0)
        return np.array([q[0, 0], q[0, 1], self.passive_start]), np.zeros(3)


@dataclass(frozen=True)
class ExcitationPlan(ActuatedMotion):
    """s_i(t) = sum_h (sine_ih sin(2 pi h f t) + cosine_ih cos(2 pi h f t)), f = ``frequency``
    [Hz], h = 1 .. harmonics: a finite Fourier series (module docstring)."""

    sine: Array = field(default_factory=lambda: np.zeros((2, 1)), repr=False)
    cosine: Array = field(default_factory=lambda: np.zeros((2, 1)), repr=False)
    frequency: float = 0.1

    def shape(self, t: Array) -> tuple[Array, Array, Array]:
        omega = 2.0 * math.pi * self.frequency * np.arange(1, self.sine.shape[1] + 1)
        phase = np.outer(t, omega)
        sin, cos = np.sin(phase), np.cos(phase)
        s = sin @ self.sine.T + cos @ self.cosine.T
        sd = (cos * omega) @ self.sine.T - (sin * omega) @ self.cosine.T
        sdd = -(sin * omega**2) @ self.sine.T - (cos * omega**2) @ self.cosine.T
        return s, sd, sdd

    def scaled(self: Plan, factor: float, condition: float = math.inf) -> Plan:
        return replace(
            self, sine=self.sine * factor, cosine=self.cosine * factor, condition=condition
        )


@dataclass(frozen=True)
class SineSweep(ActuatedMotion):
    """The naive excitation to compare with: s_i(t) = amplitude_i sin(phi(t) + i pi / 2), a
    linear chirp from ``low`` to ``high`` [Hz] over the run, the joints a quarter turn apart."""

    amplitude: Array = field(default_factory=lambda: np.ones(2))
    low: float = 0.05
    high: float = 0.5

    def shape(self, t: Array) -> tuple[Array, Array, Array]:
        rate = (self.high - self.low) / self.duration
        phase = 2.0 * math.pi * (self.low * t + 0.5 * rate * t**2)[:, None] + np.array(
            [0.0, 0.5 * math.pi]
        )
        speed = (2.0 * math.pi * (self.low + rate * t))[:, None]
        sin, cos = np.sin(phase), np.cos(phase)
        s = self.amplitude * sin
        sd = self.amplitude * speed * cos
        sdd = self.amplitude * (2.0 * math.pi * rate * cos - speed**2 * sin)
        return s, sd, sdd

    def scaled(self: Sweep, factor: float, condition: float = math.inf) -> Sweep:
        return replace(self, amplitude=self.amplitude * factor, condition=condition)


def fade(t: Array, duration: float, ramp: float) -> tuple[Array, Array, Array]:
    """w, w', w'' of the window rising from 0 to 1 over [0, ramp] and falling over
    [T - ramp, T] by the quintic 10x^3 - 15x^4 + 6x^5 (zero rate and curvature at both ends)."""
    w, wd, wdd = np.ones_like(t), np.zeros_like(t), np.zeros_like(t)
    for x, sign in ((t / ramp, 1.0), ((duration - t) / ramp, -1.0)):
        inside = x < 1.0
        s = np.clip(x[inside], 0.0, 1.0)
        w[inside] *= 10 * s**3 - 15 * s**4 + 6 * s**5
        wd[inside] = sign * (30 * s**2 - 60 * s**3 + 30 * s**4) / ramp
        wdd[inside] = (60 * s - 180 * s**2 + 120 * s**3) / ramp**2
    return w, wd, wdd


def condition_number(arm: Arm, q: Array, qd: Array, qdd: Array) -> float:
    """The condition number of the stacked regressor of the base parameters and the friction
    along a joint motion (N, 3) each, its columns normalized to unit length."""
    base = base_parameters(arm)
    Y = torque_regressor(arm, q, qd, qdd)[:, :, list(base.kept)]
    stacked = np.concatenate([Y, friction_regressor(qd)], axis=2).reshape(-1, base.count + 6)
    norms = np.linalg.norm(stacked, axis=0)
    if np.any(norms == 0.0):
        return math.inf
    singular = np.linalg.svd(stacked / norms, compute_uv=False)
    return float(singular[0] / singular[-1]) if singular[-1] > 0.0 else math.inf


def excitation_plan(
    arm: Arm,
    duration: float = 20.0,
    position_limits: Sequence[Sequence[float]] | None = None,
    velocity_limits: Sequence[float] | None = None,
    torque_limits: Sequence[float] | None = None,
    harmonics: int = 5,
    frequency: float | None = None,
    ramp: float = 1.0,
    candidates: int = 12,
    seed: int = 0,
) -> ExcitationPlan:
    """An excitation motion of ``duration`` [s] for ``arm`` (module docstring).

    ``position_limits`` ((low, high) per actuated joint) default to the URDF's limits less 10 %
    of their range at each end (within +-pi for an unbounded joint), ``velocity_limits`` (2,) to
    half the URDF's, ``torque_limits`` (2,) to its efforts, checked on the nominal model.
    ``harmonics`` of base ``frequency`` [Hz] (default: two periods in the run); ``candidates``
    random tries from ``seed``, the best kept.
    """
    arm = arm_of(arm)
    duration = _duration(duration, ramp)
    harmonics = whole_number("harmonics", harmonics, 1, 50)
    candidates = whole_number("candidates", candidates, 1, 1000)
    base_frequency = 2.0 / duration if frequency is None else real("frequency", frequency, "Hz")
    if not (math.isfinite(base_frequency) and base_frequency > 0.0):
        raise InvalidNumberError("frequency", frequency, "Hz, above 0")
    low, high, speed, effort = _limits(arm, position_limits, velocity_limits, torque_limits)
    rng = np.random.default_rng(whole_number("seed", seed, 0))
    decay = 1.0 / np.arange(1, harmonics + 1)
    drawn = []
    for _ in range(candidates):
        sine, cosine = (rng.standard_normal((2, harmonics)) * decay for _ in range(2))
        drawn.append(
            ExcitationPlan(
                arm,
                duration,
                0.5 * (low + high),
                ramp,
                float(rng.uniform(-math.pi, math.pi)),
                math.inf,
                sine,
                cosine,
                base_frequency,
            )
        )
    scaled = _scaled_into_limits(drawn, low, high, speed, effort)
    if not scaled:
        raise InvalidNumberError("torque_limits", effort.tolist(), "N m or N, large enough")
    return min(scaled, key=lambda plan: plan.condition)


def sine_sweep(
    arm: Arm,
    duration: float = 20.0,
    position_limits: Sequence[Sequence[float]] | None = None,
    velocity_limits: Sequence[float] | None = None,
    torque_limits: Sequence[float] | None = None,
    low: float = 0.05,
    high: float = 0.5,
    ramp: float = 1.0,
) -> SineSweep:
    """The naive excitation (:class:`SineSweep`, ``low`` to ``high`` [Hz]) within the same
    limits as :func:`excitation_plan`'s, with its condition number, to compare with."""
    arm = arm_of(arm)
    duration = _duration(duration, ramp)
    limits = _limits(arm, position_limits, velocity_limits, torque_limits)
    sweep = SineSweep(
        arm,
        duration,
        0.5 * (limits[0] + limits[1]),
        ramp,
        0.0,
        math.inf,
        np.ones(2),
        real("low", low, "Hz"),
        real("high", high, "Hz"),
    )
    scaled = _scaled_into_limits([sweep], *limits)
    if not scaled:
        raise InvalidNumberError("torque_limits", torque_limits, "N m or N, large enough")
    return scaled[0]


def _duration(duration: float, ramp: float) -> float:
    value = real("duration", duration, "s")
    if not (math.isfinite(value) and value > 2.0 * ramp > 0.0):
        raise InvalidDurationError(value, 2.0 * ramp, f"twice the excitation's ramp of {ramp:g} s")
    return value


def _limits(
    arm: Arm,
    position_limits: Sequence[Sequence[float]] | None,
    velocity_limits: Sequence[float] | None,
    torque_limits: Sequence[float] | None,
) -> tuple[Array, Array, Array, Array]:
    """Low and high positions, speeds and torques (2,) each, given or the URDF's defaults."""
    low, high = _position_limits(arm, position_limits)
    speed = _pair(velocity_limits, 0.5 * np.asarray(arm.model.velocityLimit[:2]), "velocity")
    return low, high, speed, _pair(torque_limits, arm.effort_limits[:2], "torque")


def _scaled_into_limits(
    motions: Sequence[Motion], low: Array, high: Array, speed: Array, effort: Array
) -> list[Motion]:
    """Each motion scaled to its largest size within the position and velocity limits, halved
    until its nominal torques are within ``effort``, with its condition number; those for which
    no size works are left out."""
    pending = []
    for motion in motions:
        q, qd, _ = motion.actuated(motion.times(PREDICTION_RATE))
        deviation = np.abs(q - motion.centre).max(axis=0)
        factor = min(np.min(0.5 * (high - low) / deviation), np.min(speed / np.abs(qd).max(axis=0)))
        pending.append(motion.scaled(float(factor)))
    done = []
    for _ in range(8):
        if not pending:
            break
        responses = passive_responses(pending, PREDICTION_RATE)
        halved = []
        for motion, response in zip(pending, responses, strict=True):
            if np.all(np.abs(response.tau[:, :2]).max(axis=0) <= effort):
                condition = condition_number(motion.arm, response.q, response.qd, response.qdd)
                done.append(motion.scaled(1.0, condition))
            else:
                halved.append(motion.scaled(0.5))
        pending = halved
    return done


def _position_limits(arm: Arm, given: Sequence[Sequence[float]] | None) -> tuple[Array, Array]:
    if given is not None:
        limits = np.asarray(given, dtype=float)
        if (
            limits.shape != (2, 2)
            or not np.all(np.isfinite(limits))
            or np.any(limits[:, 1] <= limits[:, 0])
        ):
            raise InvalidNumberError(
                "position_limits", given, "rad or m, ((low, high), (low, high))"
            )
        return limits[:, 0], limits[:, 1]
    low = np.maximum(arm.lower_limits[:2], -math.pi)
    high = np.minimum(arm.upper_limits[:2], math.pi)
    margin = 0.1 * (high - low)
    return low + margin, high - margin


def _pair(given: Sequence[float] | None, default: ArrayLike, what: str) -> Array:
    values = np.asarray(default if given is None else given, dtype=float).reshape(-1)
    if values.shape != (2,) or not np.all(values > 0.0):
        raise InvalidNumberError(f"{what}_limits", given, "two positive numbers")
    return np.where(np.isfinite(values), values, np.finfo(float).max)
