"""Flat outputs of the arm under the dynamic compensator (Section 3 of the paper).

The output is the centre of percussion (CP) of the passive link, eq. (4). With the compensator
states xi (base acceleration along the link [m/s^2]) and eta (its jerk [m/s^3]) the robot state and
the CP derivatives up to the third are equivalent away from the singularity gamma = 0:

* :func:`flat_outputs` is the forward map, eqs. (4), (5), (8), (11);
* :func:`link_from_flat` is the inverse map of Section 3 (with the errata of docs/errata.md, E2
  to E4), which also gives theta_ddot and the base acceleration from the fourth derivative.

All functions are vectorized: leading axes are samples. The formulas themselves are written once,
component by component (:func:`cp_derivatives`, :func:`link_components`), so that the controller
can run them on plain floats at every control step. ``gravity`` is the in-plane gravity vector
[m/s^2]; with gravity the CP obeys ``y_ddot - g = gamma (cos theta, sin theta)``
(docs/derivations.md, D5), so a zero vector gives the paper's horizontal case.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]
Real = TypeVar("Real", float, Array)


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
        """Compensator rate xi_dot [m/s^3] (:func:`xi_rate`)."""
        return np.asarray(xi_rate(self.eta, self.thetad, self.alpha2))


def gamma(xi: Real, thetad: Real, K: float) -> Real:
    """Singularity index gamma = xi - K thetad^2 [m/s^2], eq. (8): the CP acceleration along
    the link (less gravity's share); floats or arrays."""
    return xi - K * thetad * thetad


def xi_rate(eta: Real, thetad: Real, alpha2: Real) -> Real:
    """The compensator's xi_dot = eta - 2 thetad alpha2 [m/s^3] (docs/errata.md, E7); floats or
    arrays."""
    return eta - 2.0 * thetad * alpha2


def cp_derivatives(
    x: Real, y: Real, c: Real, s: Real, xd: Real, yd: Real, thetad: Real,
    xi: Real, eta: Real, K: float, gx: float = 0.0, gy: float = 0.0,
) -> tuple[Real, ...]:  # fmt: skip
    """Eqs. (4), (5), (8), (11) component by component, for floats or arrays alike.

    (c, s) = (cos theta, sin theta); returns the x and y components of y, y_dot, y_ddot, y^(3).
    """
    g = gamma(xi, thetad, K)
    return (
        x + K * c, y + K * s,
        xd - K * thetad * s, yd + K * thetad * c,
        g * c + gx, g * s + gy,
        eta * c - g * thetad * s, eta * s + g * thetad * c,
    )  # fmt: skip


def flat_outputs(
    state: ArrayLike, xi: ArrayLike, eta: ArrayLike, K: float, gravity: ArrayLike = (0.0, 0.0)
) -> Array:
    """CP position and its first three derivatives (..., 4, 2) from the robot and compensator state.

    ``state`` (..., 6) is (x, y, theta, xd, yd, thetad); eqs. (4), (5), (8) and (11).
    """
    x, y, theta, xd, yd, thetad = np.moveaxis(np.asarray(state, dtype=float), -1, 0)
    gx, gy = np.asarray(gravity, dtype=float)
    values = cp_derivatives(
        x, y, np.cos(theta), np.sin(theta), xd, yd, thetad,
        np.asarray(xi, dtype=float), np.asarray(eta, dtype=float), K, float(gx), float(gy),
    )  # fmt: skip
    flags = np.stack(np.broadcast_arrays(*values), axis=-1)
    return flags.reshape(*flags.shape[:-1], 4, 2)


class Trig(NamedTuple):
    """The trigonometric functions the component formulas use: numpy's or the math module's."""

    cos: Callable[[Any], Any]
    sin: Callable[[Any], Any]
    atan2: Callable[[Any, Any], Any]
    hypot: Callable[[Any, Any], Any]


NUMPY_TRIG = Trig(np.cos, np.sin, np.arctan2, np.hypot)
MATH_TRIG = Trig(math.cos, math.sin, math.atan2, math.hypot)


class LinkComponents(NamedTuple):
    """The inverse flat map's result component by component (floats for one arm, arrays for
    many): the link state, the compensator state, gamma [m/s^2], the compensator inputs alpha1
    [m/s^4] and alpha2 [m/s^2] of eq. (12), and the base acceleration (ax, ay) [m/s^2], eq. (6)."""

    x: Any
    y: Any
    theta: Any
    xd: Any
    yd: Any
    thetad: Any
    xi: Any
    eta: Any
    gamma: Any
    alpha1: Any
    alpha2: Any
    ax: Any
    ay: Any


def link_components(
    flags: Sequence[Real], K: float, sign: float, gx: float, gy: float, trig: Trig = NUMPY_TRIG
) -> LinkComponents:
    """The inverse flat map component by component, for floats (``MATH_TRIG``) or arrays.

    ``flags`` are the x and y components of CP derivatives 0..4 (10 values), with the errata of
    docs/errata.md, E2 to E4 (docs/derivations.md, D4).
    """
    y0x, y0y, y1x, y1y, y2x, y2y, y3x, y3y, y4x, y4y = flags
    wx, wy = y2x - gx, y2y - gy
    g = sign * trig.hypot(wx, wy)
    theta = trig.atan2(sign * wy, sign * wx)
    c, s = trig.cos(theta), trig.sin(theta)
    thetad = (c * y3y - s * y3x) / g
    eta = c * y3x + s * y3y
    xi = g + K * thetad * thetad  # gamma's definition solved for xi
    alpha1 = c * y4x + s * y4y + g * thetad * thetad
    alpha2 = K * (2.0 * eta * thetad - (c * y4y - s * y4x)) / g
    return LinkComponents(
        y0x - K * c, y0y - K * s, theta, y1x + K * thetad * s, y1y - K * thetad * c, thetad,
        xi, eta, g, alpha1, alpha2, xi * c - alpha2 * s + gx, xi * s + alpha2 * c + gy,
    )  # fmt: skip


def link_from_flat(
    flags: ArrayLike, K: float, sign: float, gravity: ArrayLike = (0.0, 0.0)
) -> LinkMotion:
    """Inverse flat map: link and compensator motion from CP derivatives 0..4 (..., 5, 2).

    ``sign`` is the sign of gamma, fixed for a whole plan. theta is returned in (-pi, pi]; make it
    continuous along a motion with :func:`numpy.unwrap` or a reference. Singular where gamma = 0.
    """
    f = np.asarray(flags, dtype=float)
    gx, gy = np.asarray(gravity, dtype=float)
    columns = [f[..., k, i] for k in range(5) for i in range(2)]
    c = link_components(columns, K, sign, float(gx), float(gy))
    return LinkMotion(
        x=c.x,
        y=c.y,
        theta=c.theta,
        xd=c.xd,
        yd=c.yd,
        thetad=c.thetad,
        thetadd=-c.alpha2 / K,
        xi=c.xi,
        eta=c.eta,
        gamma=c.gamma,
        alpha1=c.alpha1,
        alpha2=c.alpha2,
        base_acceleration=np.stack([c.ax, c.ay], axis=-1),
    )


def fourth_derivative(
    state: ArrayLike, xi: ArrayLike, eta: ArrayLike, alpha: ArrayLike, K: float
) -> Array:
    """y^(4) (..., 2) for compensator inputs alpha = (alpha1, alpha2), eq. before (12)."""
    s = np.asarray(state, dtype=float)
    a = np.asarray(alpha, dtype=float)
    theta, thetad = s[..., 2], s[..., 5]
    g = gamma(np.asarray(xi, dtype=float), thetad, K)
    along = a[..., 0] - g * thetad**2
    across = -(g / K) * a[..., 1] + 2.0 * np.asarray(eta) * thetad
    c, sn = np.cos(theta), np.sin(theta)
    return np.stack([c * along - sn * across, sn * along + c * across], axis=-1)
