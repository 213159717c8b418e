"""The passive joint's motion when the actuated joints follow a prescribed motion, on a model.

With q1, q2 and their rates given, the passive joint's equation (zero torque but its friction)
fixes its acceleration: M33 qdd3 = -(M31 qdd1 + M32 qdd2 + h3) - tau_f3. The right-hand side is
minus the RNEA torque of the passive joint at qdd3 = 0, and M33 (the passive link's inertia about
its joint, the last body of the chain) is constant, so one RNEA call per integrator stage gives
qdd3 (RK4 on the passive joint's angle and rate). Several motions of one arm are integrated
together, with one batched RNEA call per stage for all of them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from passive_arm.dynamics import inverse_dynamics
from passive_arm.integrators import rk4_step

if TYPE_CHECKING:
    from passive_arm.identify.excitation import ActuatedMotion

Array = NDArray[np.float64]

COULOMB_SMOOTHING = 0.01
"""Speed [rad/s or m/s] over which the model's dry friction on the passive joint rises, as in
the plants (docs/derivations.md, D12)."""


class PassiveResponse(NamedTuple):
    """The joint motion (N, 3) at times ``t`` (N,) and the torques ``tau`` (N, 3) it needs on the
    model (the passive one zero up to its friction)."""

    t: Array
    q: Array
    qd: Array
    qdd: Array
    tau: Array


def passive_response(plan: ActuatedMotion, rate: float) -> PassiveResponse:
    """The nominal model's response (friction of its URDF included) to ``plan``'s actuated
    motion, sampled at ``rate`` [Hz] over [0, T]."""
    return passive_responses([plan], rate)[0]


def passive_responses(plans: Sequence[ActuatedMotion], rate: float) -> list[PassiveResponse]:
    """:func:`passive_response` of several plans of one arm and duration, integrated together."""
    arm = plans[0].arm
    model, data = arm.model, arm.model.createData()
    t = plans[0].times(rate)
    step = float(t[1] - t[0])
    half = np.linspace(0.0, float(t[-1]), 2 * t.size - 1)
    motions = [plan.actuated(half) for plan in plans]
    qa, qda, qdda = (np.stack([m[i] for m in motions], axis=1) for i in range(3))  # (2N-1, B, 2)
    per_half = 2.0 / step
    b3, f3 = arm.joint_friction.damping[2], arm.joint_friction.friction[2]
    M33 = float(pin.crba(model, data, arm.configuration([0.0, 0.0, 0.0]))[2, 2])
    pool = arm.model_pool(1)
    count = len(plans)
    q, velocity, acceleration = np.zeros((count, 3)), np.zeros((3, count)), np.zeros((3, count))

    def rates(time: float, state: list[Array]) -> list[Array]:
        k = int(time * per_half + 0.5)
        q[:, :2], q[:, 2] = qa[k], state[0]
        velocity[:2], velocity[2] = qda[k].T, state[1]
        acceleration[:2] = qdda[k].T
        config = np.asfortranarray(arm.configuration(q).T)
        bias = np.asarray(pin.rneaInParallel(1, pool, config, velocity, acceleration))
        friction = b3 * state[1] + f3 * np.tanh(state[1] / COULOMB_SMOOTHING)
        return [state[1], -(bias.reshape(3, count)[2] + friction) / M33]

    start = np.array([plan.passive_start for plan in plans])
    states = [[start, np.zeros(count)]]
    for k in range(t.size - 1):
        states.append(rk4_step(rates, float(t[k]), states[-1], step))
    angle = np.array([s[0] for s in states])
    rate3 = np.array([s[1] for s in states])
    qdd3 = np.array([rates(float(time), s)[1] for time, s in zip(t, states, strict=True)])
    out = []
    for b, plan in enumerate(plans):
        q_a, qd_a, qdd_a = plan.actuated(t)
        joints = (
            np.column_stack([q_a, angle[:, b]]),
            np.column_stack([qd_a, rate3[:, b]]),
            np.column_stack([qdd_a, qdd3[:, b]]),
        )
        out.append(PassiveResponse(t, *joints, inverse_dynamics(arm, *joints)))
    return out
