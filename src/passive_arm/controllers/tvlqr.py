"""Time-varying LQR on the joint state along a plan.

The joint dynamics are linearized along the plan in the middle of every control period and
discretized for the zero-order hold of the torques (docs/derivations.md, D10), and a backward
discrete Riccati recursion gives one gain per period: tau = tau_k - K_k (x - x_plan(t_k)),
x = (q, qd), with tau_k the plan's torques at the middle of the period. Unlike the flat
controller of Section 5 it never divides by gamma, so it has no singularity to stop at; but it
stabilizes the plan only where the linearization holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm.angles import wrap_angle
from passive_arm.controllers.base import Controller
from passive_arm.controllers.safety import SafetyLimits
from passive_arm.controllers.sensing import Measurements
from passive_arm.dynamics import LinearModel, inverse_dynamics, linearized_dynamics
from passive_arm.events import Mode
from passive_arm.exceptions import InvalidWeightsError
from passive_arm.model import Arm
from passive_arm.trajectory import Plan

Array = NDArray[np.float64]

_NUMBER = (int, float, np.integer, np.floating)

_RESYMMETRIZE = 50
"""The Riccati matrix is symmetrized every this many periods against rounding drift."""


def _weight_matrix(name: str, value: ArrayLike, size: int, definite: bool) -> Array:
    """``value`` as a finite symmetric (size, size) matrix, positive definite or semi-definite,
    else :class:`~passive_arm.exceptions.InvalidWeightsError`."""
    kind = "positive definite" if definite else "positive semi-definite"
    requirement = f"a symmetric {kind} ({size}, {size}) matrix"
    try:
        matrix = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidWeightsError(name, value, requirement, "no array of numbers") from None
    if matrix.shape != (size, size):
        raise InvalidWeightsError(name, value, requirement, f"shape {matrix.shape}")
    if not np.all(np.isfinite(matrix)):
        raise InvalidWeightsError(name, value, requirement, "entries that are not finite")
    scale = max(1.0, float(np.abs(matrix).max()))
    asymmetry = float(np.abs(matrix - matrix.T).max())
    if asymmetry > 1e-9 * scale:
        raise InvalidWeightsError(name, value, requirement, f"an asymmetry of {asymmetry:.3g}")
    symmetric: Array = 0.5 * (matrix + matrix.T)
    smallest = float(np.linalg.eigvalsh(symmetric)[0])
    if smallest <= 0.0 if definite else smallest < -1e-12 * scale:
        raise InvalidWeightsError(name, value, requirement, f"smallest eigenvalue {smallest:.3g}")
    return symmetric


def _weight(name: str, value: float, positive: bool) -> float:
    """A diagonal weight as a finite float, > 0 or >= 0."""
    requirement = "a finite number " + ("> 0" if positive else ">= 0")
    finite = isinstance(value, _NUMBER) and math.isfinite(value)
    if not finite or value < 0.0 or (positive and value == 0.0):
        raise InvalidWeightsError(name, value, requirement, repr(value))
    return float(value)


@dataclass(frozen=True)
class LQRWeights:
    """The quadratic cost sum_k x_k' Q x_k + u_k' R u_k + x_end' final x_end of the errors in
    x = (q, qd) [rad or m, rad/s or m/s] and in the actuated torques u [N m or N].

    ``Q`` (6, 6) positive semi-definite, ``R`` (2, 2) positive definite, ``final`` (6, 6)
    positive semi-definite; checked on construction.
    """

    Q: Array
    R: Array
    final: Array

    def __post_init__(self) -> None:
        _weight_matrix("Q", self.Q, 6, definite=False)
        _weight_matrix("R", self.R, 2, definite=True)
        _weight_matrix("final_weight", self.final, 6, definite=False)

    @classmethod
    def from_options(
        cls,
        position_weight: float,
        velocity_weight: float,
        torque_weight: float,
        final_weight: float | ArrayLike | None,
        Q: ArrayLike | None,
        R: ArrayLike | None,
    ) -> LQRWeights:
        """Diagonal weights, each overridden by a matrix where one is given; ``final_weight`` a
        number (times the identity), a matrix, or None for Q itself."""
        if Q is None:
            qp = _weight("position_weight", position_weight, positive=False)
            qv = _weight("velocity_weight", velocity_weight, positive=False)
            Q = np.diag([qp] * 3 + [qv] * 3)
        if R is None:
            R = np.eye(2) * _weight("torque_weight", torque_weight, positive=True)
        if isinstance(final_weight, _NUMBER):
            final_weight = np.eye(6) * _weight("final_weight", float(final_weight), positive=False)
        state = _weight_matrix("Q", Q, 6, definite=False)
        final = state if final_weight is None else final_weight
        return cls(
            state,
            _weight_matrix("R", R, 2, definite=True),
            _weight_matrix("final_weight", final, 6, definite=False),
        )


def discretize(model: LinearModel, h: float) -> LinearModel:
    """x_{k+1} = A_d x_k + B_d u_k for dx/dt = A x + B u with u held over h [s]: the series
    A_d = I + A h + A^2 h^2 / 2, B_d = (I h + A h^2 / 2) B of the exact zero-order hold, to
    second order; batched over N models (N, 6, 6) and (N, 6, 2)."""
    A, B = model
    half = 0.5 * h * h
    return LinearModel(np.eye(6) + A * h + (A @ A) * half, B * h + (A @ B) * half)


def goal_hold(arm: Arm, q_goal: Array, h: float) -> tuple[Array, LinearModel]:
    """The static torques (3,) that hold the arm at rest at ``q_goal`` (gravity; zero in a
    horizontal plane) and the discrete model (1 step) of h [s] there.

    The passive entry is what the passive joint would need: in a vertical plane the goal is an
    equilibrium only where it is zero (link 3 hanging along gravity).
    """
    rest = np.zeros((1, 3))
    static = inverse_dynamics(arm, q_goal[None], rest, rest)[0]
    applied = np.array([static[0], static[1], 0.0])
    return static, discretize(linearized_dynamics(arm, q_goal[None], rest, applied[None]), h)


def riccati_gains(model: LinearModel, weights: LQRWeights) -> Array:
    """Gains K_k (N, 2, 6) of the discrete model's N steps, u_k = -K_k x_k, by the backward
    Riccati recursion from P_N = ``weights.final``:
    K_k = (R + B'PB)^-1 B'PA, P_k = Q + A'PA - (B'PA)' K_k.

    A'PA, B'PA and B'PB come from one product [A B]' P [A B] and the 2 x 2 solve is written out:
    a knot costs a few numpy calls, and the recursion is most of the controller's construction.
    """
    n = model.A.shape[0]
    AB = np.concatenate((model.A, model.B), axis=2)
    ABt = np.ascontiguousarray(AB.transpose(0, 2, 1))
    gains = np.empty((n, 2, 6))
    Q, P = weights.Q, weights.final.copy()
    r11, r12, r21, r22 = weights.R.ravel().tolist()
    for k in range(n - 1, -1, -1):
        W = ABt[k] @ (P @ AB[k])
        BPA = W[6:, :6]
        (s11, s12), (s21, s22) = W[6:, 6:].tolist()
        s11, s12, s21, s22 = s11 + r11, s12 + r12, s21 + r21, s22 + r22
        det = s11 * s22 - s12 * s21
        gain = np.array(((s22 / det, -s12 / det), (-s21 / det, s11 / det))) @ BPA
        gains[k] = gain
        P = Q + W[:6, :6] - BPA.T @ gain
        if k % _RESYMMETRIZE == 0:
            P = 0.5 * (P + P.T)
    return gains


def _read_only(array: Array) -> Array:
    array.setflags(write=False)
    return array


class TVLQRController(Controller):
    """Time-varying LQR along ``plan``, stepped once per ``period`` [s].

    ``position_weight`` [1/rad^2 or 1/m^2], ``velocity_weight`` [s^2/rad^2 or s^2/m^2] and
    ``torque_weight`` [1/(N m)^2 or 1/N^2] make the diagonal weights; ``Q`` (6, 6) and ``R`` (2, 2)
    replace them; ``final_weight`` (a number times the identity, or (6, 6); default Q) weighs the
    state error at the end. The gains are computed here, one per period, for plans of at least
    :data:`MIN_PLAN_PERIODS` periods. From T on it holds the goal at rest with the static torques
    there and the last gain (event ``end_of_plan``, mode hold), the gain of one more period spent
    at the goal.
    """

    kind = "tvlqr"
    vectorizes = True

    def __init__(
        self,
        plan: Plan,
        period: float = 1e-3,
        *,
        position_weight: float = 10.0,
        velocity_weight: float = 100.0,
        torque_weight: float = 0.1,
        final_weight: float | ArrayLike | None = None,
        Q: ArrayLike | None = None,
        R: ArrayLike | None = None,
        measurements: Measurements = "state",
        latency: int = 0,
        safety: SafetyLimits | bool | None = None,
    ) -> None:
        super().__init__(plan, period, measurements, latency, safety)
        self.weights = LQRWeights.from_options(
            position_weight, velocity_weight, torque_weight, final_weight, Q, R
        )
        knots = math.ceil(plan.duration / self.period - 1e-9) + 1
        times = np.arange(knots) * self.period
        knot = plan.joints(np.minimum(times, plan.duration))
        middle = plan.sample(np.minimum(times[:-1] + 0.5 * self.period, plan.duration))
        static, hold = goal_hold(plan.arm, knot.q[-1], self.period)
        mid = middle.joints
        track = discretize(linearized_dynamics(plan.arm, mid.q, mid.qd, middle.tau), self.period)
        model = LinearModel(np.vstack((track.A, hold.A)), np.vstack((track.B, hold.B)))
        self.x_reference = _read_only(np.hstack((knot.q, np.vstack((knot.qd[:-1], np.zeros(3))))))
        """Joint state (N, 6) at the knots t_k = k h of the plan (h the period); the last, at
        T, is the goal at rest."""
        self.tau_reference = _read_only(np.vstack((middle.tau[:, :2], static[:2])))
        """Actuated torques (N, 2) [N m or N] held from each knot: the plan's in the middle of
        the period, where the model is linearized too (D10); the last holds the goal at rest."""
        gains = riccati_gains(model, self.weights)
        if not np.all(np.isfinite(gains)):
            raise InvalidWeightsError(
                "the weights", self.weights, "weights whose Riccati recursion stays finite",
                "gains that are not finite (scale the weights closer to 1)",
            )  # fmt: skip
        self.gains = _read_only(gains)
        """Gains K_k (N, 2, 6) of tau = tau_k - K_k (x - x_k); the last one holds the goal."""
        self._angles = [i for i, kind in enumerate(plan.arm.joint_types) if kind == "R"]

    def _reset(self, q: list[float], qd: list[float]) -> None:
        """Nothing to start: the controller keeps no state but its mode and events."""

    def _end_detail(self) -> str:
        return "plan finished: holding the goal (last gain)"

    def _track(self, t: float, q: list[float], qd: list[float]) -> Array:
        """tau = tau_k - K_k e, with e the joint-state error at the knot k nearest to t [s] and
        revolute joints' position errors wrapped to [-pi, pi) [rad]."""
        return self._law(min(max(round(t / self.period), 0), len(self.gains) - 2), q, qd)

    def _hold(self, t: float, q: list[float], qd: list[float]) -> Array:
        """The goal at rest, with its static torques and the last gain."""
        return self._law(len(self.gains) - 1, q, qd)

    def _law(self, k: int, q: list[float], qd: list[float]) -> Array:
        error = (np.array(q + qd) - self.x_reference[k]).tolist()
        for i in self._angles:
            error[i] = wrap_angle(error[i])
        return np.asarray(self.tau_reference[k] - self.gains[k] @ np.array(error))

    def _reset_batch(self, q: Array, qd: Array) -> None:
        """Nothing to start, as for one run."""

    def _step_batch(self, t: float, q: Array, qd: Array) -> tuple[Array, list[tuple[int, str]]]:
        last = len(self.gains) - 1
        k = np.where(
            self.modes == Mode.TRACK.code, min(max(round(t / self.period), 0), last - 1), last
        )
        error = np.concatenate((q, qd), axis=1) - self.x_reference[k]
        error[:, self._angles] = wrap_angle(error[:, self._angles])
        tau = self.tau_reference[k] - np.einsum("bij,bj->bi", self.gains[k], error)
        return tau, []
