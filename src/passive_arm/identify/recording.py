"""Record an excitation motion on a simulated plant, as a log of a real arm would hold it.

A joint-space controller (collocated partial feedback linearization on the nominal model, Spong
1994: the actuated joints' accelerations are commanded, the passive joint's follow from its
equation, the torques from the whole model, plus PD feedback on the actuated joints) runs at
``period`` on the plant's measurements, with a zero-order hold, and the plant is integrated by
RK4 in between. What is logged is what a real log holds: the joint positions the plant's sensors
report (an :class:`~passive_arm.plants.Encoder` rounds them to its counts) and the torques
commanded, while the joints receive what the plant's actuators make of them
(:class:`~passive_arm.plants.TorqueNoise`, delays, limits). Velocities are not logged: the
identification works from positions.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from passive_arm._numbers import FRACTION, callback, real
from passive_arm.exceptions import InvalidNumberError, NonFiniteStateError
from passive_arm.identify.excitation import ActuatedMotion
from passive_arm.integrators import rk4_step
from passive_arm.plants import Plant
from passive_arm.plants.base import plant_of
from passive_arm.recordings.run import RecordedRun, recorded_run

Array = NDArray[np.float64]

BANDWIDTH = 20.0
"""Natural frequency [rad/s] of the PD feedback on the actuated joints (critically damped)."""


def record_excitation(
    plan: ActuatedMotion,
    plant: Plant,
    period: float = 1e-3,
    progress: Callable[[float], None] | None = None,
) -> RecordedRun:
    """Run ``plan`` on ``plant`` under the module docstring's controller at ``period`` [s] and
    return the log: times, measured positions, commanded torques (no velocities)."""
    plant = plant_of(plant)
    period = real("period", period, "s")
    if not (math.isfinite(period) and 0.0 < period <= plan.duration / 10):
        raise InvalidNumberError("period", period, "s, positive and a tenth of the plan at most")
    callback("progress", progress, FRACTION)
    t = plan.times(1.0 / period)
    reference = plan.actuated(t)
    law = _collocated_law(plan)
    plant.reset()
    q0, qd0 = plan.start()
    x, held = [*q0.tolist(), *qd0.tolist()], [0.0, 0.0]

    def rates(_: float, state: list[float]) -> list[float]:
        return [*state[3:], *plant.accelerations(state[:3], state[3:], held)]

    positions, commanded = np.empty((t.size, 3)), np.empty((t.size, 2))
    for k in range(t.size):
        measured = plant.measure(x)
        tau = law(measured, reference[0][k], reference[1][k], reference[2][k])
        positions[k], commanded[k] = measured[:3], tau
        held = plant.actuate(tau, float(t[k])).tolist()
        if k + 1 < t.size:
            x = rk4_step(rates, float(t[k]), x, float(t[k + 1] - t[k]))
            if not math.isfinite(sum(x)):
                raise NonFiniteStateError(x[:3], x[3:], held)
        if progress is not None and k % max(1, t.size // 100) == 0:
            progress(k / t.size)
    if progress is not None:
        progress(1.0)
    return recorded_run(
        t, positions, commanded, plan.arm.joint_names, source=f"excitation on {plant.describe()}"
    )


def _collocated_law(plan: ActuatedMotion) -> Callable[[list[float], Array, Array, Array], Array]:
    """The controller: tau (2,) at state x (6) for the reference position, rate, acceleration."""
    arm = plan.arm
    model, data = arm.model, arm.model.createData()
    kp, kd = BANDWIDTH**2, 2.0 * BANDWIDTH

    def law(x: list[float], q_ref: Array, qd_ref: Array, qdd_ref: Array) -> Array:
        config = arm.configuration_of(x[0], x[1], x[2])
        qd = np.array(x[3:])
        M = pin.crba(model, data, config)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(model, data, config, qd)
        wanted = qdd_ref + kd * (qd_ref - qd[:2]) + kp * (q_ref - np.array(x[:2]))
        passive = -(M[2, :2] @ wanted + h[2]) / M[2, 2]
        return np.asarray(M[:2, :2] @ wanted + M[:2, 2] * passive + h[:2])

    return law
