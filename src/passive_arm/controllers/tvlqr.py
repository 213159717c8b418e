"""Time-varying LQR on the joint state along a plan, aimed at the goal's centre of percussion.

The joint dynamics are linearized along the plan in the middle of every control period and
discretized for the zero-order hold of the torques (docs/derivations.md, D10), and a backward
discrete Riccati recursion gives one gain per period: tau = tau_k - K_k (x - x_plan(t_k)),
x = (q, qd), with tau_k the plan's torques at the middle of the period. The recursion starts at T
from a terminal cost on the goal (D17): the passive link's pose at T, its CP and its angle, and
their rates, plus the cost-to-go of the LQR that holds the goal after T. The CP's error across the
link is reachable only through gamma, weakly, so a running cost on the joints alone leaves
centimetres of it at T; the terminal cost is what removes it. Unlike the flat controller of
Section 5 it never divides by gamma, so it has no singularity to stop at; but it stabilizes the
plan only where the linearization holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics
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

HORIZONTAL_GOAL_WEIGHTS = (1e4, 1e4)
"""The default goal weights (pose [1/m^2], its rate [s^2/m^2]) in a horizontal plane, where the
hold's cost-to-go is blind to the CP across the link: its velocity there is the passive joint's
momentum over m3 d3, which no linear feedback at rest changes (D17), so what is left of it at T
makes the CP drift during the hold. Chosen by measurement (README, the TVLQR paragraph)."""

_RESYMMETRIZE = 50
"""The Riccati matrix is symmetrized every this many periods against rounding drift."""

_DOUBLING_STEPS = 60
"""Most doubling steps for a stabilizing Riccati solution (each squares the horizon: 2^60
periods; a stabilizable model converges in a few tens)."""

_ACTUATED_STATES = [0, 1, 3, 4]
"""Entries q1, q2, qd1, qd2 of the joint state x = (q, qd)."""

_STATE_NAMES = ("q1", "q2", "q3", "qd1", "qd2", "qd3")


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
    """The cost of the errors in x = (q, qd) [rad or m, rad/s or m/s] and in the actuated torques
    u [N m or N] along the plan, per second of the run, and of the goal at T (D17):

    sum_k h (x_k' Q x_k + u_k' R u_k) + x_N' F x_N + goal |p_N|^2 + goal_rate |pd_N|^2,

    h the control period, p = (c, K theta) the error of the passive link's pose at T, its CP c
    and its angle theta at the CP's distance K [m], pd its rate [m/s], and F = ``final``, or for
    None the cost-to-go of the LQR that holds the goal after T. ``Q`` (6, 6) and ``final``
    positive semi-definite, ``R`` (2, 2) positive definite, ``goal`` [1/m^2] and ``goal_rate``
    [s^2/m^2] >= 0; checked on construction.
    """

    Q: Array
    R: Array
    final: Array | None = None
    goal: float = 0.0
    goal_rate: float = 0.0

    def __post_init__(self) -> None:
        _weight_matrix("Q", self.Q, 6, definite=False)
        _weight_matrix("R", self.R, 2, definite=True)
        if self.final is not None:
            _weight_matrix("final_weight", self.final, 6, definite=False)
        _weight("goal_weight", self.goal, positive=False)
        _weight("goal_rate_weight", self.goal_rate, positive=False)

    @classmethod
    def from_options(
        cls,
        position_weight: float,
        velocity_weight: float,
        torque_weight: float,
        final_weight: float | ArrayLike | None,
        Q: ArrayLike | None,
        R: ArrayLike | None,
        goal_weight: float = 0.0,
        goal_rate_weight: float = 0.0,
    ) -> LQRWeights:
        """Diagonal weights, each overridden by a matrix where one is given; ``final_weight`` a
        number (times the identity), a matrix, or None for the hold's cost-to-go."""
        if Q is None:
            qp = _weight("position_weight", position_weight, positive=False)
            qv = _weight("velocity_weight", velocity_weight, positive=False)
            Q = np.diag([qp] * 3 + [qv] * 3)
        if R is None:
            R = np.eye(2) * _weight("torque_weight", torque_weight, positive=True)
        if isinstance(final_weight, _NUMBER):
            final_weight = np.eye(6) * _weight("final_weight", float(final_weight), positive=False)
        final = None
        if final_weight is not None:
            final = _weight_matrix("final_weight", final_weight, 6, definite=False)
        return cls(
            _weight_matrix("Q", Q, 6, definite=False),
            _weight_matrix("R", R, 2, definite=True),
            final,
            _weight("goal_weight", goal_weight, positive=False),
            _weight("goal_rate_weight", goal_rate_weight, positive=False),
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


def riccati_gains(model: LinearModel, Q: Array, R: Array, final: Array) -> Array:
    """Gains K_k (N, 2, 6) of the discrete model's N steps, u_k = -K_k x_k, by the backward
    Riccati recursion from P_N = ``final`` with the weights of one period, ``Q`` (6, 6) and
    ``R`` (2, 2): K_k = (R + B'PB)^-1 B'PA, P_k = Q + A'PA - (B'PA)' K_k.

    A'PA, B'PA and B'PB come from one product [A B]' P [A B] and the 2 x 2 solve is written out:
    a knot costs a few numpy calls, and the recursion is most of the controller's construction.
    """
    n = model.A.shape[0]
    AB = np.concatenate((model.A, model.B), axis=2)
    ABt = np.ascontiguousarray(AB.transpose(0, 2, 1))
    gains = np.empty((n, 2, 6))
    P = final.copy()
    r11, r12, r21, r22 = R.ravel().tolist()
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


def stabilizing_riccati(A: Array, B: Array, Q: Array, R: Array) -> Array | None:
    """The stabilizing solution P of P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA (n, n), the
    cost-to-go of the discrete LQR over an infinite horizon, or None where the doubling does not
    converge or its gain does not stabilize A (a mode that no weight sees or no input reaches).

    Structure-preserving doubling: after step j, (A_j, G_j, H_j) describe 2^j periods and H_j
    is the cost-to-go over that many periods with no terminal cost; it converges quadratically.
    """
    n = A.shape[0]
    Aj, G, H = A.copy(), B @ np.linalg.solve(R, B.T), Q.copy()
    for _ in range(_DOUBLING_STEPS):
        with np.errstate(over="ignore", invalid="ignore"):  # an unreachable unstable mode
            W = np.eye(n) + G @ H
            if not np.all(np.isfinite(W)):
                return None
            WA, WG = np.linalg.solve(W, Aj), np.linalg.solve(W, G)
            H_next = H + Aj.T @ H @ WA
            G, Aj = G + Aj @ WG @ Aj.T, Aj @ WA
        if not np.all(np.isfinite(H_next)):
            return None
        converged = np.abs(H_next - H).max() <= 1e-13 * max(1.0, float(np.abs(H_next).max()))
        H = 0.5 * (H_next + H_next.T)
        if converged:
            gain = np.linalg.solve(R + B.T @ H @ B, B.T @ H @ A)
            radius = float(np.abs(np.linalg.eigvals(A - B @ gain)).max())
            return H if radius < 1.0 - 1e-12 else None
    return None


class GoalHold(NamedTuple):
    """What the controller does from T on: the static ``torques`` (2,) [N m or N] at the goal,
    the ``gain`` (2, 6) of the LQR at rest there and its ``cost_to_go`` (6, 6) per period."""

    torques: Array
    gain: Array
    cost_to_go: Array


def hold_law(arm: Arm, q_goal: Array, h: float, weights: LQRWeights) -> GoalHold:
    """The LQR at rest at ``q_goal`` with the weights of one period h [s] (D17).

    With gravity in the plane the hanging link is a pendulum that the base steers, and the LQR
    weighs all six joint states. In a horizontal plane the passive joint's momentum, and the CP's
    displacement across the link that it integrates, are out of reach of any linear feedback at
    rest (D10, D17): the LQR weighs only q1, q2, qd1, qd2, a double integrator through M^-1,
    and leaves the passive joint alone (zero gains on q3, qd3).
    """
    static, (A, B) = goal_hold(arm, q_goal, h)
    Q, R = h * weights.Q, h * weights.R
    states = list(range(6)) if np.any(arm.gravity) else _ACTUATED_STATES
    grid = np.ix_(states, states)
    P = stabilizing_riccati(A[0][grid], B[0][states], Q[grid], R)
    if P is None:
        raise InvalidWeightsError(
            "Q", weights.Q, "a weight under which an LQR can hold the goal at rest",
            f"no stabilizing gain for the states {[_STATE_NAMES[i] for i in states]} at the goal",
        )  # fmt: skip
    a, b = A[0][grid], B[0][states]
    gain, cost = np.zeros((2, 6)), np.zeros((6, 6))
    gain[:, states] = np.linalg.solve(R + b.T @ P @ b, b.T @ P @ a)
    cost[grid] = P
    return GoalHold(static[:2], gain, cost)


def link_jacobian(arm: Arm, q: Array) -> Array:
    """d(c, K theta)/dq (3, 3) [m/rad or 1] at joints ``q`` (3,): the CP c (eq. (4): the
    link-3 base plus K (cos, sin) theta) and the link angle theta at the CP's distance K, the
    passive link's pose in metres. Rows: the base's Jacobian plus K n dtheta/dq, n the normal to
    the link; then K dtheta/dq."""
    theta = float(kinematics.link_angle(arm, q))
    rates = np.array([twist.omega for twist in arm.twists])
    jacobian = np.zeros((3, 3))
    jacobian[:2, :2] = kinematics.jacobian(arm, q[None, :2])[0]
    jacobian[:2] += arm.K * np.outer((-math.sin(theta), math.cos(theta)), rates)
    jacobian[2] = arm.K * rates
    return jacobian


def terminal_cost(arm: Arm, q_goal: Array, weights: LQRWeights, hold: GoalHold) -> Array:
    """P_N (6, 6) of the joint-state error at T, the goal at rest (D17): the hold's cost-to-go
    (or ``weights.final``) plus ``weights.goal`` on the link's pose error (c, K theta) and
    ``weights.goal_rate`` on its rate, J dq and J dqd there (J = :func:`link_jacobian`)."""
    jacobian = link_jacobian(arm, q_goal)
    metric = jacobian.T @ jacobian
    cost = hold.cost_to_go.copy() if weights.final is None else weights.final.copy()
    cost[:3, :3] += weights.goal * metric
    cost[3:, 3:] += weights.goal_rate * metric
    return cost


def default_goal_weights(arm: Arm) -> tuple[float, float]:
    """The goal weights (pose [1/m^2], its rate [s^2/m^2]) for ``arm`` by default:
    :data:`HORIZONTAL_GOAL_WEIGHTS` in a horizontal plane; none with gravity in the plane, where
    the goal is an equilibrium that the hold's LQR stabilizes in all six states and its
    cost-to-go alone is the terminal cost (measured: README, the TVLQR paragraph)."""
    return (0.0, 0.0) if np.any(arm.gravity) else HORIZONTAL_GOAL_WEIGHTS


def _read_only(array: Array) -> Array:
    array.setflags(write=False)
    return array


class TVLQRController(Controller):
    """Time-varying LQR along ``plan``, stepped once per ``period`` [s], aimed at the goal's CP.

    ``position_weight`` [1/rad^2 or 1/m^2], ``velocity_weight`` [s^2/rad^2 or s^2/m^2] and
    ``torque_weight`` [1/(N m)^2 or 1/N^2] make the diagonal weights per second of the run;
    ``Q`` (6, 6) and ``R`` (2, 2) replace them. At T, ``goal_weight`` [1/m^2] weighs the
    passive link's pose error (its CP and K times its angle) and ``goal_rate_weight`` [s^2/m^2]
    its rate (default :func:`default_goal_weights`), added to ``final_weight`` on the joint state
    (a number times the identity, or (6, 6); default: the cost-to-go of the hold after T). See
    :class:`LQRWeights` and docs/derivations.md, D17. The gains are computed here, one per
    period, for plans of at least :data:`MIN_PLAN_PERIODS` periods. From T on it holds the goal
    at rest with the static torques there and the gain of the LQR at rest (event
    ``end_of_plan``, mode hold).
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
        goal_weight: float | None = None,
        goal_rate_weight: float | None = None,
        measurements: Measurements = "state",
        latency: int = 0,
        safety: SafetyLimits | bool | None = None,
        velocity_noise: float | None = None,
    ) -> None:
        super().__init__(plan, period, measurements, latency, safety, velocity_noise)
        goal_default, rate_default = default_goal_weights(plan.arm)
        goal_weight = goal_default if goal_weight is None else goal_weight
        goal_rate_weight = rate_default if goal_rate_weight is None else goal_rate_weight
        self.weights = LQRWeights.from_options(
            position_weight, velocity_weight, torque_weight, final_weight, Q, R,
            goal_weight, goal_rate_weight,
        )  # fmt: skip
        h = self.period
        knots = math.ceil(plan.duration / h - 1e-9) + 1
        times = np.arange(knots) * h
        knot = plan.joints(np.minimum(times, plan.duration))
        middle = plan.sample(np.minimum(times[:-1] + 0.5 * h, plan.duration))
        hold = hold_law(plan.arm, knot.q[-1], h, self.weights)
        mid = middle.joints
        track = discretize(linearized_dynamics(plan.arm, mid.q, mid.qd, middle.tau), h)
        self.x_reference = _read_only(np.hstack((knot.q, np.vstack((knot.qd[:-1], np.zeros(3))))))
        """Joint state (N, 6) at the knots t_k = k h of the plan (h the period); the last, at
        T, is the goal at rest."""
        self.tau_reference = _read_only(np.vstack((middle.tau[:, :2], hold.torques)))
        """Actuated torques (N, 2) [N m or N] held from each knot: the plan's in the middle of
        the period, where the model is linearized too (D10); the last holds the goal at rest."""
        self.final_cost = _read_only(terminal_cost(plan.arm, knot.q[-1], self.weights, hold))
        """P_N (6, 6), the terminal cost of the joint-state error at T (D17)."""
        gains = riccati_gains(track, h * self.weights.Q, h * self.weights.R, self.final_cost)
        if not np.all(np.isfinite(gains)):
            raise InvalidWeightsError(
                "the weights", self.weights, "weights whose Riccati recursion stays finite",
                "gains that are not finite (scale the weights closer to 1)",
            )  # fmt: skip
        self.gains = _read_only(np.concatenate((gains, hold.gain[None])))
        """Gains K_k (N, 2, 6) of tau = tau_k - K_k (x - x_k); the last one holds the goal."""
        self._angles = [i for i, kind in enumerate(plan.arm.joint_types) if kind == "R"]

    def _reset(self, q: list[float], qd: list[float]) -> None:
        """Nothing to start: the controller keeps no state but its mode and events."""

    def _end_detail(self) -> str:
        return "plan finished: holding the goal (its LQR at rest)"

    def _track(self, t: float, q: list[float], qd: list[float]) -> Array:
        """tau = tau_k - K_k e, with e the joint-state error at the knot k nearest to t [s] and
        revolute joints' position errors wrapped to [-pi, pi) [rad]."""
        return self._law(min(max(round(t / self.period), 0), len(self.gains) - 2), q, qd)

    def _hold(self, t: float, q: list[float], qd: list[float]) -> Array:
        """The goal at rest, with its static torques and the gain of its LQR (D17)."""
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
