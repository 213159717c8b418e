"""The limit: the 3R arm's closed-form inverse dynamics, compiled with numba.

A reference point for the benchmarks only (the toolkit's dynamics always come from Pinocchio).
In absolute link angles phi = S q (S lower-triangular ones), the planar chain's kinetic energy has
the inertia D_ii = a_i, D_ij = b_ij cos(phi_i - phi_j), and D phi_dd + c = S^-T tau with
c_i = sum_j b_ij sin(phi_i - phi_j) phi_dot_j^2.
"""

from __future__ import annotations

import numba
import numpy as np
import pinocchio as pin

from passive_arm.model import Arm


def parameters(arm: Arm) -> np.ndarray:
    """(a1, a2, a3, b12, b13, b23) of the planar 3R arm, read from its Pinocchio model."""
    model = arm.model
    if arm.kind != "RRR":
        raise ValueError("the closed form is written for a planar RRR arm")
    ids = [model.getJointId(name) for name in arm.joint_names]
    m = [model.inertias[j].mass for j in ids]
    c = [model.inertias[j].lever[0] for j in ids]
    inertia = [model.inertias[j].inertia[2, 2] for j in ids]
    lengths = [model.jointPlacements[j].translation[0] for j in ids[1:]]
    l1, l2 = lengths
    a1 = inertia[0] + m[0] * c[0] ** 2 + (m[1] + m[2]) * l1**2
    a2 = inertia[1] + m[1] * c[1] ** 2 + m[2] * l2**2
    a3 = inertia[2] + m[2] * c[2] ** 2
    b12 = m[1] * l1 * c[1] + m[2] * l1 * l2
    b13 = m[2] * l1 * c[2]
    b23 = m[2] * l2 * c[2]
    if not np.allclose(pin.neutral(model)[:2], 0.0):
        raise ValueError("expected the zero configuration to stretch the arm along x")
    return np.array([a1, a2, a3, b12, b13, b23])


@numba.njit(cache=False, fastmath=False)
def inverse_dynamics(p: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Joint torques (N, 3) of the planar 3R arm for samples (N, 3)."""
    a1, a2, a3, b12, b13, b23 = p[0], p[1], p[2], p[3], p[4], p[5]
    n = q.shape[0]
    tau = np.empty((n, 3))
    for k in range(n):
        f1 = q[k, 0]
        f2 = f1 + q[k, 1]
        f3 = f2 + q[k, 2]
        w1 = qd[k, 0]
        w2 = w1 + qd[k, 1]
        w3 = w2 + qd[k, 2]
        e1 = qdd[k, 0]
        e2 = e1 + qdd[k, 1]
        e3 = e2 + qdd[k, 2]
        c12, s12 = np.cos(f1 - f2), np.sin(f1 - f2)
        c13, s13 = np.cos(f1 - f3), np.sin(f1 - f3)
        c23, s23 = np.cos(f2 - f3), np.sin(f2 - f3)
        g1 = a1 * e1 + b12 * c12 * e2 + b13 * c13 * e3 + b12 * s12 * w2 * w2 + b13 * s13 * w3 * w3
        g2 = b12 * c12 * e1 + a2 * e2 + b23 * c23 * e3 - b12 * s12 * w1 * w1 + b23 * s23 * w3 * w3
        g3 = b13 * c13 * e1 + b23 * c23 * e2 + a3 * e3 - b13 * s13 * w1 * w1 - b23 * s23 * w2 * w2
        tau[k, 0] = g1 + g2 + g3
        tau[k, 1] = g2 + g3
        tau[k, 2] = g3
    return tau
