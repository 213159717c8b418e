"""The flat tracking law of Section 5, written once for one run (floats) and a batch (arrays).

From the measured link state (x, y, theta, rates), the compensator state (xi, eta) and the
reference CP derivatives 0..4, :func:`flat_law` computes the CP derivatives 0..3 (eqs. (4), (5),
(8), (11)), the auxiliary input v of eq. (14) (docs/errata.md, E6), and the exact inversion of
y^(4) = v (eq. (12), docs/derivations.md D7): the compensator inputs alpha1, alpha2 and the base
acceleration a = R(theta) (xi, alpha2) + g that the partial linearization then turns into torques.

With a known friction torque on the passive joint the CP also accelerates across the link by
delta [m/s^2] (docs/derivations.md, D11); ``delta`` = (delta, delta') enters the same formulas,
and delta = 0 gives the paper's law exactly. The law uses the measured cos and sin of theta
directly (no atan2 of the CP acceleration), so it costs a few dozen multiplications.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

from passive_arm.controllers.gains import Gains
from passive_arm.flat import Real


class LinkMeasurement(NamedTuple):
    """The passive link's measured state in the plane, floats or arrays: base position (x, y)
    [m], (c, s) the cosine and sine of theta, base velocity (xd, yd) [m/s], thetad [rad/s]."""

    x: Any
    y: Any
    c: Any
    s: Any
    xd: Any
    yd: Any
    thetad: Any


class FlatLaw(NamedTuple):
    """One evaluation of the law: the base acceleration (ax, ay) [m/s^2] to command, the
    compensator inputs alpha1 [m/s^4] and alpha2 [m/s^2], and the CP position error
    (desired - measured) (ex, ey) [m]."""

    ax: Any
    ay: Any
    alpha1: Any
    alpha2: Any
    ex: Any
    ey: Any


def flat_law(
    gains: Gains,
    desired: Sequence[Sequence[float]],
    link: LinkMeasurement,
    xi: Real,
    eta: Real,
    gamma: Real,
    K: float,
    gravity: tuple[float, float],
    delta: tuple[Real, Real] | tuple[float, float] = (0.0, 0.0),
) -> FlatLaw:
    """Eq. (14) on the measured CP derivatives, then its exact inversion (D7; D11 with delta).

    ``desired`` are the reference's x and y derivatives 0..4 (two rows of five), ``gamma`` =
    :func:`passive_arm.flat.gamma` of (xi, thetad), already checked by the guard to be clear of
    zero; ``delta`` the passive friction's (delta [m/s^2], delta' [m/s^3]).
    """
    x, y, c, s, xd, yd, thetad = link
    d0, d1 = delta
    gx, gy = gravity
    along, across = eta - 3.0 * thetad * d0, gamma * thetad + d1
    y0x, y0y = x + K * c, y + K * s
    flags_x = (y0x, xd - K * thetad * s, gamma * c - d0 * s + gx, along * c - across * s)
    flags_y = (y0y, yd + K * thetad * c, gamma * s + d0 * c + gy, along * s + across * c)
    vx, vy = gains.law(desired[0], flags_x), gains.law(desired[1], flags_y)
    ve, vn = c * vx + s * vy, c * vy - s * vx
    alpha2 = K * (2.0 * eta * thetad - 5.0 * thetad * thetad * d0 - vn) / gamma + d0
    thetadd = (d0 - alpha2) / K
    alpha1 = ve + gamma * thetad * thetad + 3.0 * thetadd * d0 + 4.0 * thetad * d1
    return FlatLaw(
        xi * c - alpha2 * s + gx,
        xi * s + alpha2 * c + gy,
        alpha1,
        alpha2,
        desired[0][0] - y0x,
        desired[1][0] - y0y,
    )
