"""The flat tracking law with a known viscous friction on the passive joint (docs/derivations.md,
D11).

With the friction torque -b qd3 at the joint, docs/derivations.md D9 gives
K thetadd = -n.(a - g) + delta and the CP acceleration y'' - g = gamma e + delta n, where
delta = -omega3 b qd3 / (m3 d3) [m/s^2] (b in the model's units). The CP then accelerates across
the link too, and the law of Section 5 (D7), which assumes delta = 0, sees a model error that
grows where |gamma| is small and the link spins, as near t = 6 s in the paper's example.

With xi = e.(a - g), alpha2 = n.(a - g) and the compensator xi' = eta - 2 thetad alpha2, eta' =
alpha1 (E7) as before, differentiating y'' twice gives

    gamma' = eta - 2 thetad delta,
    y'''   = (eta - 3 thetad delta) e + (gamma thetad + delta') n,
    e.y4   = alpha1 - gamma thetad^2 - 3 thetadd delta - 4 thetad delta',
    n.y4   = 2 eta thetad - 5 thetad^2 delta + gamma (delta - alpha2) / K + delta'',

so that y4 = v is solved by alpha2 = K (2 eta thetad - 5 thetad^2 delta + delta'' - n.v) / gamma
+ delta, thetadd = (delta - alpha2) / K, then alpha1. For delta = 0 these are eqs. (8), (11),
(12). The code drops delta'' (the passive joint's jerk) and takes delta' from the joint
acceleration the partial linearization predicted at the previous sample.
"""

from __future__ import annotations

from typing import NamedTuple

from passive_arm.controllers.flat import Gains


class FrictionalLink(NamedTuple):
    """One evaluation: the base acceleration (ax, ay) [m/s^2] to command, the compensator inputs
    alpha1 [m/s^4] and alpha2 [m/s^2], gamma [m/s^2]."""

    ax: float
    ay: float
    alpha1: float
    alpha2: float
    gamma: float


def frictional_feedback(
    gains: Gains,
    desired: list[list[float]],
    link: tuple[float, float, float, float, float, float],
    c: float,
    s: float,
    compensator: tuple[float, float],
    K: float,
    delta: tuple[float, float],
    gravity: tuple[float, float],
) -> FrictionalLink:
    """Eq. (14) on the CP derivatives of the frictional model, then its exact inversion.

    ``desired`` are the reference's x and y derivatives 0..4, ``link`` the measured (x, y, theta,
    xd, yd, thetad), (c, s) the cosine and sine of theta, ``compensator`` (xi, eta), ``delta``
    (delta [m/s^2], delta' [m/s^3]) the friction term of D9 and its rate.
    """
    x, y, _, xd, yd, thetad = link
    xi, eta = compensator
    d0, d1 = delta
    gx, gy = gravity
    gamma = xi - K * thetad * thetad
    along, across = eta - 3.0 * thetad * d0, gamma * thetad + d1
    flags_x = (x + K * c, xd - K * thetad * s, gamma * c - d0 * s + gx, along * c - across * s)
    flags_y = (y + K * s, yd + K * thetad * c, gamma * s + d0 * c + gy, along * s + across * c)
    vx, vy = gains.law(desired[0], flags_x), gains.law(desired[1], flags_y)
    ve, vn = c * vx + s * vy, c * vy - s * vx
    alpha2 = K * (2.0 * eta * thetad - 5.0 * thetad * thetad * d0 - vn) / gamma + d0
    thetadd = (d0 - alpha2) / K
    alpha1 = ve + gamma * thetad * thetad + 3.0 * thetadd * d0 + 4.0 * thetad * d1
    ax = xi * c - alpha2 * s + gx
    ay = xi * s + alpha2 * c + gy
    return FrictionalLink(ax, ay, alpha1, alpha2, gamma)
