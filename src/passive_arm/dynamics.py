"""Rigid-body dynamics of the arm through Pinocchio: inverse dynamics over whole trajectories,
forward dynamics and its linearization.

RNEA is called through Pinocchio's batched C++ entry point ``rneaInParallel``, so that a
trajectory of N samples costs one Python call.
"""

from __future__ import annotations

import os
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm._numbers import arm_of, sample_rows, vector
from passive_arm.model import Arm

Array = NDArray[np.float64]


TORQUES = "one torque per joint (tau1, tau2 actuated, tau3 passive) [N m or N]"

PARALLEL_SAMPLES = 5000
"""From this many samples on, batched calls use two threads where the machine has them."""


def default_threads(samples: int) -> int:
    """Threads for a batched Pinocchio call over ``samples`` samples."""
    return min(2, os.cpu_count() or 1) if samples >= PARALLEL_SAMPLES else 1


def inverse_dynamics(
    arm: Arm, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, threads: int | None = None
) -> Array:
    """Joint torques tau = M(q) qdd + h(q, qd) (N, 3) [N m or N] for samples (N, 3), by RNEA.

    The third column is the torque the passive joint would need: zero along a feasible motion.
    ``threads`` defaults to two for long trajectories (the result does not depend on it).
    """
    positions = sample_rows("q", q, 3)
    velocity = sample_rows("qd", qd, 3, len(positions))
    acceleration = sample_rows("qdd", qdd, 3, len(positions))
    config = arm_of(arm).configuration(positions)
    threads = default_threads(config.shape[0]) if threads is None else threads
    tau = pin.rneaInParallel(
        threads,
        arm.model_pool(threads),
        np.asfortranarray(config.T),
        np.asfortranarray(velocity.T),
        np.asfortranarray(acceleration.T),
    )
    return np.asarray(tau).reshape(arm.model.nv, -1).T.copy()


def forward_dynamics(arm: Arm, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Array:
    """Joint accelerations (3,) [rad/s^2 or m/s^2] for one state (q, qd) (3,) and the joint
    torques ``tau`` (3,) [N m or N] (the passive one 0 for the real arm), by ABA."""
    config = arm_of(arm).configuration(vector("q", q, 3))
    velocity = vector("qd", qd, 3)
    torque = vector("tau", tau, 3, TORQUES)
    return np.asarray(pin.aba(arm.model, arm.model.createData(), config, velocity, torque)).copy()


class LinearModel(NamedTuple):
    """The joint dynamics linearized in the state x = (q, qd) and the actuated torques
    u = (tau1, tau2) at each of N samples, ``A`` (N, 6, 6) and ``B`` (N, 6, 2): in continuous time
    d(dx)/dt = A dx + B du, or over one sampling period dx_k+1 = A dx_k + B du_k."""

    A: Array
    B: Array


def linearized_dynamics(arm: Arm, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> LinearModel:
    """A and B of the joint dynamics at N samples (N, 3) of (q, qd, tau) (docs/derivations.md, D10).

    One ``computeABADerivatives`` per sample: A = [[0, I], [dqdd/dq, dqdd/dqd]] and
    B = [[0], [M^-1[:, :2]]], the passive joint taking no torque (D2). M^-1 is symmetrized from
    its upper triangle, the part Pinocchio is sure to fill.
    """
    positions = sample_rows("q", q, 3)
    velocity = sample_rows("qd", qd, 3, len(positions))
    torque = sample_rows("tau", tau, 3, len(positions), TORQUES)
    config = arm_of(arm).configuration(positions)
    model, data = arm.model, arm.model.createData()
    n = config.shape[0]
    A = np.zeros((n, 6, 6))
    A[:, :3, 3:] = np.eye(3)
    minv = np.empty((n, 3, 3))
    for k in range(n):
        dq, dv, minv[k] = pin.computeABADerivatives(model, data, config[k], velocity[k], torque[k])
        A[k, 3:, :3] = dq
        A[k, 3:, 3:] = dv
    upper = np.triu_indices(3, 1)
    minv[:, upper[1], upper[0]] = minv[:, upper[0], upper[1]]
    B = np.zeros((n, 6, 2))
    B[:, 3:, :] = minv[:, :, :2]
    return LinearModel(A, B)
