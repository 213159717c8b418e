"""Online estimators for the robust controller: what the plant is, from its measured joints.

Three small recursive estimators, each fed once per control period of ``h`` [s] with plain floats:

* :class:`BaseObserver`, a disturbance observer on the acceleration of the link-3 base;
* :class:`PassiveLinkEstimator`, K and the passive joint's viscous and dry friction from the
  integral form of the passive-link equation (docs/derivations.md, D1 with the friction terms of
  D9 and D12, integrated in D11 and in D14);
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
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from passive_arm.plants.base import COULOMB_SPEED

Array = NDArray[np.float64]

MIN_ROWS = 10.0
"""Rows (forgotten) before the passive-link estimator reports anything but its prior."""


@dataclass(frozen=True)
class Estimates:
    """What the estimators believe of the plant: ``K`` [m], the passive joint's viscous
    ``damping`` [N m s/rad] and dry ``friction`` [N m] in the plant's units, and the uniform
    ``mass_scale`` [-]."""

    K: float
    damping: float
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


class LinkEstimate(NamedTuple):
    """What the passive-link regression believes: ``K`` [m] and the passive joint's friction
    normalized by the link's m3 d3 [kg m], the form in which the law uses it (D11): the viscous
    rate ``beta`` = b / (m3 d3) [1/s] and the dry friction ``phi`` = f / (m3 d3) [m/s^2], each
    with its standard error (infinite while the rows do not determine it). ``m3d3`` converts them
    back to the model's units (:attr:`damping`, :attr:`friction`)."""

    K: float
    beta: float
    phi: float
    K_error: float
    beta_error: float
    phi_error: float
    m3d3: float

    @property
    def damping(self) -> float:
        """The viscous friction b = beta m3 d3 [N m s/rad], model units."""
        return self.beta * self.m3d3

    @property
    def friction(self) -> float:
        """The dry friction f = phi m3 d3 [N m], model units."""
        return self.phi * self.m3d3


class PassiveLinkEstimator:
    """K [m] and the passive joint's viscous and dry friction by least squares on the passive
    link (docs/derivations.md, D14).

    D1 with D9's friction and D12's dry friction reads K thetadd + omega3 (beta qd3 + phi
    tanh(qd3 / v_s)) = -n.a (beta = b / (m3 d3), phi = f / (m3 d3), g = 0; with gravity a - g).
    Since d(v.n)/dt = a.n - thetad v.e, over a window [t0, t1]

        K (thetad1 - thetad0) + omega3 beta (q3_1 - q3_0) + omega3 phi int tanh(qd3 / v_s) dt
            = -(v_n1 - v_n0) - int thetad v_e dt,

    all terms measured joint kinematics, nothing differentiated. One row per window, normal
    equations forgotten by ``forgetting`` per row, a weak prior on the nominal K and no friction;
    standard errors from the residuals, so that the controller uses an estimate only once it is
    significant. The friction is regressed in the law's units (beta, phi): the prior, the
    residuals and the significance test then weigh the acceleration the friction causes, the
    same on a light link (the UR5's m3 d3 = 0.018 kg m) as on a heavy one (0.5 on ``rrr``).
    ``coulomb=False`` drops the dry-friction column (the viscous-only regression of D11).
    """

    def __init__(
        self, K: float, m3d3: float, omega3: float, gravity: tuple[float, float],
        h: float, window: int, forgetting: float, prior: float = 1e-6, coulomb: bool = True,
    ) -> None:  # fmt: skip
        self.K0, self.m3d3, self.omega3, self.g = K, m3d3, omega3, gravity
        self.h, self.window, self.lam, self.coulomb = h, window, forgetting, coulomb
        size = 3 if coulomb else 2
        self.normal = np.eye(size) * prior
        self.z = np.zeros(size)
        self.z[0] = prior * K
        self.yy, self.rows = prior * K * K, 0.0
        self.integral, self.dry, self.k = 0.0, 0.0, 0
        self.snapshot: tuple[float, float, float, float, float] | None = None

    def add(self, thetad: float, q3: float, xd: float, yd: float, c: float, s: float,
            qd3: float = 0.0) -> None:  # fmt: skip
        """One sample: the link rate [rad/s], passive joint [rad], base velocity [m/s], cos and
        sin of theta, the passive joint's rate [rad/s]; one regression row every ``window``
        samples."""
        ve, vn = xd * c + yd * s, -xd * s + yd * c
        gn = -self.g[0] * s + self.g[1] * c  # n.g: the gravity share of n.a
        self.integral += self.h * (thetad * ve - gn)
        self.dry += self.h * math.tanh(qd3 / COULOMB_SPEED)
        if self.k % self.window == 0:
            if self.snapshot is not None:
                thetad0, q30, vn0, integral0, dry0 = self.snapshot
                p = [thetad - thetad0, self.omega3 * (q3 - q30)]
                if self.coulomb:
                    p.append(self.omega3 * (self.dry - dry0))
                self._row(np.array(p), -(vn - vn0) - (self.integral - integral0))
            self.snapshot = (thetad, q3, vn, self.integral, self.dry)
        self.k += 1

    def _row(self, p: Array, y: float) -> None:
        lam = self.lam
        self.normal = lam * self.normal + np.outer(p, p)
        self.z = lam * self.z + p * y
        self.yy = lam * self.yy + y * y
        self.rows = lam * self.rows + 1.0

    def estimate(self) -> LinkEstimate:
        """The current :class:`LinkEstimate`; the prior (nominal K, no friction) with infinite
        errors while the rows do not determine it."""
        size = len(self.z)
        if self.rows < MIN_ROWS or np.linalg.det(self.normal) <= 0.0:
            return LinkEstimate(self.K0, 0.0, 0.0, math.inf, math.inf, math.inf, self.m3d3)
        inverse = np.linalg.inv(self.normal)
        theta = inverse @ self.z
        residual = max(self.yy - float(theta @ self.z), 0.0) / (self.rows - size)
        errors = np.sqrt(residual * np.diag(inverse)).tolist()
        K, beta, phi = (*theta.tolist(), 0.0)[:3]
        phi_error = errors[2] if self.coulomb else math.inf
        return LinkEstimate(K, beta, phi, errors[0], errors[1], phi_error, self.m3d3)

    def solve(self) -> tuple[float, float, float, float]:
        """(K [m], b [N m s/rad] in the model's units: the plant's b over its mass scale) and
        their standard errors, from :meth:`estimate` (the dry friction, when regressed, is no
        longer absorbed into b)."""
        e = self.estimate()
        return e.K, e.damping, e.K_error, e.beta_error * self.m3d3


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
