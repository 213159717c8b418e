"""Flat outputs of the arm under the dynamic compensator (Section 3 of the paper).

The output is the centre of percussion (CP) of the passive link, eq. (4). With the compensator
states xi (base acceleration along the link [m/s^2]) and eta (its jerk [m/s^3]) the robot state and
the CP derivatives up to the third are equivalent away from the singularity gamma = 0:

* :func:`flat_outputs` is the forward map, eqs. (4), (5), (8), (11);
* :func:`link_from_flat` is the inverse map of Section 3 (with the errata of NOTES.md, points 2
  and 3), which also gives theta_ddot and the base acceleration from the fourth derivative.

All functions are vectorized: leading axes are samples. ``gravity`` is the in-plane gravity vector
[m/s^2]; with gravity the CP obeys ``y_ddot - g = gamma (cos theta, sin theta)`` (NOTES.md, "Beyond
the paper"), so a zero vector gives the paper's horizontal case.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LinkState:
    """State of the passive link in the plane: base position [m], angle [rad] and their rates."""

    x: float
    y: float
    theta: float
    xd: float = 0.0
    yd: float = 0.0
    thetad: float = 0.0

    def as_array(self) -> Array:
        """(x, y, theta, xd, yd, thetad) as an array (6,)."""
        return np.array([self.x, self.y, self.theta, self.xd, self.yd, self.thetad], dtype=float)


@dataclass(frozen=True)
class LinkMotion:
    """Passive-link motion recovered from the flat outputs; every field has the samples' shape.

    ``base_acceleration`` (..., 2) [m/s^2] is R(theta)(xi, alpha2) + g, eq. (6); ``alpha1`` is
    eta_dot [m/s^4] and ``alpha2`` the base acceleration across the link [m/s^2].
    """

    x: Array
    y: Array
    theta: Array
    xd: Array
    yd: Array
    thetad: Array
    thetadd: Array
    xi: Array
    eta: Array
    gamma: Array
    alpha1: Array
    alpha2: Array
    base_acceleration: Array

    @property
    def xid(self) -> Array:
        """Compensator rate xi_dot = eta - 2 thetad alpha2 [m/s^3] (NOTES.md, point 6)."""
        return np.asarray(self.eta - 2.0 * self.thetad * self.alpha2)


def gamma(xi: ArrayLike, thetad: ArrayLike, K: float) -> Array:
    """Singularity index gamma = xi - K thetad^2 [m/s^2], eq. (8)."""
    return np.asarray(np.asarray(xi) - K * np.asarray(thetad) ** 2)


def flat_outputs(
    state: ArrayLike, xi: ArrayLike, eta: ArrayLike, K: float, gravity: ArrayLike = (0.0, 0.0)
) -> Array:
    """CP position and its first three derivatives (..., 4, 2) from the robot and compensator state.

    ``state`` (..., 6) is (x, y, theta, xd, yd, thetad); eqs. (4), (5), (8) and (11).
    """
    s = np.asarray(state, dtype=float)
    theta, thetad = s[..., 2], s[..., 5]
    e = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    n = np.stack([-np.sin(theta), np.cos(theta)], axis=-1)
    g = gamma(xi, thetad, K)[..., None]
    y0 = s[..., 0:2] + K * e
    y1 = s[..., 3:5] + K * thetad[..., None] * n
    y2 = g * e + np.asarray(gravity, dtype=float)
    y3 = np.asarray(eta, dtype=float)[..., None] * e + g * thetad[..., None] * n
    return np.stack([y0, y1, y2, y3], axis=-2)


def gamma_from_flat(ydd: ArrayLike, sign: float, gravity: ArrayLike = (0.0, 0.0)) -> Array:
    """gamma = sign |y_ddot - g| [m/s^2]: checkable before theta is known (Section 3)."""
    w = np.asarray(ydd, dtype=float) - np.asarray(gravity, dtype=float)
    return np.asarray(sign * np.linalg.norm(w, axis=-1))


def link_from_flat(
    flags: ArrayLike, K: float, sign: float, gravity: ArrayLike = (0.0, 0.0)
) -> LinkMotion:
    """Inverse flat map: link and compensator motion from CP derivatives 0..4 (..., 5, 2).

    ``sign`` is the sign of gamma, fixed for a whole plan. theta is returned in (-pi, pi]; make it
    continuous along a motion with :func:`numpy.unwrap` or a reference. Singular where gamma = 0.
    """
    f = np.asarray(flags, dtype=float)
    y, yd, ydd, y3, y4 = (f[..., k, :] for k in range(5))
    g = gamma_from_flat(ydd, sign, gravity)
    w = ydd - np.asarray(gravity, dtype=float)
    theta = np.arctan2(sign * w[..., 1], sign * w[..., 0])
    c, s = np.cos(theta), np.sin(theta)
    e = np.stack([c, s], axis=-1)
    n = np.stack([-s, c], axis=-1)
    thetad = np.sum(n * y3, axis=-1) / g
    eta = np.sum(e * y3, axis=-1)
    xi = g + K * thetad**2
    alpha1 = np.sum(e * y4, axis=-1) + g * thetad**2
    alpha2 = K * (2.0 * eta * thetad - np.sum(n * y4, axis=-1)) / g
    base = y - K * e
    base_velocity = yd - K * thetad[..., None] * n
    base_acceleration = xi[..., None] * e + alpha2[..., None] * n + np.asarray(gravity, dtype=float)
    return LinkMotion(
        x=base[..., 0],
        y=base[..., 1],
        theta=theta,
        xd=base_velocity[..., 0],
        yd=base_velocity[..., 1],
        thetad=thetad,
        thetadd=-alpha2 / K,
        xi=xi,
        eta=eta,
        gamma=g,
        alpha1=alpha1,
        alpha2=alpha2,
        base_acceleration=base_acceleration,
    )


def fourth_derivative(
    state: ArrayLike, xi: ArrayLike, eta: ArrayLike, alpha: ArrayLike, K: float
) -> Array:
    """y^(4) (..., 2) for compensator inputs alpha = (alpha1, alpha2), eq. before (12)."""
    s = np.asarray(state, dtype=float)
    a = np.asarray(alpha, dtype=float)
    theta, thetad = s[..., 2], s[..., 5]
    g = gamma(xi, thetad, K)
    along = a[..., 0] - g * thetad**2
    across = -(g / K) * a[..., 1] + 2.0 * np.asarray(eta) * thetad
    c, sn = np.cos(theta), np.sin(theta)
    return np.stack([c * along - sn * across, sn * along + c * across], axis=-1)
