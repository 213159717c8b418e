"""Trajectory tracking through the flat outputs (Section 5 of the paper).

:class:`FlatController` is the dynamic feedback of the paper, stepped once per control period:
from measured joint positions and velocities and its compensator state (xi, eta) it computes the
CP derivatives by Pinocchio's frame kinematics and eqs. (4), (5), (8), (11), the auxiliary input v
of eq. (14), the inversion law (12) (:func:`~passive_arm.controllers.law.flat_law`), and the
actuated torques through the exact partial linearization (docs/derivations.md, D2, D7). Between
samples the compensator is integrated from the held inputs. It also runs inside every integrator
stage (:class:`~passive_arm.controllers.base.ContinuousLaw`, the paper's simulations) and on B
runs at once (arrays, for the batch).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from passive_arm import kinematics
from passive_arm._numbers import real
from passive_arm.controllers.base import (
    DEFAULT_GUARD,
    Array,
    CompensatorIntegrator,
    Controller,
    Guard,
    compensator_step,
    require_reset,
)
from passive_arm.controllers.gains import DEFAULT_POLES, Gains
from passive_arm.controllers.law import LinkMeasurement, flat_law
from passive_arm.controllers.safety import SafetyLimits
from passive_arm.controllers.sensing import Measurements
from passive_arm.events import EventKind, Mode
from passive_arm.exceptions import (
    InitialStateError,
    InvalidGainsError,
    InvalidTypeError,
    UnknownChoiceError,
)
from passive_arm.flat import gamma, xi_rate
from passive_arm.linearization import (
    BatchLinearization,
    Measurement,
    measure,
    partial_linearization,
)
from passive_arm.trajectory import Plan


class FlatFamily(Controller):
    """What the controllers built on the flat law share: the compensator state (xi [m/s^2],
    eta [m/s^3]) and the channels gamma, xi, eta they record."""

    channels = ("gamma", "xi", "eta")

    def __init__(
        self,
        plan: Plan,
        period: float,
        measurements: Measurements,
        latency: int,
        safety: SafetyLimits | bool | None,
        velocity_noise: float | None = None,
    ) -> None:
        super().__init__(plan, period, measurements, latency, safety, velocity_noise)
        self._state: tuple[float, float] | None = None
        self._gravity = (float(plan.arm.gravity[0]), float(plan.arm.gravity[1]))

    @property
    def compensator(self) -> tuple[float, float] | None:
        return self._state


def check_guard(guard: object) -> Guard:
    """``guard`` if it is a :class:`Guard`, else the package's type error."""
    if not isinstance(guard, Guard):
        raise InvalidTypeError(
            "guard", guard, "a Guard", "give Guard(gamma_threshold=..., hold_damping=...)"
        )
    return guard


class FlatController(FlatFamily):
    """The paper's controller of Section 5, stepped once per ``period`` [s].

    ``poles`` [1/s] (one or four) or ``gains`` set the CP error dynamics; ``xi0`` (default: the
    plan's xi_s) and ``eta0`` are the compensator's values at :meth:`reset`; between samples the
    compensator is integrated from the held inputs by ``compensator_integrator``. After T, or
    when the ``guard`` acts on gamma, it holds the arm (events ``end_of_plan``, ``singularity``):
    the hold brakes the link-3 base with the guard's law and freezes the compensator.
    """

    kind = "flat"
    vectorizes = True

    def __init__(
        self,
        plan: Plan,
        period: float = 1e-3,
        *,
        poles: Sequence[float] | None = None,
        gains: Gains | None = None,
        xi0: float | None = None,
        eta0: float = 0.0,
        guard: Guard = DEFAULT_GUARD,
        compensator_integrator: CompensatorIntegrator = "rk4",
        measurements: Measurements = "state",
        latency: int = 0,
        safety: SafetyLimits | bool | None = None,
        velocity_noise: float | None = None,
    ) -> None:
        super().__init__(plan, period, measurements, latency, safety, velocity_noise)
        if gains is not None and poles is not None:
            raise InvalidGainsError("give poles or gains, not both (the gains set the poles)")
        if gains is not None and not isinstance(gains, Gains):
            raise InvalidGainsError(f"gains must be a Gains (Gains.from_poles), got {gains!r}")
        self.guard = check_guard(guard)
        self.gains = gains or Gains.from_poles(DEFAULT_POLES if poles is None else poles)
        self.xi0 = plan.xi[0] if xi0 is None else real("xi0", xi0, "m/s^2")
        self.eta0 = real("eta0", eta0, "m/s^3")
        if not (math.isfinite(self.xi0) and math.isfinite(self.eta0)):
            raise InitialStateError(
                f"the initial compensator state must be finite numbers, got {[self.xi0, self.eta0]}"
            )
        if compensator_integrator not in ("rk4", "euler"):
            raise UnknownChoiceError(
                "compensator integrator", compensator_integrator, ("rk4", "euler")
            )
        self.compensator_integrator = compensator_integrator
        self._data = plan.arm.model.createData()
        self._inputs: tuple[float, float, float] | None = None
        self._fresh: Measurement | None = None

    def __getstate__(self) -> dict[str, object]:
        """Pickled without Pinocchio's work buffers (a sweep sends controllers to processes)."""
        return {**self.__dict__, "_data": None, "_fresh": None, "_linearization": None}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._data = self.plan.arm.model.createData()

    def _check_initial(self, thetad: ArrayLike) -> None:
        """Refuse an initial gamma = xi0 - K thetad^2 of the wrong sign or within the guard's
        threshold of zero (for one run or any run of a batch)."""
        plan = self.plan
        rates = np.asarray(thetad, dtype=float)
        gamma0 = gamma(np.full_like(rates, self.xi0), rates, plan.arm.K)
        bad = ~np.asarray(self.guard.gamma_ok(gamma0, plan.sign))
        if np.any(bad):
            first = float(gamma0.reshape(-1)[np.argmax(bad.reshape(-1))])
            which = "" if gamma0.ndim == 0 else f" (run {int(np.argmax(bad))})"
            raise InitialStateError(
                f"initial gamma = xi0 - K*thetad^2 = {first:.4g} m/s^2{which} must have the "
                f"plan's sign ({plan.sign:+.0f}) and |gamma| >= {self.guard.gamma_threshold:g}; "
                f"choose an initial xi like the plan's xi_s = {plan.xi[0]:g}"
            )

    def _reset(self, q: list[float], qd: list[float]) -> None:
        """Start from the measured state, with the compensator at (xi0, eta0)."""
        self._check_initial(kinematics.link_rate(self.plan.arm, np.array(qd)))
        self._state = (self.xi0, self.eta0)
        self._inputs, self._fresh = None, None
        # Pinocchio's first pass over a fresh data allocates: done here, not in the first
        # update (measured: 1.7 ms in that call, under 0.1 ms in the next ones)
        measure(self.plan.arm, q, qd, self._data)

    def _law(self, t: float, m: Measurement, xi: float, eta: float) -> tuple[float, ...] | None:
        """(tau1, tau2, alpha1, alpha2) of the law at measurement m, None where the guard acts."""
        K = self.plan.arm.K
        g = gamma(xi, m.thetad, K)
        self.recorded = (g, xi, eta)
        if not self.guard.gamma_ok(g, self.plan.sign):
            return None
        link = LinkMeasurement(m.x, m.y, math.cos(m.theta), math.sin(m.theta), m.xd, m.yd, m.thetad)
        desired = self.plan.flat_at(t).T.tolist()
        law = flat_law(self.gains, desired, link, xi, eta, g, K, self._gravity)
        tau1, tau2, *_ = partial_linearization(m, law.ax, law.ay)
        return tau1, tau2, law.alpha1, law.alpha2

    def _track(self, t: float, q: list[float], qd: list[float]) -> Array | None:
        m = measure(self.plan.arm, q, qd, self._data)
        xi, eta = require_reset(self._state)
        out = self._law(t, m, xi, eta)
        if out is None:
            self._fresh = m  # for the hold that acts at once
            self._give_up(t, *self._singularity(float(self.recorded[0])))
            return None
        tau1, tau2, alpha1, alpha2 = out
        self._inputs = (m.thetad, alpha1, alpha2)
        return np.array([tau1, tau2])

    def _singularity(self, g: float) -> tuple[EventKind, str]:
        return EventKind.SINGULARITY, self.guard.singularity(g, self.plan.sign)

    def _hold(self, t: float, q: list[float], qd: list[float]) -> Array:
        m, self._fresh = self._fresh or measure(self.plan.arm, q, qd, self._data), None
        xi, eta = require_reset(self._state)
        self.recorded = (gamma(xi, m.thetad, self.plan.arm.K), xi, eta)
        self._inputs = None  # the compensator is frozen
        tau1, tau2, *_ = partial_linearization(m, *self.guard.hold_acceleration(m.xd, m.yd))
        return np.array([tau1, tau2])

    def _advance(self, h: float) -> None:
        if self._inputs is not None and self._state is not None:
            self._state = compensator_step(
                *self._state, *self._inputs, h, self.compensator_integrator
            )

    # the continuous-time capability (ContinuousLaw): the law inside every integrator stage

    def law_state(self) -> list[float]:
        return list(require_reset(self._state))

    def set_law_state(self, z: list[float]) -> None:
        self._state = (float(z[0]), float(z[1]))

    def law_rates(self, t: float, q: list[float], qd: list[float]) -> tuple[Array, list[float]]:
        """Torques and compensator rates (xi', eta') in the current mode; in hold, or where the
        guard acts inside a stage, the hold law with a frozen compensator."""
        m = measure(self.plan.arm, q, qd, self._data)
        xi, eta = require_reset(self._state)
        out = self._law(t, m, xi, eta) if self._mode == Mode.TRACK else None
        if out is None:
            tau1, tau2, *_ = partial_linearization(m, *self.guard.hold_acceleration(m.xd, m.yd))
            return np.array([tau1, tau2]), [0.0, 0.0]
        tau1, tau2, alpha1, alpha2 = out
        return np.array([tau1, tau2]), [xi_rate(eta, m.thetad, alpha2), alpha1]

    # B runs at once: the same law on arrays, the torques from one batched RNEA

    def _reset_batch(self, q: Array, qd: Array) -> None:
        self._check_initial(kinematics.link_rate(self.plan.arm, qd))
        runs = len(q)
        self._xi, self._eta = np.full(runs, self.xi0), np.full(runs, self.eta0)
        self._batch_inputs: tuple[Array, ...] | None = None
        self._linearization = BatchLinearization(self.plan.arm, runs, self.batch_threads)

    def _step_batch(self, t: float, q: Array, qd: Array) -> tuple[Array, list[tuple[int, str]]]:
        arm, plan, guard = self.plan.arm, self.plan, self.guard
        frame, link = self._linearization.measure(q, qd)
        xi, eta = self._xi, self._eta
        g = gamma(xi, link.thetad, arm.K)
        self.recorded = (g, xi, eta)  # replaced, never changed in place, by the next advance
        tracking = self.modes == Mode.TRACK.code
        ok = np.asarray(guard.gamma_ok(g, plan.sign), dtype=bool)
        gave_up = [(int(run), guard.singularity(float(g[run]), plan.sign))
                   for run in np.flatnonzero(tracking & ~ok)]  # fmt: skip
        track = tracking & ok
        with np.errstate(divide="ignore", invalid="ignore"):  # a run held instead is not used
            law = flat_law(
                self.gains, plan.flat_at(t).T.tolist(), link, xi, eta, g, arm.K, self._gravity
            )
        hold_x, hold_y = guard.hold_acceleration(link.xd, link.yd)
        ax, ay = np.where(track, law.ax, hold_x), np.where(track, law.ay, hold_y)
        tau = self._linearization.torques(q, qd, frame, ax, ay)
        self._batch_inputs = (link.thetad, law.alpha1, law.alpha2, track)
        return tau, gave_up

    def _advance_batch(self, h: float) -> None:
        if self._batch_inputs is None:
            return
        thetad, alpha1, alpha2, track = self._batch_inputs
        with np.errstate(invalid="ignore"):
            xi_next, eta_next = compensator_step(
                self._xi, self._eta, thetad, alpha1, alpha2, h, self.compensator_integrator
            )
        self._xi = np.where(track, xi_next, self._xi)
        self._eta = np.where(track, eta_next, self._eta)
