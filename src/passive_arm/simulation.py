"""Closed-loop simulation: Pinocchio's forward dynamics (ABA) driven by the tracking controller.

The plant receives the actuated torques and no passive torque (only optional viscous friction on the
passive joint). Two controller settings:

* continuous (``control_period=None``, the paper's simulations): the controller is evaluated inside
  every integrator stage and its compensator (xi, eta) is integrated with the joints;
* sampled-data (``control_period=P``): torques are held over each period (zero-order hold) and the
  compensator is integrated between samples from the held inputs (alpha1, alpha2) and the last
  measured theta_dot, by RK4 (exact for these piecewise-polynomial rates) or forward Euler.

The loop keeps one arm's state as a list of floats and the controller works on floats too: for
vectors of three to eight numbers plain Python is several times faster than numpy's per-call
overhead, and the paper's case then runs about 20 times faster than real time (see benchmarks/).

Mode changes happen at step boundaries: at t >= T the controller hands over to its hold mode, and
when gamma comes within the controller's threshold of zero the run records a "singularity" event
and holds, instead of dividing by a tiny number.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics
from passive_arm.controller import ControlOutput, FlatTrackingController
from passive_arm.exceptions import InvalidTimeStepError
from passive_arm.export import write_csv
from passive_arm.model import Arm

Array = NDArray[np.float64]
Integrator = Literal["rk4", "rk45"]

TRACK_COLUMNS: tuple[str, ...] = (
    "t", "q1", "q2", "q3", "qd1", "qd2", "qd3", "tau1", "tau2",
    "cp_x", "cp_y", "cp_x_ref", "cp_y_ref", "gamma", "xi", "eta",
)  # fmt: skip
"""Columns of a tracking CSV, SI units and radians."""

_DIVERGED_RATE = 1e4
"""Joint speed [rad/s or m/s] beyond which a run is stopped as diverged."""


@dataclass(frozen=True)
class Plant:
    """How the simulated arm differs from the controller's model.

    ``arm`` is the plant's own model (default: the controller's); ``passive_friction`` [N m s/rad]
    a viscous friction on the passive joint; ``position_noise`` and ``velocity_noise`` the standard
    deviations of Gaussian measurement noise on the joints [rad or m, rad/s or m/s], drawn once per
    step (continuous) or per sample (sampled-data); ``torque_limits`` (2,) the actuated saturation
    [N m or N]; ``seed`` the noise generator's seed.
    """

    arm: Arm | None = None
    passive_friction: float = 0.0
    position_noise: float = 0.0
    velocity_noise: float = 0.0
    torque_limits: tuple[float, float] | None = None
    seed: int = 0


@dataclass(frozen=True)
class Event:
    """Something that happened during a run: ``kind`` is "end_of_plan", "singularity" or
    "torque_saturation"; ``time`` [s]; ``detail`` a sentence for the user."""

    time: float
    kind: str
    detail: str


@dataclass(frozen=True)
class TrackingResult:
    """A closed-loop run, sampled at every output step.

    ``q``, ``qd`` (N, 3) joint coordinates and velocities (true, not measured); ``tau`` (N, 2) the
    applied actuated torques; ``cp`` and ``cp_reference`` (N, 2) the actual and desired CP;
    ``gamma``, ``xi``, ``eta`` (N,) the singularity index and compensator state; ``mode`` (N,)
    "track" or "hold"; ``events`` in time order.
    """

    t: Array
    q: Array
    qd: Array
    tau: Array
    cp: Array
    cp_reference: Array
    gamma: Array
    xi: Array
    eta: Array
    mode: tuple[str, ...] = field(repr=False)
    events: tuple[Event, ...]

    @property
    def cp_error(self) -> Array:
        """Desired minus actual CP position (N, 2) [m]."""
        return np.asarray(self.cp_reference - self.cp)

    def error_at(self, time: float) -> float:
        """|CP error| [m] at the output step nearest to ``time`` [s]."""
        k = int(np.argmin(np.abs(self.t - time)))
        return float(np.linalg.norm(self.cp_error[k]))

    def table(self) -> Array:
        """The columns of :data:`TRACK_COLUMNS` as an array (N, 16)."""
        columns = [self.t, self.q, self.qd, self.tau, self.cp, self.cp_reference]
        return np.column_stack([*columns, self.gamma, self.xi, self.eta])

    def write_csv(self, path: str) -> None:
        """Write the run as CSV with the columns of :data:`TRACK_COLUMNS`."""
        write_csv(path, TRACK_COLUMNS, self.table())


def simulate(
    controller: FlatTrackingController,
    q0: ArrayLike,
    qd0: ArrayLike,
    xi0: float,
    eta0: float,
    t_end: float,
    dt: float = 1e-3,
    control_period: float | None = None,
    integrator: Integrator = "rk4",
    compensator_integrator: Literal["rk4", "euler"] = "rk4",
    plant: Plant | None = None,
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Simulate the closed loop from (q0, qd0) and compensator (xi0, eta0) up to ``t_end`` [s].

    ``dt`` [s] is the output step, and the integration step of fixed-step RK4; with
    ``integrator="rk45"`` an adaptive Dormand-Prince method integrates between output steps. A run
    whose state blows up stops early with a "diverged" event.
    ``control_period`` [s] (a multiple of ``dt``) selects the sampled-data controller.
    ``progress`` is called with the fraction done, about a hundred times.
    """
    plant = plant or Plant()
    check_steps(dt, t_end, control_period)
    if integrator not in ("rk4", "rk45"):
        raise ValueError(f"unknown integrator '{integrator}'; choose 'rk4' or 'rk45'")
    loop = _ClosedLoop(controller, plant)
    steps = round(t_end / dt)
    per_sample = 1 if control_period is None else max(1, round(control_period / dt))
    x = [*np.asarray(q0, float).tolist(), *np.asarray(qd0, float).tolist(), float(xi0), float(eta0)]
    states = np.empty((steps + 1, 8))
    applied = np.empty((steps + 1, 2))
    modes: list[str] = []
    mode = "track"
    held: ControlOutput | None = None
    noise: list[float] | None = None

    for k in range(steps + 1):
        now = k * dt
        if mode == "track" and now >= controller.reference.duration - 1e-12:
            mode = "hold"
            loop.event(now, "end_of_plan", "plan finished: holding the arm at rest")
        if held is None or k % per_sample == 0:
            noise = loop.noise()
            held = loop.control(now, x, noise, mode)
            if mode == "track" and held.mode == "hold":
                mode = "hold"
                crossed = held.gamma * controller.sign <= 0.0
                loop.event(
                    now,
                    "singularity",
                    f"gamma = {held.gamma:.3g} m/s^2 "
                    + ("changed sign" if crossed else f"came within {controller.gamma_threshold:g}")
                    + " of the singularity gamma = 0: switched to hold",
                )
        tau = loop.saturate(held.tau, now)
        states[k] = x
        applied[k] = tau
        modes.append(mode)
        if k == steps:
            break
        if progress is not None and k % max(1, steps // 100) == 0:
            progress(k / steps)
        if control_period is None:
            x = _advance(
                partial(loop.continuous_rates, mode=mode, noise=noise), now, x, dt, integrator
            )
        else:  # the compensator moves at the samples only
            loop.hold(tau)
            joints = _advance(loop.held_rates, now, x[:6], dt, integrator)
            x = [*joints, x[6], x[7]]
        if not math.isfinite(sum(x)) or max(map(abs, x[3:6])) > _DIVERGED_RATE:
            loop.event(now + dt, "diverged", "the state blew up: run stopped")
            break
        if control_period is not None and (k + 1) % per_sample == 0:
            x[6], x[7] = _compensator_step(
                held, x[6], x[7], per_sample * dt, compensator_integrator
            )
    if progress is not None:
        progress(1.0)
    count = len(modes)
    t = np.arange(count, dtype=np.float64) * dt
    states, applied = states[:count], applied[:count]
    q, qd = states[:, :3], states[:, 3:6]
    return TrackingResult(
        t=t,
        q=q,
        qd=qd,
        tau=applied,
        cp=kinematics.cp_position(loop.arm, q),
        cp_reference=controller.reference.flat(np.minimum(t, controller.reference.duration))[:, 0],
        gamma=states[:, 6] - loop.arm.K * kinematics.link_rate(loop.arm, qd) ** 2,
        xi=states[:, 6],
        eta=states[:, 7],
        mode=tuple(modes),
        events=tuple(loop.events),
    )


def simulate_plant(
    arm: Arm,
    q0: ArrayLike,
    qd0: ArrayLike,
    torques: Callable[[float, Array, Array], Array],
    t_end: float,
    dt: float = 1e-3,
    integrator: Integrator = "rk4",
    passive_friction: float = 0.0,
) -> tuple[Array, Array, Array]:
    """Open-loop run of the plant alone: times (N,), q and qd (N, 3) under ``torques(t, q, qd)``.

    ``torques`` returns the two actuated torques; the passive joint gets only the friction
    -``passive_friction`` * qd3. This is the plant of :func:`simulate`, for checks and experiments.
    """
    check_steps(dt, t_end)
    plant = _ClosedLoop(None, Plant(arm=arm, passive_friction=passive_friction))

    def rates(t: float, state: list[float]) -> list[float]:
        q, qd = np.array(state[:3]), np.array(state[3:6])
        plant.hold(np.asarray(torques(t, q, qd), dtype=float))
        return plant.held_rates(t, state)

    steps = round(t_end / dt)
    x = [*np.asarray(q0, float).tolist(), *np.asarray(qd0, float).tolist()]
    states = [x]
    for k in range(steps):
        x = _advance(rates, k * dt, x, dt, integrator)
        states.append(x)
    out = np.array(states)
    return np.arange(steps + 1, dtype=np.float64) * dt, out[:, :3], out[:, 3:]


class _ClosedLoop:
    """The plant (ABA with friction, saturation, noise) and the controller, for one run."""

    def __init__(self, controller: FlatTrackingController | None, plant: Plant) -> None:
        self._controller = controller
        self.plant = plant
        arm = plant.arm or (controller.arm if controller is not None else None)
        if arm is None:
            raise ValueError("a plant needs an arm")
        self.arm = arm
        self.data = self.arm.model.createData()
        self._model, self._configuration = arm.model, arm.configuration_of
        self._friction = plant.passive_friction
        self.rng = np.random.default_rng(plant.seed)
        self.limits = None if plant.torque_limits is None else np.asarray(plant.torque_limits)
        self.events: list[Event] = []
        self._saturated = False
        self._held = np.zeros(3)

    def event(self, time: float, kind: str, detail: str) -> None:
        self.events.append(Event(time, kind, detail))

    def noise(self) -> list[float] | None:
        """Measurement noise on (q, qd) for one sample, or None without noise."""
        p = self.plant
        if p.position_noise == 0.0 and p.velocity_noise == 0.0:
            return None
        scale = np.r_[np.full(3, p.position_noise), np.full(3, p.velocity_noise)]
        return list((self.rng.normal(0.0, 1.0, 6) * scale).tolist())

    @property
    def controller(self) -> FlatTrackingController:
        if self._controller is None:
            raise RuntimeError("this plant runs open loop")
        return self._controller

    def control(
        self, t: float, x: list[float], noise: list[float] | None, mode: str
    ) -> ControlOutput:
        measured = x[:6] if noise is None else [a + b for a, b in zip(x, noise, strict=False)]
        return self.controller(t, measured[:3], measured[3:6], x[6], x[7], mode)

    def saturate(self, tau: Array, t: float | None = None) -> Array:
        if self.limits is None:
            return tau
        clipped = np.clip(tau, -self.limits, self.limits)
        if t is not None and not self._saturated and np.any(clipped != tau):
            self._saturated = True
            self.event(t, "torque_saturation", f"torques {np.round(tau, 3)} clipped to limits")
        return np.asarray(clipped)

    def accelerations(self, state: list[float], applied: Array) -> list[float]:
        """Joint accelerations (3) by Pinocchio's ABA for the joint state (q, qd) (6) under torques
        (tau1, tau2, 0) (3,); the passive joint gets its friction only."""
        q1, q2, q3, v1, v2, v3 = state
        if self._friction:
            applied = np.array([applied[0], applied[1], -self._friction * v3])
        config = self._configuration(q1, q2, q3)
        qdd: list[float] = pin.aba(
            self._model, self.data, config, np.array((v1, v2, v3)), applied
        ).tolist()
        return qdd

    def hold(self, tau: Array) -> None:
        """Hold the actuated torques (2,) for :meth:`held_rates` (zero-order hold)."""
        self._held = _with_passive(tau)

    def held_rates(self, t: float, state: list[float]) -> list[float]:
        """Rates of the joint state (q, qd) (6) under the held torques."""
        return [*state[3:6], *self.accelerations(state, self._held)]

    def continuous_rates(
        self, t: float, state: list[float], mode: str, noise: list[float] | None
    ) -> list[float]:
        c = self.control(t, state, noise, mode)
        qdd = self.accelerations(state[:6], _with_passive(self.saturate(c.tau)))
        return [*state[3:6], *qdd, c.xid, c.etad]


def _with_passive(tau: Array) -> Array:
    """(tau1, tau2, 0): the actuated torques and none on the passive joint."""
    tau1, tau2 = tau.tolist()
    return np.array([tau1, tau2, 0.0])


def check_steps(dt: float, t_end: float, control_period: float | None = None) -> None:
    """Refuse a step, horizon or control period that is not a positive number of seconds, or a
    control period shorter than the step."""
    for what, value in (("dt", dt), ("t_end", t_end), ("control period", control_period)):
        if value is not None and not (np.isfinite(value) and value > 0.0):
            raise InvalidTimeStepError(what, value)
    if control_period is not None and control_period < dt * (1 - 1e-9):
        raise InvalidTimeStepError(
            f"control period (at least dt = {dt} s, a multiple of it)", control_period
        )


def _compensator_step(
    c: ControlOutput, xi: float, eta: float, h: float, method: str
) -> tuple[float, float]:
    """(xi, eta) after a control period h of held inputs: eta' = alpha1, xi' = eta - 2 thd alpha2.

    With held inputs RK4 integrates this exactly; forward Euler drops the h^2 term.
    """
    if c.mode == "hold":
        return xi, eta
    alpha1, alpha2 = c.alpha.tolist()
    xi_next = xi + (eta - 2.0 * c.thetad * alpha2) * h
    if method == "rk4":
        xi_next += 0.5 * alpha1 * h * h
    elif method != "euler":
        raise ValueError(f"unknown compensator integrator '{method}'; choose 'rk4' or 'euler'")
    return float(xi_next), float(eta + alpha1 * h)


def _advance(
    rates: Callable[[float, list[float]], list[float]],
    t: float,
    x: list[float],
    h: float,
    method: str,
) -> list[float]:
    """One output step of length h: a classical RK4 step, or adaptive Dormand-Prince 5(4).

    The state is a list of floats: a single arm's state is a handful of numbers, for which plain
    Python arithmetic is several times faster than numpy's per-call overhead.
    """
    if method == "rk4":
        half = 0.5 * h
        k1 = rates(t, x)
        # zip(strict=False): the stages have the state's length, no need to check at every step
        k2 = rates(t + half, [a + half * b for a, b in zip(x, k1, strict=False)])
        k3 = rates(t + half, [a + half * b for a, b in zip(x, k2, strict=False)])
        k4 = rates(t + h, [a + h * b for a, b in zip(x, k3, strict=False)])
        sixth = h / 6.0
        return [
            a + sixth * (b1 + 2.0 * (b2 + b3) + b4)
            for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4, strict=False)
        ]
    return list(_dormand_prince(rates, t, np.array(x), t + h).tolist())


_DP_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_DP_A = [
    [],
    [1 / 5],
    [3 / 40, 9 / 40],
    [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
]
_DP_B5 = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
_DP_B4 = np.array([5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])


def _dormand_prince(
    rates: Callable[[float, list[float]], list[float]],
    t0: float,
    x0: Array,
    t1: float,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> Array:
    """Adaptive Dormand-Prince 5(4) from t0 to t1 (local extrapolation, standard step control)."""
    t, x, h = t0, x0.copy(), t1 - t0
    while t < t1 - 1e-15:
        h = min(h, t1 - t)
        k = np.empty((7, x.size))
        for i in range(7):
            increment = sum((a * k[j] for j, a in enumerate(_DP_A[i])), np.zeros_like(x))
            k[i] = rates(t + _DP_C[i] * h, (x + h * increment).tolist())
        x5 = x + h * (_DP_B5 @ k)
        error = h * ((_DP_B5 - _DP_B4) @ k)
        scale = atol + rtol * np.maximum(np.abs(x), np.abs(x5))
        norm = float(np.sqrt(np.mean((error / scale) ** 2)))
        if norm <= 1.0:
            t, x = t + h, x5
        h *= min(5.0, max(0.2, 0.9 * norm ** (-0.2))) if norm > 0.0 else 5.0
    return x
