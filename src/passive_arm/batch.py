"""Many closed-loop runs at once: the sampled-data tracking loop vectorized across runs.

Monte Carlo studies run the same plan from many initial states, on plants whose masses and
inertias differ from the controller's model by a factor per run. One Pinocchio batched call
(``abaInParallel``, ``rneaInParallel``) serves all runs at each integrator stage, and the
controller's flat maps are numpy operations on arrays of runs; so a batch costs little more than
one run.

Uniform scaling is what makes the plants batchable with one Pinocchio model: scaling every mass and
inertia by s scales M(q) and h(q, qd) by s, so the scaled plant's accelerations are the nominal
ABA's at torques tau / s (exactly, gravity included). The loop is the sampled-data one of
:func:`passive_arm.simulation.simulate` (zero-order hold, compensator integrated from the held
inputs by RK4, RK4 plant), with the same hold mode after T and the same singularity guard.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics
from passive_arm.controller import DEFAULT_POLES, Gains
from passive_arm.dynamics import default_threads
from passive_arm.flat import flat_outputs, link_from_flat
from passive_arm.model import Arm
from passive_arm.simulation import check_steps
from passive_arm.trajectory import Plan

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BatchResult:
    """Runs sampled at the control instants: times (N,), CP errors (N, B, 2) [m], final joint
    states (B, 3), and for each run whether its singularity guard acted (B,) and when [s]
    (NaN where it did not)."""

    t: Array
    cp_error: Array
    q: Array
    qd: Array
    singular: NDArray[np.bool_]
    singular_time: Array

    def error_at(self, time: float) -> Array:
        """|CP error| [m] of every run at the control instant nearest to ``time``."""
        k = int(np.argmin(np.abs(self.t - time)))
        return np.asarray(np.linalg.norm(self.cp_error[k], axis=-1))


def simulate_batch(
    plan: Plan,
    q0: ArrayLike,
    qd0: ArrayLike,
    xi0: ArrayLike,
    eta0: ArrayLike,
    mass_scale: ArrayLike = 1.0,
    t_end: float | None = None,
    dt: float = 1e-3,
    control_period: float = 1e-3,
    poles: ArrayLike = DEFAULT_POLES,
    gamma_threshold: float = 1e-3,
    hold_damping: float = 2.0,
    threads: int | None = None,
) -> BatchResult:
    """Track ``plan`` from B initial states (q0, qd0: (B, 3); xi0, eta0: (B,)) at once.

    ``mass_scale`` (B,) scales each plant's masses and inertias against the controller's model.
    ``dt`` is the RK4 step [s], ``control_period`` [s] a multiple of it.
    """
    arm = plan.arm
    q = np.atleast_2d(np.asarray(q0, dtype=float)).copy()
    qd = np.atleast_2d(np.asarray(qd0, dtype=float)).copy()
    runs = q.shape[0]
    xi = np.broadcast_to(np.asarray(xi0, dtype=float), (runs,)).copy()
    eta = np.broadcast_to(np.asarray(eta0, dtype=float), (runs,)).copy()
    scale = np.broadcast_to(np.asarray(mass_scale, dtype=float), (runs,)).copy()
    t_end = plan.duration if t_end is None else float(t_end)
    check_steps(dt, t_end, control_period)
    per_sample = max(1, round(control_period / dt))
    period = per_sample * dt
    samples = round(t_end / period)
    threads = default_threads(runs * 10) if threads is None else threads
    loop = _BatchLoop(arm, plan, Gains.from_poles([float(p) for p in np.ravel(poles)]), threads)
    loop.gamma_threshold, loop.hold_damping = gamma_threshold, hold_damping

    errors = np.empty((samples + 1, runs, 2))
    singular_time = np.full(runs, np.nan)
    for k in range(samples + 1):
        now = k * period
        tau, alpha, thetad, gamma_ok, cp_error = loop.control(now, q, qd, xi, eta)
        errors[k] = cp_error
        fresh = ~gamma_ok & np.isnan(singular_time)
        singular_time[fresh] = now
        if k == samples:
            break
        applied = np.column_stack([tau / scale[:, None], np.zeros(runs)])
        for _ in range(per_sample):
            q, qd = loop.rk4(q, qd, applied, dt)
        tracking = gamma_ok & (now < plan.duration - 1e-12)
        xi_next = xi + (eta - 2.0 * thetad * alpha[:, 1]) * period + 0.5 * alpha[:, 0] * period**2
        xi = np.where(tracking, xi_next, xi)
        eta = np.where(tracking, eta + alpha[:, 0] * period, eta)
    t = np.arange(errors.shape[0], dtype=np.float64) * period
    return BatchResult(t, errors, q, qd, ~np.isnan(singular_time), singular_time)


class _BatchLoop:
    """The controller vectorized across runs, and the batched plant."""

    def __init__(self, arm: Arm, plan: Plan, gains: Gains, threads: int) -> None:
        self.arm, self.plan, self.gains, self.threads = arm, plan, gains, threads
        self.pool = arm.model_pool(threads)
        self.gamma_threshold = 1e-3
        self.hold_damping = 2.0
        self._held: NDArray[np.bool_] | None = None

    def control(
        self, t: float, q: Array, qd: Array, xi: Array, eta: Array
    ) -> tuple[Array, Array, Array, NDArray[np.bool_], Array]:
        """Torques (B, 2), held inputs alpha (B, 2), theta_dot (B,), gamma-ok mask, CP errors."""
        arm, plan = self.arm, self.plan
        qa, qda = q[:, :2], qd[:, :2]
        base = kinematics.base_position(arm, qa)
        base_velocity = np.einsum("nij,nj->ni", kinematics.jacobian(arm, qa, base), qda)
        theta = kinematics.link_angle(arm, q)
        thetad = kinematics.link_rate(arm, qd)
        state = np.column_stack([base, theta, base_velocity, thetad])
        flags = flat_outputs(state, xi, eta, arm.K, arm.gravity)
        desired = plan.flat(np.array([min(t, plan.duration)]))[0]
        v = self.gains.auxiliary_input(desired, flags)
        gamma = xi - arm.K * thetad**2
        ok = gamma * plan.sign >= self.gamma_threshold
        if self._held is None:
            self._held = np.zeros(q.shape[0], dtype=bool)
        self._held |= ~ok
        track = ~self._held & (t < plan.duration - 1e-12)
        link = link_from_flat(
            np.concatenate([flags, v[:, None]], axis=1), arm.K, plan.sign, arm.gravity
        )
        a = np.where(track[:, None], link.base_acceleration, -self.hold_damping * base_velocity)
        _, qdda = kinematics.actuated_rates(arm, qa, base_velocity, a, base)
        config = arm.configuration(q).T
        zero = np.column_stack([qdda, np.zeros(len(q))])
        unit = np.column_stack([qdda, np.ones(len(q))])
        r0 = self._rnea(config, qd.T, zero.T)
        column = (
            self._rnea(config, qd.T, unit.T) - r0
        )  # M(q)[:, 2]: RNEA is affine in the acceleration
        qdd3 = -r0[:, 2] / column[:, 2]
        tau = r0[:, :2] + column[:, :2] * qdd3[:, None]
        alpha = np.column_stack([link.alpha1, link.alpha2])
        alpha[~track] = 0.0
        return tau, alpha, thetad, ~self._held, desired[0] - flags[:, 0]

    def _rnea(self, q: Array, v: Array, a: Array) -> Array:
        out = pin.rneaInParallel(self.threads, self.pool, q, v, a)
        return np.asarray(out).reshape(3, -1).T

    def rk4(self, q: Array, qd: Array, tau: Array, h: float) -> tuple[Array, Array]:
        """One RK4 step of the plants under held torques (B, 3)."""

        def accel(qq: Array, vv: Array) -> Array:
            config = self.arm.configuration(qq).T
            out = pin.abaInParallel(self.threads, self.pool, config, vv.T, tau.T)
            return np.asarray(out).reshape(3, -1).T

        a1 = accel(q, qd)
        a2 = accel(q + 0.5 * h * qd, qd + 0.5 * h * a1)
        v2 = qd + 0.5 * h * a1
        a3 = accel(q + 0.5 * h * v2, qd + 0.5 * h * a2)
        v3 = qd + 0.5 * h * a2
        a4 = accel(q + h * v3, qd + h * a3)
        v4 = qd + h * a3
        q_next = q + h / 6.0 * (qd + 2.0 * v2 + 2.0 * v3 + v4)
        qd_next = qd + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        return q_next, qd_next
