"""Many closed-loop runs at once: the sampled-data tracking loop vectorized across runs.

Monte Carlo studies run the same plan from many initial states, on plants whose masses and
inertias differ from the controller's model by a factor per run. One Pinocchio batched call
(``abaInParallel``, ``rneaInParallel``) serves all runs at each integrator stage, and the
controller's flat maps are numpy operations on arrays of runs (the same component formulas as the
single controller's); so a batch of a hundred runs costs about ten single runs. Its floor is
Pinocchio's own cost: per step four ``abaInParallel`` calls (the RK4 stages) and one
``rneaInParallel`` over twice the runs (the torques).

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
from passive_arm.controller import DEFAULT_POLES, Gains, feedback
from passive_arm.dynamics import default_threads
from passive_arm.flat import NUMPY_TRIG, cp_derivatives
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
    gains = Gains.from_poles([float(p) for p in np.ravel(poles)])
    loop = _BatchLoop(plan, gains, threads, runs, gamma_threshold, hold_damping)

    errors = np.empty((samples + 1, runs, 2))
    applied = np.zeros((runs, 3))  # actuated torques over the mass scale; none on the passive joint
    singular_time = np.full(runs, np.nan)
    for k in range(samples + 1):
        now = k * period
        tau, (alpha1, alpha2), thetad, gamma_ok, (error_x, error_y) = loop.control(
            now, q, qd, xi, eta
        )
        errors[k, :, 0], errors[k, :, 1] = error_x, error_y
        fresh = ~gamma_ok & np.isnan(singular_time)
        singular_time[fresh] = now
        if k == samples:
            break
        applied[:, :2] = tau / scale[:, None]
        for _ in range(per_sample):
            q, qd = loop.rk4(q, qd, applied, dt)
        tracking = gamma_ok & (now < plan.duration - 1e-12)
        xi_next = xi + (eta - 2.0 * thetad * alpha2) * period + 0.5 * alpha1 * period**2
        xi = np.where(tracking, xi_next, xi)
        eta = np.where(tracking, eta + alpha1 * period, eta)
    t = np.arange(errors.shape[0], dtype=np.float64) * period
    return BatchResult(t, errors, q, qd, ~np.isnan(singular_time), singular_time)


class _BatchLoop:
    """The controller vectorized across runs, and the batched plant."""

    def __init__(
        self,
        plan: Plan,
        gains: Gains,
        threads: int,
        runs: int,
        gamma_threshold: float,
        hold_damping: float,
    ) -> None:
        self.arm, self.plan, self.gains, self.threads = plan.arm, plan, gains, threads
        self.pool = plan.arm.model_pool(threads)
        self.gamma_threshold, self.hold_damping = gamma_threshold, hold_damping
        self._held = np.zeros(runs, dtype=bool)  # runs whose singularity guard has acted
        # RNEA sees every run twice, with accelerations (qdd1, qdd2, 0) and then (qdd1, qdd2, 1)
        self._accelerations = np.zeros((2 * runs, 3))
        self._accelerations[runs:, 2] = 1.0
        self._configurations = np.zeros((2 * runs, plan.arm.model.nq))
        self._velocities = np.zeros((2 * runs, 3))

    def control(
        self, t: float, q: Array, qd: Array, xi: Array, eta: Array
    ) -> tuple[Array, tuple[Array, Array], Array, NDArray[np.bool_], tuple[Array, Array]]:
        """Torques (B, 2), held inputs (alpha1, alpha2), theta_dot (B,), gamma-ok mask and the CP
        errors (x, y), each (B,)."""
        arm, plan = self.arm, self.plan
        q1, q2, qd1, qd2 = q[:, 0], q[:, 1], qd[:, 0], qd[:, 1]
        frame = kinematics.base_frame(arm, q1, q2)
        xd, yd = frame.j11 * qd1 + frame.j12 * qd2, frame.j21 * qd1 + frame.j22 * qd2
        theta = kinematics.link_angle(arm, q)
        thetad = kinematics.link_rate(arm, qd)
        gx, gy = arm.gravity.tolist()
        flags = cp_derivatives(
            frame.px, frame.py, np.cos(theta), np.sin(theta), xd, yd, thetad, xi, eta, arm.K, gx, gy
        )
        desired = plan.flat_at(t)
        _, link = feedback(self.gains, desired, flags, arm.K, plan.sign, gx, gy, NUMPY_TRIG)
        alpha1, alpha2, ax, ay = link[9:13]
        gamma = xi - arm.K * thetad**2
        ok = gamma * plan.sign >= self.gamma_threshold
        self._held |= ~ok
        track = ~self._held & (t < plan.duration - 1e-12)
        ax = np.where(track, ax, -self.hold_damping * xd)
        ay = np.where(track, ay, -self.hold_damping * yd)
        qdd1, qdd2 = kinematics.actuated_accelerations(arm, frame, qd1, qd2, ax, ay)
        # one RNEA call over 2B samples: M qdd + h at qdd3 = 0 and at qdd3 = 1 (RNEA is affine in
        # the acceleration, so their difference is M's third column)
        n = len(q)
        self._accelerations[:n, 0] = self._accelerations[n:, 0] = qdd1
        self._accelerations[:n, 1] = self._accelerations[n:, 1] = qdd2
        self._configurations[:n] = self._configurations[n:] = arm.configuration(q)
        self._velocities[:n] = self._velocities[n:] = qd
        out = self._rnea(self._configurations, self._velocities, self._accelerations)
        r0, column = out[:n], out[n:] - out[:n]
        qdd3 = -r0[:, 2] / column[:, 2]
        tau = r0[:, :2] + column[:, :2] * qdd3[:, None]
        alpha = (np.where(track, alpha1, 0.0), np.where(track, alpha2, 0.0))
        error = (desired[0, 0] - flags[0], desired[0, 1] - flags[1])
        return tau, alpha, thetad, ~self._held, error

    def _rnea(self, q: Array, v: Array, a: Array) -> Array:
        """RNEA torques (N, 3) for samples (N, nq), (N, 3), (N, 3), in one batched call."""
        out = pin.rneaInParallel(self.threads, self.pool, q.T, v.T, a.T)
        return np.asarray(out).reshape(3, -1).T

    def rk4(self, q: Array, qd: Array, tau: Array, h: float) -> tuple[Array, Array]:
        """One RK4 step of the plants under held torques (B, 3)."""

        def accel(qq: Array, vv: Array) -> Array:
            config = self.arm.configuration(qq).T
            out = pin.abaInParallel(self.threads, self.pool, config, vv.T, tau.T)
            return np.asarray(out).reshape(3, -1).T

        half = 0.5 * h
        a1 = accel(q, qd)
        v2 = qd + half * a1
        a2 = accel(q + half * qd, v2)
        v3 = qd + half * a2
        a3 = accel(q + half * v2, v3)
        v4 = qd + h * a3
        a4 = accel(q + h * v3, v4)
        sixth = h / 6.0
        q_next = q + sixth * (qd + v4 + 2.0 * (v2 + v3))
        qd_next = qd + sixth * (a1 + a4 + 2.0 * (a2 + a3))
        return q_next, qd_next
