"""Closed-loop simulation: Pinocchio's forward dynamics (ABA) driven by a controller.

The plant is the arm with zero passive torque; the controller is evaluated inside every stage of a
fixed-step RK4 integrator (the paper's continuous setting), with the compensator state (xi, eta)
integrated together with the joints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from passive_arm.controller import FlatTrackingController
from passive_arm.model import Arm

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SimulationResult:
    """Arrays of a closed-loop run at every step: times (N,), joints (N, 3), torques (N, 2),
    measured and desired CP (N, 2), gamma, xi and eta (N,)."""

    t: Array
    q: Array
    qd: Array
    tau: Array
    cp: Array
    cp_reference: Array
    gamma: Array
    xi: Array
    eta: Array

    @property
    def cp_error(self) -> Array:
        """Desired minus actual CP position (N, 2) [m]."""
        return np.asarray(self.cp_reference - self.cp)


def simulate(
    arm: Arm,
    controller: FlatTrackingController,
    q0: Array,
    qd0: Array,
    xi0: float,
    eta0: float,
    t_end: float,
    dt: float = 1e-3,
) -> SimulationResult:
    """Integrate the closed loop from (q0, qd0, xi0, eta0) to ``t_end`` [s], RK4 step ``dt``."""
    if not dt > 0.0:
        raise ValueError(f"dt must be positive, got {dt}")
    data = arm.model.createData()

    def rates(t: float, x: Array) -> tuple[Array, Array]:
        q, qd, xi, eta = x[:3], x[3:6], x[6], x[7]
        out = controller(t, q, qd, float(xi), float(eta))
        tau = np.r_[out.tau, 0.0]
        qdd = pin.aba(arm.model, data, arm.configuration(q), qd, tau)
        return np.concatenate([qd, qdd, [out.xid, out.etad]]), out.tau

    steps = round(t_end / dt)
    x = np.concatenate([q0, qd0, [xi0, eta0]]).astype(float)
    states = np.empty((steps + 1, 8))
    torques = np.empty((steps + 1, 2))
    for k in range(steps):
        now = k * dt
        k1, torques[k] = rates(now, x)
        states[k] = x
        k2, _ = rates(now + dt / 2, x + dt / 2 * k1)
        k3, _ = rates(now + dt / 2, x + dt / 2 * k2)
        k4, _ = rates(now + dt, x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    states[steps] = x
    _, torques[steps] = rates(steps * dt, x)
    t = np.arange(steps + 1, dtype=np.float64) * dt
    cp, ref, gam = np.empty((steps + 1, 2)), np.empty((steps + 1, 2)), np.empty(steps + 1)
    for k in range(steps + 1):
        out = controller(t[k], states[k, :3], states[k, 3:6], states[k, 6], states[k, 7])
        cp[k], ref[k], gam[k] = out.flags[0], out.reference[0], out.gamma
    return SimulationResult(
        t=t,
        q=states[:, :3],
        qd=states[:, 3:6],
        tau=torques,
        cp=cp,
        cp_reference=ref,
        gamma=gam,
        xi=states[:, 6],
        eta=states[:, 7],
    )
