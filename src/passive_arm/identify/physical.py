"""From identified base parameters to every body's mass, centre of mass and inertia (D15).

The data fix the r base parameters beta = B pi; the 30 - r other directions of pi change no
torque. They are filled in from the URDF: among all pi with B pi = beta, :func:`complete` takes
those whose centres of mass are closest to the URDF's (each link's first moment m c against m
times the URDF's c), and among those the one closest to the URDF's values (masses, and inertias
about the URDF's centres of mass), each relative to its size. For a revolute chain this makes
the masses follow the first moments, which the data do fix: a link identified heavier keeps its
centre of mass where the URDF says. The result is an affine function of beta, so its covariance
follows.

A rigid body needs a positive mass and a rotational inertia about its centre of mass that is
positive definite and obeys the triangle inequalities. A planar arm's torques see only the
inertia about the plane's normal n; where a body is not physical, :func:`consistent` gives it the
URDF body's shape off the plane (which no torque determines) stretched to the identified moment
about n, and names whatever still is not physical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from passive_arm.identify.base_parameters import BaseParameters
from passive_arm.model import Arm

Array = NDArray[np.float64]

INERTIA = slice(4, 10)
"""Where a body's inertia about its joint frame sits among its 10 parameters."""


@dataclass(frozen=True)
class Completion:
    """All 30 inertial parameters ``parameters`` = ``gain`` @ beta + ``offset`` for the base
    parameters beta (r,): ``gain`` (30, r) carries beta's covariance to them."""

    parameters: Array
    gain: Array
    offset: Array


def symmetric(six: Array) -> Array:
    """The 3 x 3 inertia of Pinocchio's (Ixx, Ixy, Iyy, Ixz, Iyz, Izz)."""
    xx, xy, yy, xz, yz, zz = six
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def six_of(matrix: Array) -> Array:
    """Pinocchio's (Ixx, Ixy, Iyy, Ixz, Iyz, Izz) of a symmetric 3 x 3 inertia."""
    return np.array(
        [matrix[0, 0], matrix[0, 1], matrix[1, 1], matrix[0, 2], matrix[1, 2], matrix[2, 2]]
    )


def shift_rows(centre: Array) -> Array:
    """The linear map (6, 10) from a body's 10 parameters to its inertia about ``centre`` (3,)
    for the mass it has: I_o - m (|c|^2 1 - c c^T), in Pinocchio's six-entry order."""
    rows = np.zeros((6, 10))
    rows[:, INERTIA] = np.eye(6)
    rows[:, 0] = -six_of(centre @ centre * np.eye(3) - np.outer(centre, centre))
    return rows


def _prior_rows(prior: Array) -> tuple[Array, Array, Array]:
    """The prior's rows, each relative to its size: the centres of mass C (9, 30) (C pi = 0 when
    every first moment is its mass times the URDF's centre), then the values V (21, 30) and
    their targets v (V pi = v at the URDF's masses and inertias about its centres of mass)."""
    centres, values, targets = [], [], []
    for body in range(3):
        p = prior[10 * body : 10 * body + 10]
        mass = max(p[0], 1e-6)
        centre = p[1:4] / mass
        inertia = symmetric(p[INERTIA])
        length = max(
            math.sqrt(max(np.trace(inertia), 0.0) / (2.0 * mass)),
            float(np.linalg.norm(centre)),
            1e-2,
        )
        block = np.zeros((10, 30))
        block[:, 10 * body : 10 * body + 10] = np.eye(10)
        first = np.zeros((3, 10))
        first[:, 1:4] = np.eye(3)
        first[:, 0] = -centre
        centres.append(first @ block / (mass * length))
        about_centre = shift_rows(centre)
        values += [about_centre @ block / (mass * length**2), block[0:1] / mass]
        targets += [about_centre @ p / (mass * length**2), np.ones(1)]
    return np.vstack(centres), np.vstack(values), np.concatenate(targets)


def _null_space(matrix: Array) -> Array:
    """An orthonormal basis (n, k) of the null space of ``matrix`` (m, n)."""
    _, singular, vt = np.linalg.svd(matrix)
    rank = int(np.sum(singular > 1e-12 * singular[0])) if singular.size else 0
    return np.asarray(vt[rank:].T)


def complete(base: BaseParameters, beta: Array, prior: Array) -> Completion:
    """The 30 parameters with base parameters ``beta`` nearest to ``prior`` in the sense of the
    module docstring, in turn: pi = B^+ beta + N z with N spanning B's null space; z the least
    squares of the centres' rows, then, within what leaves those as they are, of the values."""
    B = base.combination
    pseudo = np.linalg.pinv(B)
    null = _null_space(B)
    C, V, v = _prior_rows(prior)
    centre_fit = np.linalg.pinv(C @ null)
    rest = null @ _null_space(C @ null)
    value_fit = np.linalg.pinv(V @ rest)
    # z = -centre_fit C pi_p, then w = value_fit (v - V (pi_p + N z)): pi is affine in beta
    after_centres = np.eye(30) - null @ centre_fit @ C
    after_values = np.eye(30) - rest @ value_fit @ V
    gain = after_values @ after_centres @ pseudo
    offset = rest @ value_fit @ v
    return Completion(gain @ beta + offset, gain, offset)


def plane_axes(arm: Arm) -> Array:
    """The plane's x, y and normal in each moving body's joint frame (3 bodies, 3 axes, 3):
    constant, since every body of a planar chain turns about the normal only."""
    model = arm.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    axes = arm.plane.rotation.T
    return np.array([[data.oMi[j].rotation.T @ axis for axis in axes] for j in range(1, 4)])


def consistent(parameters: Array, prior: Array, normals: Array) -> tuple[Array, tuple[str, ...]]:
    """``parameters`` with each body that is not a rigid body's given the out-of-plane inertia
    of the URDF's body (about its centre of mass, shaped to the in-plane moment n^T I n, which is
    kept with the mass and centre of mass), and what still is not physical, one phrase per
    body."""
    out = np.array(parameters, dtype=float)
    problems = []
    for body in range(3):
        p = out[10 * body : 10 * body + 10]
        if not p[0] > 0.0:
            problems.append(f"body {body + 1} has mass {p[0]:.4g} kg")
            continue
        centre = p[1:4] / p[0]
        about_centre = symmetric(shift_rows(centre) @ p)
        if is_rigid_body(about_centre):
            continue
        p0 = prior[10 * body : 10 * body + 10]
        prior_inertia = symmetric(shift_rows(p0[1:4] / p0[0]) @ p0)
        moment = float(normals[body] @ about_centre @ normals[body])
        shaped = _shaped(prior_inertia, moment, normals[body])
        if shaped is None:
            problems.append(
                f"body {body + 1} has an inertia about its centre of mass of {moment:.4g} kg m^2 "
                "about the plane's normal, which no rigid body of the URDF's shape has"
            )
            continue
        offset = p[0] * (centre @ centre * np.eye(3) - np.outer(centre, centre))
        p[INERTIA] = six_of(shaped + offset)
    return out, tuple(problems)


def is_rigid_body(inertia: Array, tolerance: float = 1e-12) -> bool:
    """Whether a rotational inertia about a centre of mass (3, 3) is one a rigid body has:
    principal moments positive and obeying the triangle inequalities."""
    moments = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    slack = tolerance * max(1.0, float(np.abs(moments).max()))
    return bool(moments[0] > 0.0 and moments[2] <= moments[0] + moments[1] + slack)


def _shaped(prior: Array, moment: float, normal: Array) -> Array | None:
    """The inertia of the URDF's body ``prior`` (about its centre of mass) with its mass spread
    in the plane scaled so that the moment about ``normal`` is ``moment``: with the second
    moment of mass S = tr(I)/2 - I, S' = D S D for D = k (1 - n n^T) + n n^T, k^2 the ratio of
    the moments; a congruence, so S' is positive semi-definite whenever S is. None when
    ``moment`` is not positive or the prior is no rigid body."""
    n = normal / np.linalg.norm(normal)
    second = 0.5 * np.trace(prior) * np.eye(3) - prior
    if moment <= 0.0 or not is_rigid_body(prior):
        return None
    spread = float(n @ prior @ n)
    k = math.sqrt(moment / spread)
    D = k * (np.eye(3) - np.outer(n, n)) + np.outer(n, n)
    shaped = D @ second @ D
    inertia = np.trace(shaped) * np.eye(3) - shaped
    return inertia if is_rigid_body(inertia) else None
