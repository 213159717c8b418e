"""Many closed-loop runs at once: the sampled-data tracking loop vectorized across runs.

Monte Carlo studies run the same plan from many initial states, on plants whose masses,
inertias, K and passive friction differ from the controller's model by a factor per run. One
Pinocchio batched call (``abaInParallel``, ``rneaInParallel``) serves all runs at each integrator
stage, and the
controller's flat maps are numpy operations on arrays of runs (the same component formulas as the
single controller's); so a batch of a hundred runs costs about ten single runs. Its floor is
Pinocchio's own cost: per step four ``abaInParallel`` calls (the RK4 stages) and one
``rneaInParallel`` over twice the runs (the torques).

:class:`~passive_arm.plants.PinocchioPlant` with one error per run keeps all plants on one
Pinocchio model (docs/derivations.md, D8). The loop is the sampled-data one of
:func:`passive_arm.simulation.simulate` (zero-order hold, compensator integrated from the held
inputs by RK4, RK4 plant), with the same hold mode after T and the same singularity guard.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics
from passive_arm.controllers.base import DEFAULT_GUARD, Guard, compensator_step
from passive_arm.controllers.flat import DEFAULT_POLES, Gains, feedback
from passive_arm.dynamics import default_threads
from passive_arm.exceptions import InvalidPlantError
from passive_arm.flat import NUMPY_TRIG, cp_derivatives
from passive_arm.integrators import rk4_step
from passive_arm.plants import PinocchioPlant, Plant, PlantErrors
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
    K_scale: ArrayLike = 1.0,
    passive_friction: ArrayLike = 0.0,
    plant: Plant | None = None,
    t_end: float | None = None,
    dt: float = 1e-3,
    control_period: float = 1e-3,
    poles: ArrayLike = DEFAULT_POLES,
    guard: Guard = DEFAULT_GUARD,
    threads: int | None = None,
) -> BatchResult:
    """Track ``plan`` from B initial states (q0, qd0: (B, 3); xi0, eta0: (B,)) at once.

    The plants: ``plant`` (its ``accelerations_batch``), or by default Pinocchio's with one model
    error per run, ``mass_scale``, ``K_scale`` and ``passive_friction`` [N m s/rad] (B,) (see
    :class:`~passive_arm.plants.PinocchioPlant`). ``dt`` is the RK4 step [s],
    ``control_period`` [s] a multiple of it.
    """
    q = np.atleast_2d(np.asarray(q0, dtype=float)).copy()
    qd = np.atleast_2d(np.asarray(qd0, dtype=float)).copy()
    runs = q.shape[0]
    xi = np.broadcast_to(np.asarray(xi0, dtype=float), (runs,)).copy()
    eta = np.broadcast_to(np.asarray(eta0, dtype=float), (runs,)).copy()
    t_end = plan.duration if t_end is None else float(t_end)
    check_steps(dt, t_end, control_period)
    per_sample = max(1, round(control_period / dt))
    period = per_sample * dt
    samples = round(t_end / period)
    plant = _batch_plant(plan, runs, plant, (mass_scale, K_scale, passive_friction), threads)
    gains = Gains.from_poles([float(p) for p in np.ravel(poles)])
    loop = _BatchLoop(plan, gains, threads, runs, guard)

    errors = np.empty((samples + 1, runs, 2))
    singular_time = np.full(runs, np.nan)

    def rates(t: float, x: list[Array]) -> list[Array]:
        return [x[1], plant.accelerations_batch(x[0], x[1], held)]

    for k in range(samples + 1):
        now = k * period
        c = loop.control(now, q, qd, xi, eta)
        errors[k, :, 0], errors[k, :, 1] = c.error_x, c.error_y
        fresh = ~c.gamma_ok & np.isnan(singular_time)
        singular_time[fresh] = now
        if k == samples:
            break
        held = plant.actuate(c.tau, now)
        for _ in range(per_sample):
            q, qd = rk4_step(rates, now, [q, qd], dt)
        tracking = c.gamma_ok & (now < plan.duration - 1e-12)
        xi_next, eta_next = compensator_step(xi, eta, c.thetad, c.alpha1, c.alpha2, period)
        xi = np.where(tracking, xi_next, xi)
        eta = np.where(tracking, eta_next, eta)
    t = np.arange(errors.shape[0], dtype=np.float64) * period
    return BatchResult(t, errors, q, qd, ~np.isnan(singular_time), singular_time)


def _batch_plant(
    plan: Plan,
    runs: int,
    plant: Plant | None,
    errors: tuple[ArrayLike, ArrayLike, ArrayLike],
    threads: int | None,
) -> Plant:
    """The given plant, or Pinocchio's with the per-run (mass, K, friction) errors; refused with
    measurement noise, which the batch does not draw."""
    if plant is None:
        scales, k_scales, friction = (
            np.broadcast_to(np.asarray(v, float), (runs,)) for v in errors
        )
        per_run = PlantErrors(scales, k_scales, friction)
        plant = PinocchioPlant(plan.arm, per_run, threads=threads)
    if not plant.exact_sensors:
        raise InvalidPlantError(
            "the batch has no measurement noise; run noisy plants one by one with track()"
        )
    return plant


class BatchControl(NamedTuple):
    """One control step of the batch, per run (B,): the torques (B, 2), the held compensator
    inputs, theta_dot, whether gamma is clear of the singularity, and the CP errors."""

    tau: Array
    alpha1: Array
    alpha2: Array
    thetad: Array
    gamma_ok: NDArray[np.bool_]
    error_x: Array
    error_y: Array


class _BatchLoop:
    """The flat controller vectorized across runs (the single controller's component formulas
    and the shared guard), with its torques from one batched RNEA call."""

    def __init__(
        self, plan: Plan, gains: Gains, threads: int | None, runs: int, guard: Guard
    ) -> None:
        self.arm, self.plan, self.gains, self.guard = plan.arm, plan, gains, guard
        self.threads = default_threads(runs * 10) if threads is None else threads
        self.pool = plan.arm.model_pool(self.threads)
        self._held = np.zeros(runs, dtype=bool)  # runs whose singularity guard has acted
        # RNEA sees every run twice, with accelerations (qdd1, qdd2, 0) and then (qdd1, qdd2, 1)
        self._accelerations = np.zeros((2 * runs, 3))
        self._accelerations[runs:, 2] = 1.0
        self._configurations = np.zeros((2 * runs, plan.arm.model.nq))
        self._velocities = np.zeros((2 * runs, 3))

    def control(self, t: float, q: Array, qd: Array, xi: Array, eta: Array) -> BatchControl:
        """The control step at time t for the runs' states and compensators."""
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
        ok = np.asarray(self.guard.gamma_ok(xi - arm.K * thetad**2, plan.sign), dtype=bool)
        self._held |= ~ok
        track = ~self._held & (t < plan.duration - 1e-12)
        hold_x, hold_y = self.guard.hold_acceleration(xd, yd)
        ax = np.where(track, link.ax, hold_x)
        ay = np.where(track, link.ay, hold_y)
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
        return BatchControl(
            tau,
            np.where(track, link.alpha1, 0.0),
            np.where(track, link.alpha2, 0.0),
            thetad,
            ~self._held,
            desired[0, 0] - flags[0],
            desired[0, 1] - flags[1],
        )

    def _rnea(self, q: Array, v: Array, a: Array) -> Array:
        """RNEA torques (N, 3) for samples (N, nq), (N, 3), (N, 3), in one batched call."""
        out = pin.rneaInParallel(self.threads, self.pool, q.T, v.T, a.T)
        return np.asarray(out).reshape(3, -1).T
