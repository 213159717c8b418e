"""Record an excitation motion on a simulated plant, as a log of a real arm would hold it.

A joint-space controller (collocated partial feedback linearization on the nominal model, Spong
1994: the actuated joints' accelerations are commanded, the passive joint's follow from its
equation, the torques from the whole model, plus PD feedback on the actuated joints) runs at
``period`` with a zero-order hold, the plant is integrated by RK4 in between. What is logged is
what a real log holds: the encoders' positions, quantized to ``encoder_counts`` per turn (of a
revolute joint; per metre of a prismatic one), and the commanded torques, while the joints
receive those plus Gaussian noise of ``torque_noise`` [N m or N] per period (actuator and current
ripple). Velocities are not logged: the identification works from positions.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from passive_arm._numbers import FRACTION, callback, real, whole_number
from passive_arm.exceptions import InvalidNumberError, NonFiniteStateError
from passive_arm.identify.excitation import ActuatedMotion
from passive_arm.integrators import rk4_step
from passive_arm.plants import Plant
from passive_arm.plants.wrappers import plant_of
from passive_arm.recordings.run import RecordedRun, recorded_run

Array = NDArray[np.float64]

BANDWIDTH = 20.0
"""Natural frequency [rad/s] of the PD feedback on the actuated joints (critically damped)."""


def quantized(q: Array, counts: int | None, kinds: str) -> Array:
    """Joint positions (N, 3) as encoders of ``counts`` steps per turn [rad] (or per metre, for
    a prismatic joint of ``kinds``, e.g. 'RRR') read them (None: exact)."""
    if counts is None:
        return np.array(q, dtype=float)
    steps = np.array([2.0 * math.pi / counts if kind == "R" else 1.0 / counts for kind in kinds])
    return np.asarray(np.round(q / steps) * steps)


def record_excitation(
    plan: ActuatedMotion,
    plant: Plant,
    period: float = 1e-3,
    encoder_counts: int | None = None,
    torque_noise: float = 0.0,
    seed: int = 0,
    progress: Callable[[float], None] | None = None,
) -> RecordedRun:
    """Run ``plan`` on ``plant`` under the module docstring's controller at ``period`` [s] and
    return the log: times, quantized positions, commanded torques (no velocities)."""
    plant = plant_of(plant)
    period = real("period", period, "s")
    if not (math.isfinite(period) and 0.0 < period <= plan.duration / 10):
        raise InvalidNumberError("period", period, "s, positive and a tenth of the plan at most")
    counts = None if encoder_counts is None else whole_number("encoder_counts", encoder_counts, 2)
    noise = real("torque_noise", torque_noise, "N m or N")
    if not (math.isfinite(noise) and noise >= 0.0):
        raise InvalidNumberError("torque_noise", torque_noise, "N m or N, zero or more")
    callback("progress", progress, FRACTION)
    rng = np.random.default_rng(whole_number("seed", seed, 0))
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
        tau = law(x, reference[0][k], reference[1][k], reference[2][k])
        positions[k], commanded[k] = x[:3], tau
        applied = plant.actuate(tau + noise * rng.standard_normal(2))
        held = applied.tolist()
        if k + 1 < t.size:
            x = rk4_step(rates, float(t[k]), x, float(t[k + 1] - t[k]))
            if not math.isfinite(sum(x)):
                raise NonFiniteStateError(x[:3], x[3:], held)
        if progress is not None and k % max(1, t.size // 100) == 0:
            progress(k / t.size)
    if progress is not None:
        progress(1.0)
    return recorded_run(
        t,
        quantized(positions, counts, plan.arm.kind),
        commanded,
        plan.arm.joint_names,
        source=f"excitation on {plant.describe()}",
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
