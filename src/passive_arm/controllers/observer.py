"""Joint velocities from measured positions: a model-based observer with a disturbance state.

An encoder gives positions only, quantized to 2 pi / counts [rad]; a backward difference of them
is noise (one count per millisecond is 0.048 rad/s at 2^17 counts). The observer here predicts
the joints over each period with the controller's model, the torques that reached the motors and
an estimated acceleration disturbance, and corrects the prediction with the measured positions
(docs/derivations.md, D13):

* :class:`ModelStep`: one RK4 step of the period of the model's joint dynamics (Pinocchio's ABA
  with the URDF's friction, :class:`~passive_arm.plants.PinocchioPlant`) under held torques,
  the same integrator as the simulated plant's, so that on the exact model the prediction is
  the plant's next state;
* :func:`observer_gains`: the correction gains that put the error poles of every joint's
  (position, velocity, disturbance) triple at exp(-bandwidth * period);
* :func:`fusion_gains`: for measured positions *and* velocities (``velocity_noise`` given), the
  steady-state Kalman gains of the same triple integrator with both measured, each weighed by
  its noise, the disturbance's process noise set so that with positions alone the filter has
  the observer's bandwidth (D13);
* :class:`JointObserver`: the observer itself, 4 ABA calls per period.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from passive_arm.exceptions import InvalidControllerSettingError
from passive_arm.integrators import rk4_step
from passive_arm.model import Arm
from passive_arm.plants import PinocchioPlant
from passive_arm.plants.base import friction_law
from passive_arm.plants.errors import NO_ERRORS

DEFAULT_BANDWIDTH = 60.0
"""The observer's error poles [rad/s], measured on the paper's case with 2^17-count encoders
(docs/derivations.md, the observer entry's tables): at 30 rad/s the disturbance state lags a
25 % mass error (5e-3 rad/s RMS velocity error, the robust controller diverges), at 200 rad/s
the quantization alone gives 1.6e-3 rad/s RMS (the robust controller ended 2.2 cm off at
250 rad/s on the exact model); at 60 the flat and robust controllers end within 1 mm on the
issue's encoder and latency rows."""

Joints = list[float]
Accelerations = Callable[[Sequence[float], Sequence[float], Sequence[float]], Joints]


class ModelStep:
    """(q, qd) after one period [s] of the model's joint dynamics under held actuated torques and
    an acceleration disturbance (3) [rad/s^2 or m/s^2] added to each joint: one RK4 step, whose
    stages call Pinocchio's ABA of ``arm`` with its URDF friction.

    :meth:`use` changes the model to an estimated one (another arm, such as the nominal one with
    an estimated K, and a uniform mass scale s): by D8 the scaled model's accelerations are
    ABA(q, qd, (tau + tau_f) / s) of the unscaled one, so no model is rebuilt for s.
    """

    def __init__(self, arm: Arm, period: float) -> None:
        self.period = float(period)
        self.arm, self.mass_scale = arm, 1.0
        self._accelerations: Accelerations = PinocchioPlant(arm).accelerations

    def use(self, arm: Arm, mass_scale: float = 1.0) -> None:
        """Integrate ``arm`` with its masses times ``mass_scale`` from the next step on."""
        if arm is self.arm and mass_scale == self.mass_scale:
            return
        if not (math.isfinite(mass_scale) and mass_scale > 0.0):
            raise InvalidControllerSettingError(
                "sensing", "mass_scale", mass_scale, "a positive number (the estimated mass scale)"
            )
        self.arm, self.mass_scale = arm, float(mass_scale)
        if mass_scale == 1.0:
            self._accelerations = PinocchioPlant(arm).accelerations
        else:
            self._accelerations = _scaled(arm, float(mass_scale))

    def __call__(self, x: Joints, tau: Joints, disturbance: Joints | None = None) -> Joints:
        """The state x = (q, qd) (6) one period later under torques ``tau`` (2)."""
        return rk4_step(self._rates(tau, disturbance), 0.0, x, self.period)

    def _rates(self, tau: Joints, disturbance: Joints | None) -> Callable[[float, Joints], Joints]:
        accelerations = self._accelerations
        if disturbance is None:

            def rates(t: float, s: Joints) -> Joints:
                q1, q2, q3, v1, v2, v3 = s
                return [v1, v2, v3, *accelerations([q1, q2, q3], [v1, v2, v3], tau)]

            return rates
        d1, d2, d3 = disturbance

        def disturbed(t: float, s: Joints) -> Joints:
            q1, q2, q3, v1, v2, v3 = s
            a1, a2, a3 = accelerations([q1, q2, q3], [v1, v2, v3], tau)
            return [v1, v2, v3, a1 + d1, a2 + d2, a3 + d3]

        return disturbed


def _scaled(arm: Arm, mass_scale: float) -> Accelerations:
    """Accelerations of ``arm`` with every inertia times ``mass_scale`` (D8), as floats."""
    model, data = arm.model, arm.model.createData()
    law = friction_law(arm, NO_ERRORS, True)
    inverse = 1.0 / mass_scale
    applied = np.zeros(3)

    def accelerations(q: Sequence[float], qd: Sequence[float], tau: Sequence[float]) -> Joints:
        f1, f2, f3 = (0.0, 0.0, 0.0) if law is None else law.torques_at(qd)
        applied[0], applied[1], applied[2] = (
            (tau[0] + f1) * inverse, (tau[1] + f2) * inverse, f3 * inverse,
        )  # fmt: skip
        config = arm.configuration_of(q[0], q[1], q[2])
        qdd: Joints = pin.aba(model, data, config, np.array(qd), applied).tolist()
        return qdd

    return accelerations


class ObserverGains(NamedTuple):
    """Correction of one joint's (position [rad], velocity [rad/s], disturbance [rad/s^2]) by a
    position innovation r [rad]: (position r, velocity r, disturbance r)."""

    position: float
    velocity: float
    disturbance: float


def observer_gains(bandwidth: float, period: float) -> ObserverGains:
    """Gains that place the three error poles of a joint, e+ = (I - L c) A e, at
    z = exp(-bandwidth * period): A the triple integrator of the period h (position, velocity,
    constant acceleration disturbance), c = (1, 0, 0) the position measured. The characteristic
    polynomial is affine in L, so three evaluations and one 3 x 3 solve give L."""
    if not (isinstance(bandwidth, (int, float)) and math.isfinite(bandwidth) and bandwidth > 0):
        raise InvalidControllerSettingError(
            "sensing", "bandwidth", bandwidth, "a positive number [rad/s]"
        )
    h = float(period)
    A = _triple(h)
    c = np.array([1.0, 0.0, 0.0])

    def coefficients(L: np.ndarray) -> np.ndarray:
        return np.poly((np.eye(3) - np.outer(L, c)) @ A)[1:]

    base = coefficients(np.zeros(3))
    J = np.column_stack([coefficients(e) - base for e in np.eye(3)])
    z = math.exp(-float(bandwidth) * h)
    wanted = np.poly([z, z, z])[1:]
    L = np.linalg.solve(J, wanted - base)
    return ObserverGains(float(L[0]), float(L[1]), float(L[2]))


POSITION_NOISE = 2.0 * math.pi / 2**17 / math.sqrt(12.0)
"""The measured positions' noise [rad] assumed by :func:`fusion_gains`: the quantization of a
2^17-count encoder (a uniform error of one count, its standard deviation)."""


class FusionGains(NamedTuple):
    """Correction of one joint's (position, velocity, disturbance) by its position innovation
    (``position``, an :class:`ObserverGains`) and its velocity innovation r [rad/s]
    (``velocity``: position r, velocity r, disturbance r)."""

    position: ObserverGains
    velocity: ObserverGains


def fusion_gains(
    bandwidth: float, period: float, velocity_noise: float, position_noise: float = POSITION_NOISE
) -> FusionGains:
    """The steady-state Kalman gains of a joint's triple integrator (as :func:`observer_gains`)
    with position and velocity measured, noise ``position_noise`` [rad] and ``velocity_noise``
    [rad/s] (standard deviations), and a random-walk disturbance whose variance per period is
    set (by bisection) so that the position-only filter's slowest error pole is
    exp(-bandwidth * period). A velocity far noisier than position_noise * bandwidth then barely
    moves the estimate; a far better one dominates it."""
    h = float(period)
    variance = _relative_disturbance(float(bandwidth), h) * position_noise**2
    C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    L, _ = _kalman(_triple(h), C, [position_noise**2, velocity_noise**2], variance)
    return FusionGains(ObserverGains(*L[:, 0].tolist()), ObserverGains(*L[:, 1].tolist()))


def _triple(h: float) -> np.ndarray:
    """The triple integrator (position, velocity, constant disturbance) over one period h."""
    return np.array([[1.0, h, 0.5 * h * h], [0.0, 1.0, h], [0.0, 0.0, 1.0]])


@functools.lru_cache(maxsize=32)
def _relative_disturbance(bandwidth: float, h: float) -> float:
    """The disturbance's variance per period, over the position's, that puts the position-only
    filter's slowest error pole at exp(-bandwidth h): by bisection (40 Riccati solutions, some
    70 ms), once per bandwidth and period (it does not depend on the velocities' noise)."""
    A, target = _triple(h), math.exp(-bandwidth * h)
    low, high = -10.0, 16.0  # its log10
    for _ in range(40):
        middle = 0.5 * (low + high)
        _, radius = _kalman(A, np.array([[1.0, 0.0, 0.0]]), [1.0], 10.0**middle)
        low, high = (middle, high) if radius > target else (low, middle)
    return float(10.0 ** (0.5 * (low + high)))


def _kalman(
    A: np.ndarray, C: np.ndarray, noise: Sequence[float], disturbance: float
) -> tuple[np.ndarray, float]:
    """The steady-state gain (3, m) of the filter x+ = x- + L (y - C x-) for measurement
    variances ``noise`` (m) and a disturbance variance per period, and its error's spectral
    radius: the prior covariance is the LQR Riccati solution of the dual (A', C')."""
    from passive_arm.controllers.tvlqr import stabilizing_riccati  # the one Riccati solver

    R = np.diag(noise)
    try:
        P = stabilizing_riccati(A.T, C.T, np.diag([0.0, 0.0, disturbance]), R)
    except np.linalg.LinAlgError:
        P = None
    if P is None:
        sigma = math.sqrt(noise[-1]) if len(noise) > 1 else math.nan
        raise InvalidControllerSettingError(
            "sensing",
            "velocity_noise",
            sigma,
            "a noise level whose Kalman filter converges (see sensing.VELOCITY_NOISE_RANGE)",
        )
    L = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
    radius = float(np.abs(np.linalg.eigvals((np.eye(3) - L @ C) @ A)).max())
    return L, radius


class JointObserver:
    """(q, qd) of the three joints from their measured positions and the applied torques.

    Each period: predict (q, qd) with :class:`ModelStep` under the torques that reached the
    motors and the disturbance estimate d (held), then correct position, velocity and d of each
    joint by the gains times its position innovation. The disturbance is an acceleration
    [rad/s^2 or m/s^2] per joint: a generalized force M d the model lacks (a wrong mass or K, a
    rotor inertia, dry friction, torque noise) seen through the model's inverse inertia, which
    keeps the three joints' corrections independent. On the exact model with exact positions the
    prediction is the plant's next state and the estimate converges to it whatever its start.
    """

    def __init__(self, step: ModelStep, gains: ObserverGains | FusionGains) -> None:
        self.step = step
        self.gains: ObserverGains
        self.velocity_gains: ObserverGains | None = None
        if isinstance(gains, FusionGains):
            self.gains, self.velocity_gains = gains.position, gains.velocity
        else:
            self.gains = gains
        self.x: Joints = [0.0] * 6
        self.disturbance: Joints = [0.0] * 3
        self.prediction: Joints | None = None

    def reset(self, q: Joints, qd: Joints) -> None:
        """Start from positions q and velocities qd (3 each), no disturbance."""
        self.x, self.disturbance, self.prediction = [*q, *qd], [0.0] * 3, None

    def predict(self, tau: Joints) -> Joints:
        """The state one period ahead under the applied torques ``tau`` (2) held over it."""
        self.prediction = self.step(self.x, tau, self.disturbance)
        return self.prediction

    def correct(self, q: Joints, qd: Joints | None = None) -> tuple[Joints, Joints]:
        """Correct the prediction (the reset state before any) with the measured positions q
        (and velocities qd, with fusion gains); the innovations of (q, qd) (6) and of the
        disturbance (3)."""
        x = self.x if self.prediction is None else self.prediction
        l1, l2, l3 = self.gains
        r = [q[0] - x[0], q[1] - x[1], q[2] - x[2]]
        dx = [l1 * r[0], l1 * r[1], l1 * r[2], l2 * r[0], l2 * r[1], l2 * r[2]]
        dd = [l3 * r[0], l3 * r[1], l3 * r[2]]
        if self.velocity_gains is not None and qd is not None:
            v1, v2, v3 = self.velocity_gains
            w = [qd[0] - x[3], qd[1] - x[4], qd[2] - x[5]]
            for j in range(3):
                dx[j] += v1 * w[j]
                dx[3 + j] += v2 * w[j]
                dd[j] += v3 * w[j]
        self.x = [a + b for a, b in zip(x, dx, strict=True)]
        self.disturbance = [a + b for a, b in zip(self.disturbance, dd, strict=True)]
        self.prediction = None
        return dx, dd
