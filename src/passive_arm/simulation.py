"""Closed-loop simulation: a plant driven by a controller, and the plant alone.

The plant (:mod:`passive_arm.plants`: Pinocchio's ABA by default, MuJoCo, or either behind the
wrappers of a real arm's actuators and sensors) receives the actuated torques and no passive
torque but its own friction. One sampled-data loop, exactly as on a real arm: the controller is
stepped once per control period with what the sensors report, its torques pass the actuators and
are held over the period (zero-order hold) while the plant is integrated. Two drivers run it:

* :func:`simulate`, one run, its state a list of floats (see :mod:`passive_arm.integrators`);
* :func:`simulate_batch`, B runs at once: one vectorized loop where the controller kind and the
  plant allow it (arrays of runs, batched Pinocchio calls), else the same loop run by run; the
  result is the same :class:`TrackingResult` with a leading run axis either way.

:func:`simulate_continuous` is the paper's simulation, for a controller with a continuous-time
law (:class:`~passive_arm.controllers.base.ContinuousLaw`): the law inside every integrator stage,
its own state integrated with the joints; :func:`simulate_open_loop` the plant under a given
torque function. A run whose state blows up stops with a ``diverged`` event.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from passive_arm._numbers import FRACTION, callback
from passive_arm.controllers.base import ContinuousLaw, Controller
from passive_arm.events import Event, EventKind
from passive_arm.exceptions import (
    InvalidControllerSettingError,
    InvalidPlantError,
    InvalidTypeError,
    NonFiniteStateError,
)
from passive_arm.integrators import Integrator, advance, check_integrator, rk4_step
from passive_arm.model import Arm
from passive_arm.plants import PinocchioPlant, Plant
from passive_arm.results import DIVERGED_RATE, Array, Recorder, TrackingResult, stack
from passive_arm.timesteps import check_steps, samples_per_period

__all__ = [
    "DIVERGED_RATE",
    "TrackingResult",
    "check_steps",
    "samples_per_period",
    "simulate",
    "simulate_batch",
    "simulate_continuous",
    "simulate_open_loop",
]


def plant_for(controller: Controller, plant: object) -> Plant:
    """The plant to drive ``controller``'s plan: ``plant``, or Pinocchio's ABA of the plan's arm;
    refused unless it is a :class:`Plant` of the plan's arm (the same URDF and joints)."""
    arm = controller.plan.arm
    if plant is None:
        return PinocchioPlant(arm)
    if not isinstance(plant, Plant):
        raise InvalidTypeError(
            "plant", plant, "a Plant", "make one with passive_arm.make_plant(plan.arm, ...)"
        )
    simulated = plant.nominal_arm
    if simulated.urdf_path != arm.urdf_path or simulated.joint_names != arm.joint_names:
        raise InvalidPlantError(
            f"the plant simulates '{simulated.name}' (joints {list(simulated.joint_names)}) but "
            f"the plan is for '{arm.name}' (joints {list(arm.joint_names)}); make the plant "
            "with make_plant(plan.arm, ...)"
        )
    return plant


def simulate(
    controller: Controller,
    q0: ArrayLike,
    qd0: ArrayLike,
    t_end: float,
    plant: Plant | None = None,
    *,
    dt: float = 1e-3,
    integrator: Integrator = "rk4",
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Sampled-data run of ``controller`` on ``plant`` (default: Pinocchio's ABA of the plan's
    arm) from (q0, qd0) up to ``t_end`` [s].

    The controller is reset with the initial state as the sensors report it, then updated every
    ``controller.period`` (a multiple of ``dt``); its torques pass the plant's actuators and are
    held in between, where the plant is integrated with steps of ``dt`` [s] (RK4, or adaptive
    Dormand-Prince with ``integrator="rk45"``). ``progress`` is called with the fraction done,
    about a hundred times.
    """
    check_integrator(integrator)
    plant = plant_for(controller, plant)
    per_sample = samples_per_period(dt, t_end, controller.period)
    callback("progress", progress, FRACTION)
    run = _Run(plant, q0, qd0, round(t_end / dt), progress, controller)
    return _sampled(controller, run, per_sample, dt, integrator)


def simulate_batch(
    controller: Controller,
    q0: ArrayLike,
    qd0: ArrayLike,
    t_end: float,
    plant: Plant | None = None,
    *,
    dt: float = 1e-3,
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """B runs of ``controller`` from the initial states q0, qd0 (B, 3) on ``plant`` (its errors
    a number or one per run, see :class:`~passive_arm.plants.PlantErrors`), RK4 at ``dt``.

    One vectorized loop where the controller kind is vectorized and the plant's sensors are
    exact; otherwise each run goes through :func:`simulate` with a copy of the controller and its
    own plant (:meth:`~passive_arm.plants.Plant.run`). Either way the same loop, the same events,
    and a :class:`TrackingResult` whose arrays have a leading run axis.
    """
    plant = plant_for(controller, plant)
    per_sample = samples_per_period(dt, t_end, controller.period)
    callback("progress", progress, FRACTION)
    Q0, QD0 = _initial_batch(q0, qd0, plant.runs)
    if controller.vectorized and plant.exact_sensors:
        run = _BatchRun(plant, Q0, QD0, round(t_end / dt), progress, controller)
        return _sampled(controller, run, per_sample, dt, "rk4")
    results = []
    for b in range(len(Q0)):
        one = _Run(plant.run(b), Q0[b], QD0[b], round(t_end / dt), None, controller.copy_for_run())
        results.append(_sampled(one.controller, one, per_sample, dt, "rk4"))
        if progress is not None:
            progress((b + 1) / len(Q0))
    return stack(results, round(t_end / dt) + 1)


def _sampled(
    controller: Controller, run: _Run | _BatchRun, per_sample: int, dt: float, method: Integrator
) -> TrackingResult:
    """The sampled-data loop, once for both drivers: sense, update, actuate and hold at each
    control instant; record; integrate one step; stop where the state blew up."""
    held = run.start()
    tau = held
    update, actuate, record, step, diverged = (
        controller.update, run.plant.actuate, run.record, run.step, run.diverged,
    )  # fmt: skip  # bound once: the loop runs at every step (benchmarks/README.md)
    positions = controller.measurements == "positions"  # then the loop reads encoders only
    for k in range(run.steps + 1):
        t = k * dt
        if k % per_sample == 0:
            q, qd = run.sensed()
            tau = update(t, q) if positions else update(t, q, qd)
            held = run.hold(actuate(tau, t))
        if not record(k, held, tau):
            break
        step(t, dt, method)
        if diverged(k, dt):
            break
    return run.result(dt)


def _initial_batch(q0: ArrayLike, qd0: ArrayLike, runs: int | None) -> tuple[Array, Array]:
    """The initial states (B, 3) of a batch, B matching the plant's per-run errors if it has
    them."""
    Q0 = np.atleast_2d(np.asarray(q0, dtype=float))
    QD0 = np.atleast_2d(np.asarray(qd0, dtype=float))
    if Q0.ndim != 2 or Q0.shape[1] != 3 or QD0.shape != Q0.shape:
        raise InvalidPlantError(
            f"a batch starts from q0 and qd0 of shape (B, 3) each, got {Q0.shape} and {QD0.shape}"
        )
    if runs is not None and len(Q0) != runs:
        raise InvalidPlantError(
            f"the plant has errors for {runs} runs but the batch starts {len(Q0)}; give one "
            "initial state per run"
        )
    if not (np.all(np.isfinite(Q0)) and np.all(np.isfinite(QD0))):
        raise InvalidPlantError("the batch's initial states must be finite numbers")
    return Q0.copy(), QD0.copy()


class _Run(Recorder):
    """One run's plant side: its state as six floats, sensing, the held torques' rates, the
    integration step and divergence; the record of :class:`~passive_arm.results.Recorder`."""

    def __init__(
        self,
        plant: Plant,
        q0: ArrayLike,
        qd0: ArrayLike,
        steps: int,
        progress: Callable[[float], None] | None,
        controller: Controller,
    ) -> None:
        super().__init__(plant, controller, steps, None, progress)
        self.x: list[float] = [*np.asarray(q0, float).tolist(), *np.asarray(qd0, float).tolist()]
        self._held = [0.0, 0.0]
        self._accelerations = plant.accelerations

    def start(self) -> Array:
        """Reset the plant and the controller (a positions-only one with the arm's positions,
        taken to start at rest) before the first step."""
        self.plant.reset()
        q, qd = self.sensed()
        if self.controller.measurements == "positions":
            self.controller.reset(q)
        else:
            self.controller.reset(q, qd)
        return np.zeros(2)

    def sensed(self) -> tuple[list[float], list[float]]:
        measured = self.plant.measure(self.x)
        return measured[:3], measured[3:6]

    def hold(self, tau: Array) -> Array:
        self._held = tau.tolist()
        return tau

    def rates(self, t: float, state: list[float]) -> list[float]:
        """Rates of the joint state (q, qd) (6) under the held torques."""
        q1, q2, q3, v1, v2, v3 = state
        return [v1, v2, v3, *self._accelerations([q1, q2, q3], [v1, v2, v3], self._held)]

    def step(self, t: float, dt: float, method: Integrator) -> None:
        self.x = _advance(self.rates, t, self.x, dt, method)

    def record(self, k: int, tau: Array, commanded: Array) -> bool:
        mode = self.controller.mode.code
        return self.store(k, self.x, tau, mode, self.controller.recorded, commanded)

    def diverged(self, k: int, dt: float, x: list[float] | None = None) -> bool:
        """Whether the state (the joints, or ``x`` with the controller's own) blew up after step
        k; a ``diverged`` event if so."""
        x = self.x if x is None else x
        if math.isfinite(sum(x)) and max(map(abs, x[3:6])) <= DIVERGED_RATE:
            return False
        self.events.append(
            Event((k + 1) * dt, EventKind.DIVERGED, "the state blew up: run stopped")
        )
        return True

    def result(self, dt: float) -> TrackingResult:
        events = [*self.controller.events, *self.plant.events(), *self.events]
        return self.finish(dt, tuple(sorted(events, key=lambda e: e.time)))


class _BatchRun(Recorder):
    """B runs' plant side as arrays: the state [Q, QD] (B, 3) each, one batched plant call per
    RK4 stage; a run that blew up keeps its last finite state (its records are NaN from then on)
    so that the controller never sees a non-finite measurement."""

    def __init__(
        self,
        plant: Plant,
        q0: Array,
        qd0: Array,
        steps: int,
        progress: Callable[[float], None] | None,
        controller: Controller,
    ) -> None:
        super().__init__(plant, controller, steps, len(q0), progress)
        self.x = [q0, qd0]
        self.alive = np.ones(len(q0), dtype=bool)
        self._all_alive = True
        self._newly: Array | None = None
        self.blown = np.full(len(q0), math.nan)
        self._held = np.zeros((len(q0), 2))

    def start(self) -> Array:
        self.plant.reset()
        self.controller.batch_threads = self.plant.threads  # the plant's, for both sides
        self.controller.reset(*self.x)
        return self._held

    def sensed(self) -> tuple[Array, Array]:
        return self.x[0], self.x[1]

    def hold(self, tau: Array) -> Array:
        self._held = tau if self._all_alive else np.where(self.alive[:, None], tau, 0.0)
        return self._held

    def step(self, t: float, dt: float, method: Integrator) -> None:
        plant, held = self.plant, self._held

        def rates(t: float, x: list[Array]) -> list[Array]:
            return [x[1], plant.accelerations_batch(x[0], x[1], held)]

        with np.errstate(invalid="ignore", over="ignore"):
            q, qd = rk4_step(rates, t, self.x, dt)
            # a NaN speed fails the comparison too
            fine = (np.abs(qd).max(axis=1) <= DIVERGED_RATE) & np.isfinite(q.sum(axis=1))
        if fine.all():
            self._newly = None
            self.x = [q, qd]
            return
        self._newly = self.alive & ~fine
        self.alive &= fine
        self._all_alive = False
        keep = self.alive[:, None]
        self.x = [np.where(keep, q, self.x[0]), np.where(keep, qd, self.x[1])]

    def record(self, k: int, tau: Array, commanded: Array) -> bool:
        state = np.concatenate(self.x, axis=1)
        if not self._all_alive:
            state[~self.alive] = math.nan
        modes, channels = self.controller.modes, self.controller.recorded
        return self.store(k, state, tau, modes, channels, commanded)

    def diverged(self, k: int, dt: float) -> bool:
        if self._newly is None:
            return False
        for run in np.flatnonzero(self._newly).tolist():
            self.blown[run] = (k + 1) * dt
        return not self.alive.any()

    def result(self, dt: float) -> TrackingResult:
        plant_events = self.plant.events()
        runs: list[tuple[Event, ...]] = []
        for b, own in enumerate(self.controller.run_events):
            events = [*own, *(e for e in plant_events if e.run in (None, b))]
            if math.isfinite(self.blown[b]):
                events.append(
                    Event(
                        float(self.blown[b]), EventKind.DIVERGED, "the state blew up: run stopped"
                    )
                )
            runs.append(tuple(sorted(events, key=lambda e: e.time)))
        return self.finish(dt, tuple(runs))


def simulate_continuous(
    controller: Controller,
    q0: ArrayLike,
    qd0: ArrayLike,
    t_end: float,
    plant: Plant | None = None,
    *,
    dt: float = 1e-3,
    integrator: Integrator = "rk4",
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Continuous-time run (the paper's simulations) of a controller with a continuous-time law
    (:class:`~passive_arm.controllers.base.ContinuousLaw`): its law is evaluated inside every
    integrator stage and its own state integrated with the joints.

    Mode changes happen at output steps of ``dt`` [s], where the sensors are read once (their
    error kept over the step's stages). Otherwise as :func:`simulate`.
    """
    if not isinstance(controller, ContinuousLaw):
        raise InvalidTypeError(
            "controller", controller, "a controller with a continuous-time law (flat)",
            "track it sampled: give a control period",
        )  # fmt: skip
    check_integrator(integrator)
    if controller.measurements != "state" or controller.latency or controller.velocity_noise:
        raise InvalidControllerSettingError(
            controller.kind, "measurements, latency and velocity_noise",
            (controller.measurements, controller.latency, controller.velocity_noise),
            "'state', 0 and None in the continuous-time loop, which evaluates the law on the true "
            "state inside every integrator stage (an observer and a prediction act once per "
            "period): track it sampled, give a control period",
        )  # fmt: skip
    plant = plant_for(controller, plant)
    check_steps(dt, t_end)
    if not plant.stateless_actuators:
        raise InvalidPlantError(
            f"the continuous-time loop evaluates the law inside every integrator stage, where a "
            f"plant whose actuators keep state or depend on time cannot act ({plant.describe()}); "
            "track it sampled: give a control period"
        )
    callback("progress", progress, FRACTION)
    run = _Run(plant, q0, qd0, round(t_end / dt), progress, controller)
    run.start()
    x = [*run.x, *controller.law_state()]
    size = len(x)

    def rates(t: float, state: list[float]) -> list[float]:
        measured = state[:6] if exact else [a + b for a, b in zip(state, error, strict=False)]
        controller.set_law_state(state[6:])
        tau, own = controller.law_rates(t, measured[:3], measured[3:6])
        qdd = plant.accelerations(state[:3], state[3:6], plant.actuate(tau, t).tolist())
        return [*state[3:6], *qdd, *own]

    exact = plant.exact_sensors
    for k in range(run.steps + 1):
        measured = plant.measure(x[:6])  # the sensors' error of this step, kept over its stages
        error = [a - b for a, b in zip(measured, x, strict=False)]
        controller.set_law_state(x[6:])
        tau = controller.evaluate(k * dt, measured[:3], measured[3:6])
        run.x = x[:6]
        if not run.record(k, plant.actuate(tau, k * dt), tau):
            break
        x = _advance(rates, k * dt, x, dt, integrator)
        run.x = x[:6]
        if run.diverged(k, dt, x):
            break
    controller.set_law_state(x[6:size])
    return run.result(dt)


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
