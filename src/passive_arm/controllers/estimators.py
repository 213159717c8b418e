"""Online estimators for the robust controller: what the plant is, from its measured joints.

Three small recursive estimators, each fed once per control period of ``h`` [s] with plain floats:

* :class:`BaseObserver`, a disturbance observer on the acceleration of the link-3 base;
* :class:`PassiveLinkEstimator`, K and the passive joint's viscous friction from the integral
  form of the passive-link equation (docs/derivations.md, D1 with the friction term of D9,
  integrated in D11);
* :class:`MassScaleEstimator`, a uniform mass scale from the energy balance of the whole arm
  (docs/derivations.md, D8: scaling every inertia by s scales the energy by s).

None of them differentiates a measurement: each regresses integrals over windows of
``window`` samples, so velocity noise enters only through differences of measured values. The
robust controller's default window is 0.1 s. Measured on 10 random plants with sensor noise
(1e-5 rad, 1e-4 rad/s): with 20 ms windows the friction estimate stayed unusable for about 2 s
and the peak torques reached 140-470 N m in the link's first spin; with 0.1 s they stay below
86 N m; with 0.2 s the estimates came after that spin (rescues, 90-230 N m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MIN_ROWS = 10.0
"""Rows (forgotten) before the passive-link estimator reports anything but its prior."""


@dataclass(frozen=True)
class Estimates:
    """What the estimators believe of the plant: ``K`` [m], the passive joint's viscous friction
    ``friction`` [N m s/rad] in the plant's units and the uniform ``mass_scale`` [-]."""

    K: float
    friction: float
    mass_scale: float


class BaseObserver:
    """Second-order observer of the disturbance d = a_true - a_commanded on the base acceleration.

    Under model error the partial linearization (D2) no longer gives the commanded base
    acceleration; d acts as an input disturbance. From the measured base velocity v it runs
    v_hat' = a_cmd + d_hat + l1 (v - v_hat), d_hat' = l2 (v - v_hat) with both poles at
    -``bandwidth`` [rad/s]; the controller then commands a_wanted - d_hat.
    """

    def __init__(self, bandwidth: float, h: float) -> None:
        self.l1, self.l2, self.h = 2.0 * bandwidth, bandwidth * bandwidth, h
        self.v: list[float] | None = None
        self.d = [0.0, 0.0]

    def correct(self, xd: float, yd: float) -> tuple[float, float]:
        """Correction with the measured base velocity [m/s]; the disturbance estimate [m/s^2]."""
        if self.v is None:
            self.v = [xd, yd]
        ex, ey = xd - self.v[0], yd - self.v[1]
        h = self.h
        self.d[0] += self.l2 * h * ex
        self.d[1] += self.l2 * h * ey
        self.v[0] += self.l1 * h * ex
        self.v[1] += self.l1 * h * ey
        return self.d[0], self.d[1]

    def predict(self, ax: float, ay: float) -> None:
        """Prediction to the next sample under the commanded base acceleration (ax, ay)."""
        if self.v is not None:
            self.v[0] += self.h * (ax + self.d[0])
            self.v[1] += self.h * (ay + self.d[1])


class PassiveLinkEstimator:
    """K [m] and the friction b/s [N m s/rad, model units] by least squares on the passive link.

    D1 with D9's friction reads K thetadd + omega3 beta qd3 = -n.a (beta = b / (m3 d3), g = 0;
    with gravity a - g). Since d(v.n)/dt = a.n - thetad v.e, over a window [t0, t1]

        K (thetad1 - thetad0) + omega3 beta (q3_1 - q3_0) = -(v_n1 - v_n0) - int thetad v_e dt,

    all terms measured joint kinematics, nothing differentiated. One row per window, normal
    equations forgotten by ``forgetting`` per row, a weak prior on the nominal K and no friction;
    standard errors from the residuals, so that the controller uses an estimate only once it is
    significant. Measured on the paper's plan: K of the K x1.05 and x0.95 plants to 1e-4
    relative, b = 0.01 to 1 %.
    """

    def __init__(
        self, K: float, m3d3: float, omega3: float, gravity: tuple[float, float],
        h: float, window: int, forgetting: float, prior: float = 1e-6,
    ) -> None:  # fmt: skip
        self.K0, self.m3d3, self.omega3, self.g = K, m3d3, omega3, gravity
        self.h, self.window, self.lam = h, window, forgetting
        self.n11, self.n12, self.n22 = prior, 0.0, prior
        self.z1, self.z2 = prior * K, 0.0
        self.yy, self.rows = prior * K * K, 0.0
        self.integral, self.k = 0.0, 0
        self.snapshot: tuple[float, float, float, float] | None = None

    def add(self, thetad: float, q3: float, xd: float, yd: float, c: float, s: float) -> None:
        """One sample: the link rate [rad/s], passive joint [rad], base velocity [m/s], cos and
        sin of theta; one regression row every ``window`` samples."""
        ve, vn = xd * c + yd * s, -xd * s + yd * c
        gn = -self.g[0] * s + self.g[1] * c  # n.g: the gravity share of n.a
        self.integral += self.h * (thetad * ve - gn)
        if self.k % self.window == 0:
            if self.snapshot is not None:
                thetad0, q30, vn0, integral0 = self.snapshot
                p1 = thetad - thetad0
                p2 = self.omega3 * (q3 - q30) / self.m3d3
                y = -(vn - vn0) - (self.integral - integral0)
                lam = self.lam
                self.n11 = lam * self.n11 + p1 * p1
                self.n12 = lam * self.n12 + p1 * p2
                self.n22 = lam * self.n22 + p2 * p2
                self.z1 = lam * self.z1 + p1 * y
                self.z2 = lam * self.z2 + p2 * y
                self.yy = lam * self.yy + y * y
                self.rows = lam * self.rows + 1.0
            self.snapshot = (thetad, q3, vn, self.integral)
        self.k += 1

    def solve(self) -> tuple[float, float, float, float]:
        """(K [m], b [N m s/rad] in the model's units: the plant's b over its mass scale) and
        their standard errors from the rows' residuals; the prior with infinite errors while
        the rows do not determine them."""
        det = self.n11 * self.n22 - self.n12 * self.n12
        if det <= 0.0 or self.rows < MIN_ROWS:
            return self.K0, 0.0, math.inf, math.inf
        K = (self.n22 * self.z1 - self.n12 * self.z2) / det
        b = (self.n11 * self.z2 - self.n12 * self.z1) / det
        residual = max(self.yy - K * self.z1 - b * self.z2, 0.0) / (self.rows - 2.0)
        return K, b, math.sqrt(residual * self.n22 / det), math.sqrt(residual * self.n11 / det)


class MassScaleEstimator:
    """Uniform mass scale s from the energy balance s (dE + b int qd3^2 dt) = int tau.qd_a dt.

    E is the model's kinetic plus potential energy (Pinocchio's, with the model's current K), b
    the friction in model units (so the plant dissipates s b qd3^2), the actuated power uses the
    torques held over each period (trapezoid rule). One row per window, forgotten by
    ``forgetting`` per row; estimates outside [0.5, 2] are ignored. Measured: with it the torques
    times s make the mass x1.1 and x0.9 plants track as the exact one.
    """

    def __init__(self, h: float, window: int, forgetting: float, prior: float = 1e-6) -> None:
        self.h, self.window, self.lam = h, window, forgetting
        self.n, self.z, self.scale = prior, prior, 1.0
        self.work = self.dissipation = 0.0
        self.k = 0
        self.previous: tuple[float, float, float, float, float] | None = None
        self.snapshot: tuple[float, float, float] | None = None

    def add(self, energy: float, qd: list[float], friction: float) -> None:
        """One sample: the model's energy [J], joint rates (3), friction [N m s/rad, model]."""
        q1d, q2d, q3d = qd
        if self.previous is not None:
            p1, p2, p3, tau1, tau2 = self.previous
            h2 = 0.5 * self.h
            self.work += h2 * (tau1 * (p1 + q1d) + tau2 * (p2 + q2d))
            self.dissipation += h2 * (p3 * p3 + q3d * q3d)
        if self.k % self.window == 0:
            if self.snapshot is not None:
                e0, w0, d0 = self.snapshot
                phi = energy - e0 + friction * (self.dissipation - d0)
                self.n = self.lam * self.n + phi * phi
                self.z = self.lam * self.z + phi * (self.work - w0)
                s = self.z / self.n
                if 0.5 < s < 2.0:
                    self.scale = s
            self.snapshot = (energy, self.work, self.dissipation)
        self.k += 1

    def applied(self, qd: list[float], tau1: float, tau2: float) -> None:
        """The torques [N m] commanded at this sample, held until the next one."""
        self.previous = (qd[0], qd[1], qd[2], tau1, tau2)
