"""Closed-loop simulation: a plant driven by a controller, and the plant alone.

The plant (:mod:`passive_arm.plants`: Pinocchio's ABA by default, MuJoCo, or either behind
torque limits and noisy sensors) receives the actuated torques and no passive torque but its own
passive friction. Three loops:

* :func:`simulate`, sampled data: any :class:`~passive_arm.controllers.base.Controller` is
  stepped once per control period with the measured joints, exactly as on a real arm, and its
  torques are held over the period (zero-order hold) while RK4 integrates the plant;
* :func:`simulate_continuous`, the paper's simulations: the flat law is evaluated inside every
  integrator stage and its compensator (xi, eta) is integrated with the joints;
* :func:`simulate_open_loop`: the plant under a given torque function, for checks.

The single-run loops keep one arm's state as a list of floats (see
:mod:`passive_arm.integrators`). A run whose state blows up stops with a ``diverged`` event.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics
from passive_arm._numbers import FRACTION, callback
from passive_arm.controllers.base import Controller
from passive_arm.controllers.flat import FlatController
from passive_arm.events import Event, EventKind, Mode
from passive_arm.exceptions import (
    InvalidPlantError,
    InvalidTimeStepError,
    InvalidTypeError,
    NonFiniteStateError,
)
from passive_arm.export import write_csv
from passive_arm.integrators import Integrator, advance, check_integrator
from passive_arm.model import Arm
from passive_arm.plants import PinocchioPlant, Plant

Array = NDArray[np.float64]

TRACK_COLUMNS: tuple[str, ...] = (
    "t", "q1", "q2", "q3", "qd1", "qd2", "qd3", "tau1", "tau2",
    "cp_x", "cp_y", "cp_x_ref", "cp_y_ref", "gamma", "xi", "eta",
)  # fmt: skip
"""Columns of a tracking CSV, SI units and radians."""

DIVERGED_RATE = 1e4
"""Joint speed [rad/s or m/s] beyond which a run is stopped as diverged."""


@dataclass(frozen=True)
class TrackingResult:
    """A closed-loop run, sampled at every output step.

    ``q``, ``qd`` (N, 3) joint coordinates and velocities (true, not measured); ``tau`` (N, 2) the
    applied actuated torques; ``cp`` (N, 2) the CP of the controller's model (its K) at the true
    joints, which is what the plan and its goal are stated in, and ``cp_reference`` the desired
    CP; ``gamma``, ``xi``, ``eta`` (N,) the singularity index (model's K) and compensator state
    (NaN for a controller without a compensator); ``mode`` (N,) track or hold; ``events`` in
    time order.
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
    mode: tuple[Mode, ...] = field(repr=False)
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

    def write_csv(self, path: str | Path) -> Path:
        """Write the run as CSV with the columns of :data:`TRACK_COLUMNS` (atomically; ``"-"``
        for standard output)."""
        return write_csv(path, TRACK_COLUMNS, self.table())


def simulate(
    controller: Controller,
    q0: ArrayLike,
    qd0: ArrayLike,
    t_end: float,
    plant: Plant | None = None,
    dt: float = 1e-3,
    integrator: Integrator = "rk4",
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Sampled-data run of ``controller`` on ``plant`` (default: Pinocchio's ABA of the plan's
    arm) from (q0, qd0) up to ``t_end`` [s].

    The controller is reset with the initial state, then updated every ``controller.period``
    (a multiple of ``dt``) with the measured joints; its torques are held in between, where the
    plant is integrated with steps of ``dt`` [s] (RK4, or adaptive Dormand-Prince with
    ``integrator="rk45"``). ``progress`` is called with the fraction done, about a hundred times.
    """
    check_integrator(integrator)
    plant = plant or PinocchioPlant(controller.plan.arm)
    per_sample = _samples_per_period(dt, t_end, controller.period)
    run = _Run(plant, q0, qd0, round(t_end / dt), progress)
    controller.reset(run.x[:3], run.x[3:6])
    held = np.zeros(2)
    compensator = controller.compensator
    update, measure, record, rates = (
        controller.update,
        plant.measure,
        run.record,
        run.held_rates,
    )  # bound once: the loop runs at every step (benchmarks/README.md, the single-run rows)
    for k in range(run.steps + 1):
        if k % per_sample == 0:
            measured = measure(run.x)
            compensator = controller.compensator
            held = run.actuate(update(k * dt, measured[:3], measured[3:6]), k * dt)
            run.hold(held)
        if not record(k, held, controller.mode, compensator):
            break
        run.x = _advance(rates, k * dt, run.x, dt, integrator)
        if run.diverged(k, dt):
            break
    return run.result(controller, dt)


def simulate_continuous(
    controller: FlatController,
    q0: ArrayLike,
    qd0: ArrayLike,
    t_end: float,
    plant: Plant | None = None,
    dt: float = 1e-3,
    integrator: Integrator = "rk4",
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Continuous-time run of the flat controller (the paper's simulations): its law is evaluated
    inside every integrator stage and its compensator integrated with the joints.

    Mode changes happen at output steps of ``dt`` [s]; measurement noise is drawn once per step.
    Otherwise as :func:`simulate`.
    """
    check_integrator(integrator)
    plant = plant or PinocchioPlant(controller.plan.arm)
    check_steps(dt, t_end)
    if not plant.stateless_actuators:
        raise InvalidPlantError(
            f"the continuous-time loop evaluates the law inside every integrator stage, where a "
            f"plant whose actuators keep state or depend on time cannot act ({plant.describe()}); "
            "track it sampled: give a control period"
        )
    run = _Run(plant, q0, qd0, round(t_end / dt), progress)
    controller.reset(run.x[:3], run.x[3:6])
    xi, eta = controller.xi0, controller.eta0
    x = [*run.x, xi, eta]
    law = controller.law

    def rates(t: float, state: list[float]) -> list[float]:
        measured = state[:6] if exact else [a + b for a, b in zip(state, error, strict=False)]
        c = law(t, measured[:3], measured[3:6], state[6], state[7], controller.mode)
        qdd = plant.accelerations(state[:3], state[3:6], plant.actuate(c.tau, t).tolist())
        return [*state[3:6], *qdd, c.xid, c.etad]

    exact = plant.exact_sensors
    for k in range(run.steps + 1):
        measured = plant.measure(x[:6])  # the sensors' error of this step, kept over its stages
        error = [a - b for a, b in zip(measured, x, strict=False)]
        controller.set_compensator(x[6], x[7])
        out = controller.evaluate(k * dt, measured[:3], measured[3:6])
        run.x = x[:6]
        if not run.record(k, run.actuate(out.tau, k * dt), controller.mode, (x[6], x[7])):
            break
        x = _advance(rates, k * dt, x, dt, integrator)
        run.x = x[:6]
        if run.diverged(k, dt, x):
            break
    return run.result(controller, dt)


def _advance(
    rates: Callable[[float, list[float]], list[float]],
    t: float,
    x: list[float],
    dt: float,
    integrator: Integrator,
) -> list[float]:
    """One step of the closed loop; where the plant's accelerations are not finite inside it, a
    NaN state, which the loop reports as a ``diverged`` event."""
    try:
        return advance(rates, t, x, dt, integrator)
    except NonFiniteStateError:
        return [math.nan] * len(x)


def simulate_open_loop(
    plant: Plant | Arm,
    q0: ArrayLike,
    qd0: ArrayLike,
    torques: Callable[[float, Array, Array], ArrayLike],
    t_end: float,
    dt: float = 1e-3,
    integrator: Integrator = "rk4",
) -> tuple[Array, Array, Array]:
    """The plant alone under ``torques(t, q, qd)`` (2,), evaluated at every integrator stage:
    times (N,), q and qd (N, 3). An :class:`~passive_arm.model.Arm` stands for its Pinocchio
    plant."""
    check_steps(dt, t_end)
    check_integrator(integrator)
    if not callable(torques):
        raise InvalidTypeError(
            "torques", torques, "a function of (t, q, qd)", "give one returning the 2 torques"
        )
    engine = plant if isinstance(plant, Plant) else PinocchioPlant(plant)  # which checks an Arm

    def rates(t: float, state: list[float]) -> list[float]:
        q, qd = state[:3], state[3:6]
        tau = np.asarray(torques(t, np.array(q), np.array(qd)), dtype=float).tolist()
        return [*qd, *engine.accelerations(q, qd, tau)]

    steps = round(t_end / dt)
    x = [*np.asarray(q0, float).tolist(), *np.asarray(qd0, float).tolist()]
    states = [x]
    for k in range(steps):
        x = advance(rates, k * dt, x, dt, integrator)
        states.append(x)
    out = np.array(states)
    return np.arange(steps + 1, dtype=np.float64) * dt, out[:, :3], out[:, 3:]


class _Run:
    """One run's plant side and record: the state, sensing, actuation with its saturation event,
    divergence, and the arrays the result is made of."""

    def __init__(
        self,
        plant: Plant,
        q0: ArrayLike,
        qd0: ArrayLike,
        steps: int,
        progress: Callable[[float], None] | None,
    ) -> None:
        callback("progress", progress, FRACTION)
        plant.reset()
        self.plant, self.steps, self.progress = plant, steps, progress
        self.x: list[float] = [*np.asarray(q0, float).tolist(), *np.asarray(qd0, float).tolist()]
        self.states = np.empty((steps + 1, 8))
        self.applied = np.empty((steps + 1, 2))
        self.modes: list[Mode] = []
        self.events: list[Event] = []
        self._held = [0.0, 0.0]
        self._accelerations = plant.accelerations

    def actuate(self, tau: Array, t: float) -> Array:
        return self.plant.actuate(tau, t)

    def hold(self, tau: Array) -> None:
        self._held = tau.tolist()

    def held_rates(self, t: float, state: list[float]) -> list[float]:
        """Rates of the joint state (q, qd) (6) under the held torques."""
        q1, q2, q3, v1, v2, v3 = state
        return [v1, v2, v3, *self._accelerations([q1, q2, q3], [v1, v2, v3], self._held)]

    def record(
        self, k: int, tau: Array, mode: Mode, compensator: tuple[float, float] | None
    ) -> bool:
        """Store step k; False once the last step is stored."""
        xi, eta = compensator if compensator is not None else (math.nan, math.nan)
        self.states[k] = [*self.x, xi, eta]
        self.applied[k] = tau
        self.modes.append(mode)
        if k == self.steps:
            return False
        if self.progress is not None and k % max(1, self.steps // 100) == 0:
            self.progress(k / self.steps)
        return True

    def diverged(self, k: int, dt: float, x: list[float] | None = None) -> bool:
        """Whether the state (the joints, or ``x`` with the compensator) blew up after step k; a
        ``diverged`` event if so."""
        x = self.x if x is None else x
        if math.isfinite(sum(x)) and max(map(abs, x[3:6])) <= DIVERGED_RATE:
            return False
        self.events.append(
            Event((k + 1) * dt, EventKind.DIVERGED, "the state blew up: run stopped")
        )
        return True

    def result(self, controller: Controller, dt: float) -> TrackingResult:
        if self.progress is not None:
            self.progress(1.0)
        count = len(self.modes)
        t = np.arange(count, dtype=np.float64) * dt
        states, applied = self.states[:count], self.applied[:count]
        q, qd = states[:, :3], states[:, 3:6]
        plan = controller.plan
        arm = plan.arm  # the controller's model: its CP is the one the plan and the goal name
        return TrackingResult(
            t=t,
            q=q,
            qd=qd,
            tau=applied,
            cp=kinematics.cp_position(arm, q),
            cp_reference=plan.flat(np.minimum(t, plan.duration))[:, 0],
            gamma=states[:, 6] - arm.K * kinematics.link_rate(arm, qd) ** 2,
            xi=states[:, 6],
            eta=states[:, 7],
            mode=tuple(self.modes),
            events=tuple(
                sorted(
                    [*controller.events, *self.plant.events(), *self.events], key=lambda e: e.time
                )
            ),
        )


def check_steps(dt: float, t_end: float, control_period: float | None = None) -> None:
    """Refuse a step, horizon or control period that is not a positive number of seconds, a step
    longer than the run or that does not end it at t_end, or a control period shorter than the
    step."""
    for what, value in (("dt", dt), ("t_end", t_end), ("control period", control_period)):
        if value is not None and not (np.isfinite(value) and value > 0.0):
            raise InvalidTimeStepError(what, value)
    if dt > t_end * (1 + 1e-9):
        raise InvalidTimeStepError("dt", dt, f"at most the run's t_end = {t_end:g} s")
    steps = round(t_end / dt)
    if abs(steps * dt - t_end) > 1e-9 * t_end:
        raise InvalidTimeStepError(
            "dt",
            dt,
            f"a whole fraction of t_end = {t_end:g} s, which would otherwise end at "
            f"{steps * dt:g} s (e.g. dt = {t_end / max(steps, 1):.6g} s)",
        )
    if control_period is not None and control_period < dt * (1 - 1e-9):
        raise InvalidTimeStepError(
            f"control period (at least dt = {dt} s, a multiple of it)", control_period
        )


def _samples_per_period(dt: float, t_end: float, period: float) -> int:
    """Integration steps per control period, which must be a whole number of steps."""
    check_steps(dt, t_end, period)
    per_sample = max(1, round(period / dt))
    if abs(per_sample * dt - period) > 1e-9 * period:
        raise InvalidTimeStepError(
            "control period",
            period,
            f"a whole multiple of dt = {dt:g} s (e.g. {per_sample * dt:g} s)",
        )
    return per_sample
