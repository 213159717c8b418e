"""Flat tracking made consistent with a plant that differs from its model.

:class:`RobustController` runs the flat law of Section 5 (eqs. (12), (14), docs/derivations.md
D7) on a model it keeps up to date, and re-plans its reference from the measured state so that
model errors never accumulate into the singularity gamma = 0:

1. compensator boundary values with margin (:mod:`~.replanning`): the paper's plan keeps
   |gamma| >= 0.025 m/s^2 only, and without a margin the runs that failed stopped in that spin;
2. a disturbance observer on the base acceleration (:class:`~.estimators.BaseObserver`);
3. K and the passive friction b from the integral passive-link equation (D1 with D9's
   omega3 sign), the mass scale from the energy balance (D8). The friction enters the passive
   row of the partial linearization (D2) and the law itself (:mod:`~.law`, delta: with friction
   the CP also accelerates across the link), the mass scale multiplies the torques, K rebuilds
   the model at the next re-plan;
4. re-planning every ``replan_period`` to the plan's goal at the plan's end time, from the
   measured state and the current compensator;
5. a rescue instead of a stop when gamma still comes near zero (:meth:`RobustController._guard`).

Measured on the paper's case (1 kHz, RK4 1 ms, T = 10 s): the README's scenario table and Monte
Carlo study; with 2-4 only (the plan's own compensator values, no friction in the law) 14 of 50
random plants failed, with peak torques up to 1080 N m. After T the arm is held as by the flat
controller (event ``end_of_plan``).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence

import numpy as np

from passive_arm.controllers.base import (
    DEFAULT_GUARD,
    END_TOLERANCE,
    Array,
    Guard,
    compensator_step,
    require_reset,
)
from passive_arm.controllers.estimators import (
    BaseObserver,
    Estimates,
    MassScaleEstimator,
    PassiveLinkEstimator,
)
from passive_arm.controllers.flat import FlatFamily, check_guard
from passive_arm.controllers.gains import DEFAULT_POLES, Gains
from passive_arm.controllers.law import LinkMeasurement, flat_law
from passive_arm.controllers.replan_worker import (
    InlineService,
    ProcessService,
    ReplanService,
    Request,
)
from passive_arm.controllers.replanning import (
    DEFAULT_MARGIN,
    Boundary,
    CompensatorChoice,
    Replan,
    Replanner,
    boundary_values,
)
from passive_arm.controllers.robust_options import check_options
from passive_arm.controllers.safety import SafetyLimits
from passive_arm.controllers.sensing import Measurements
from passive_arm.events import EventKind, Mode
from passive_arm.exceptions import InvalidControllerSettingError
from passive_arm.flat import LinkState, gamma
from passive_arm.linearization import Measurement, measure, partial_linearization
from passive_arm.model import Arm
from passive_arm.plants.base import COULOMB_SPEED
from passive_arm.plants.errors import perturbed, smallest_K_scale
from passive_arm.trajectory import Plan

CONFIDENCE = 3.0
"""An estimate is used once it lies this many standard errors away from its prior."""
SMALLEST_DELTA = 1e-3
"""The passive friction's share of the CP acceleration [m/s^2] (b qd3 + f)/(m3 d3) per unit rate
below which an estimate is not used: on noise-free runs the regression's standard errors shrink
until a friction of 5e-5 N m passed the confidence test on the exact plant (measured)."""
RETRY_PERIODS = 10
"""Periods between two rescue attempts while no plan from the measured state exists."""


class RobustController(FlatFamily):
    """The flat law with estimation, disturbance observer and re-planning (module docstring).

    Options, with what decided the defaults (paper's case, 1 kHz):

    * ``poles`` [1/s], ``guard``: the CP error dynamics and the gamma threshold / hold law, as for
      the flat controller;
    * ``compensator``, ``margin`` [m/s^2]: boundary values (xi, eta) with the least peak torque
      at min |gamma| >= margin (``"torque"``), the largest min |gamma| (``"margin"``), the
      plan's (``"plan"``), or values found already (another controller's ``boundary``: the
      optimization is the costly part of building one). At 0.05 the peaks are 55 and 14 N m,
      within 80 % of the paper's plan's; at 0.07 joint 2 needs more than that and the
      torque-limited run failed;
    * ``observer_bandwidth`` [rad/s] (None: no observer), ``replan_period`` [s] (None: at t = 0
      only), ``replan_stop`` [s] (no re-plan that close to T), ``forgetting``,
      ``mass_forgetting`` (per regression row): re-planning every 0.05 s or 0.2 s made the
      friction case diverge;
    * ``replan_delay`` (periods), ``replan_worker``: each periodic re-plan adopted that many
      periods after the state it starts from was measured, computed meanwhile in a worker
      process with ``replan_worker=True`` (:mod:`~.replan_worker`: the update calls then meet a
      1 ms deadline; the rescue re-plans stay in the update call). 0: computed and adopted in
      the update call that asks for it;
    * ``estimate_link`` (K, friction), ``estimate_mass``; ``estimation_window`` [s] per
      regression row (0.1 s: see :mod:`~.estimators`);
    * ``rescue_margin`` [m/s^2]: sign gamma below it restarts the compensator (between the
      guard's 1e-3 and ``margin``; not reached on 200 random plants);
    * ``torque_limits`` (|tau1|, |tau2|) [N m or N]: the actuators' limits, which the controller
      then respects and its energy balance uses (clipped torques would bias the mass estimate).

    Building the controller runs the compensator optimization once (about 1 s).
    """

    kind = "robust"

    def __init__(
        self,
        plan: Plan,
        period: float = 1e-3,
        *,
        poles: Sequence[float] = DEFAULT_POLES,
        guard: Guard = DEFAULT_GUARD,
        compensator: CompensatorChoice | Boundary = "torque",
        margin: float | None = None,
        observer_bandwidth: float | None = 30.0,
        estimate_link: bool = True,
        estimate_mass: bool = True,
        replan_period: float | None = 0.1,
        replan_stop: float = 1.0,
        replan_delay: int = 0,
        replan_worker: bool = False,
        estimation_window: float = 0.1,
        forgetting: float = 0.995,
        mass_forgetting: float = 0.98,
        rescue_margin: float = 0.01,
        torque_limits: Sequence[float] | None = None,
        measurements: Measurements = "state",
        latency: int = 0,
        safety: SafetyLimits | bool | None = None,
        velocity_noise: float | None = None,
    ) -> None:
        super().__init__(plan, period, measurements, latency, safety, velocity_noise)
        wanted = DEFAULT_MARGIN if margin is None else margin
        check_options(self.kind, self.period, plan.duration, {**locals(), "margin": wanted})
        self.gains = Gains.from_poles(poles)
        self.guard = check_guard(guard)
        self.margin, self.rescue_margin = float(wanted), float(rescue_margin)
        self.bandwidth = observer_bandwidth
        self.estimate_link, self.estimate_mass = estimate_link, estimate_mass
        self.replan_every = None if replan_period is None else max(1, round(replan_period / period))
        self.replan_stop = float(replan_stop)
        self.replan_delay = int(replan_delay)
        self._service: ReplanService | None = None
        if self.replan_delay:
            service = ProcessService if replan_worker else InlineService
            self._service = service(plan, self.replan_delay)
        self.window = max(1, round(estimation_window / period))
        self.forgetting, self.mass_forgetting = float(forgetting), float(mass_forgetting)
        self.torque_limits = None if torque_limits is None else tuple(map(float, torque_limits))
        if isinstance(compensator, Boundary):
            self.boundary = compensator  # values found already (e.g. another controller's)
        else:
            self.boundary = boundary_values(plan, compensator, self.margin)
        kept = self.boundary.margin
        chosen = compensator not in ("plan",) and not isinstance(compensator, Boundary)
        if margin is not None and chosen and kept < self.margin * (1.0 - 1e-6):
            raise InvalidControllerSettingError(
                self.kind, "margin", margin,
                f"a min |gamma| the plan's start, goal and duration allow (the compensator "
                f"values found keep {kept:.4g} m/s^2)",
            )  # fmt: skip

    @property
    def estimates(self) -> Estimates:
        """The plant as currently estimated (the nominal values before any data)."""
        scale = self._mass.scale if self.estimate_mass else 1.0
        return Estimates(self._K_hat, scale * self._friction, scale * self._dry, scale)

    @property
    def reference(self) -> tuple[float, Plan | Replan]:
        """The time [s] the reference being tracked started at, and the reference (the plan,
        or the last re-plan)."""
        return self._t_ref, self._reference

    def _reset(self, q: list[float], qd: list[float]) -> None:
        """Start from the measured state: nominal model, fresh estimators, compensator at the
        chosen start values; the first update re-plans from the measured state."""
        arm, h = self.plan.arm, self.period
        self._use(arm)
        self._reference: Plan | Replan = self.plan
        self._t_ref = 0.0
        self._state = self.boundary[0], self.boundary[1]
        goal = self.boundary[2], self.boundary[3]
        self._replanner = Replanner(self.plan, goal, self.margin, self.guard.gamma_threshold)
        self._K_hat, self._friction, self._dry, self._k = arm.K, 0.0, 0.0, 0
        self._next_rescue = 0
        self._inputs: tuple[float, float, float] | None = None
        self._link = PassiveLinkEstimator(
            arm.K, arm.m3 * arm.d3, float(arm.twists[2].omega), self._gravity, h, self.window,
            self.forgetting,
        )  # fmt: skip
        self._mass = MassScaleEstimator(h, self.window, self.mass_forgetting)
        self._observer = None if self.bandwidth is None else BaseObserver(self.bandwidth, h)
        self._scale = 1.0
        """The K scale of the model the deferred re-plans adopted last (the worker's models are
        cached by it: a scale read back from the model's K differs in its last bits)."""
        self._asked: tuple[float, Arm | None] | None = None
        """The K scale a request was made on and its model, None until built (in the next
        period, which has no request: the two costs split between two update calls)."""
        if self._service is not None:
            self._service.reset(goal, self.margin, self.guard.gamma_threshold)
            m = measure(self._arm, q, qd, self._data)
            self._ask(0.0, m, self._state)
            self._adopt(self.replan_delay)  # the first plan before the first period

    def _use(self, arm: Arm) -> None:
        """Make ``arm`` the controller's model (kinematics, CP, linearization)."""
        self._arm, self._data = arm, arm.model.createData()

    def _track(self, t: float, q: list[float], qd: list[float]) -> Array:
        return self._step(t, q, qd)

    def _hold(self, t: float, q: list[float], qd: list[float]) -> Array:
        return self._step(t, q, qd)

    def _step(self, t: float, q: list[float], qd: list[float]) -> Array:
        """One period in any mode: the estimators fed, a re-plan when due, the rescue guard
        (which may hold the arm and later track again), then the law or the hold."""
        if self._service is not None:
            self._adopt(self._k + 1)
        state = require_reset(self._state)
        ended = t >= self.plan.duration - END_TOLERANCE
        m = measure(self._arm, q, qd, self._data)
        c, s = math.cos(m.theta), math.sin(m.theta)
        dx, dy = self._observe(m, q, qd, c, s)
        model = self._arm
        if self._mode == Mode.TRACK and self._replan_due(t):
            if self._service is None:
                self._replan(t, m, state)
            elif not self._service.busy:
                self._ask(t, m, state)
        if not ended:
            self._guard(t, m)
        if self._arm is not model:  # a re-plan adopted the estimated K
            m = measure(self._arm, q, qd, self._data)
        xi, eta = require_reset(self._state)  # read again: a re-plan may have set it anew
        g = gamma(xi, m.thetad, self._arm.K)
        self.recorded = (g, xi, eta)
        self._inputs = None
        if self._mode == Mode.HOLD:
            ax, ay = self.guard.hold_acceleration(m.xd, m.yd)
        else:
            desired = self._reference.flat_at(t - self._t_ref).T.tolist()
            link = LinkMeasurement(m.x, m.y, c, s, m.xd, m.yd, m.thetad)
            law = flat_law(
                self.gains, desired, link, xi, eta, g, self._arm.K, self._gravity,
                self._friction_term(qd[2]),
            )  # fmt: skip
            ax, ay = law.ax, law.ay
            self._inputs = (m.thetad, law.alpha1, law.alpha2)
        ax, ay = ax - dx, ay - dy
        if self._observer is not None:
            self._observer.predict(ax, ay)
        return self._torques(m, qd, ax, ay)

    def _advance(self, h: float) -> None:
        if self._inputs is not None and self._state is not None:
            self._state = compensator_step(*self._state, *self._inputs, h)

    def _observe(
        self, m: Measurement, q: list[float], qd: list[float], c: float, s: float
    ) -> tuple[float, float]:
        """Feed the estimators one sample; the base observer's disturbance estimate [m/s^2]."""
        self._k += 1
        if self.estimate_link:
            self._link.add(m.thetad, q[2], m.xd, m.yd, c, s, qd[2])
        if self.estimate_mass:
            energy = float(self._data.kinetic_energy + self._data.potential_energy)
            self._mass.add(energy, qd, self._friction)
        if self._observer is None:
            return 0.0, 0.0
        return self._observer.correct(m.xd, m.yd)

    def _torques(self, m: Measurement, qd: list[float], ax: float, ay: float) -> Array:
        """Partial linearization (D2) for base acceleration (ax, ay) with the estimated friction
        in the passive row, h3 + b qd3 + f tanh(qd3 / v_s) (D9, D12), times the estimated mass
        scale (D8), within the torque limits if given."""
        if self._friction or self._dry:
            loss = self._friction * qd[2] + self._dry * math.tanh(qd[2] / COULOMB_SPEED)
            m = m._replace(h3=m.h3 + loss)
        tau1, tau2, *_ = partial_linearization(m, ax, ay)
        if self.estimate_mass:
            tau1, tau2 = self._mass.scale * tau1, self._mass.scale * tau2
        if self.torque_limits is not None:
            limit1, limit2 = self.torque_limits
            tau1, tau2 = min(max(tau1, -limit1), limit1), min(max(tau2, -limit2), limit2)
        if self.estimate_mass:
            self._mass.applied(qd, tau1, tau2)
        return np.array((tau1, tau2))

    def _friction_term(self, qd3: float) -> tuple[float, float]:
        """D11's delta = -omega3 (b qd3 + f tanh(qd3 / v_s)) / (m3 d3) [m/s^2] (D14: the dry
        friction too), and a zero rate: delta' needs the passive acceleration, and taking it
        from the linearization's prediction at the last sample closed a loop that diverged on
        the UR5 (passive damping 0.001: 1.8 mm at T without the rate, a speed-limit stop at
        1.4 s with it; on rrr with 0.01 the rate gave 2.3 mm instead of 5.2 mm); the dry part's
        rate, a near step at each reversal, broke the law outright. Zero without an estimate."""
        if not (self._friction or self._dry):
            return 0.0, 0.0
        arm = self.plan.arm
        k = -float(arm.twists[2].omega) / (arm.m3 * arm.d3)
        return k * (self._friction * qd3 + self._dry * math.tanh(qd3 / COULOMB_SPEED)), 0.0

    def _replan_due(self, t: float) -> bool:
        """At the first sample (before it with a delay: :meth:`_reset`), then every
        ``replan_period`` until ``replan_stop`` before T."""
        if self._k == 1:
            return self._service is None
        every = self.replan_every
        late = t >= self.plan.duration - self.replan_stop - 1e-9
        return every is not None and (self._k - 1) % every == 0 and not late

    def _replan(self, t: float, m: Measurement, compensator: tuple[float, float]) -> bool:
        """A new reference from the measured link state and ``compensator`` (xi, eta), on the
        model with the estimated K (:class:`~.replanning.Replanner`); True if one was made, the
        current reference kept otherwise."""
        new = self._estimated_scale()
        arm = self._arm if new is None else perturbed(self.plan.arm, 1.0, new)
        start = LinkState(m.x, m.y, m.theta, m.xd, m.yd, m.thetad)
        plan = self._replanner.best(arm, start, t, compensator)
        if plan is None:
            return False
        if new is not None:
            self._use(arm)
            self._scale = new  # what a deferred request asks on next (a rescue's model)
        self._reference, self._t_ref, self._state = plan, t, compensator
        return True

    def _ask(self, t: float, m: Measurement, compensator: tuple[float, float]) -> None:
        """Ask the service for a re-plan from the measured link state on the model with the
        estimated K (its estimate taken now, the model adopted with the plan)."""
        assert self._service is not None
        new = self._estimated_scale()
        start = LinkState(m.x, m.y, m.theta, m.xd, m.yd, m.thetad)
        scale = self._scale if new is None else new
        self._service.request(Request(self._k, t, start, compensator, scale))
        self._asked = (scale, self._arm if new is None else None)

    def _adopt(self, period: int) -> None:
        """Adopt the re-plan due at ``period`` (numbered as the updates, from 1), if any, with
        its model and reference, the running compensator kept (:mod:`~.replan_worker`); before
        it is due, build the model with the K estimate it was asked on. One found while
        holding, or older than the reference (a rescue's), is dropped."""
        assert self._service is not None
        due = self._service.due(period)
        if due is None:
            if self._asked is not None and self._asked[1] is None:  # the period after the ask
                self._asked = (self._asked[0], perturbed(self.plan.arm, 1.0, self._asked[0]))
            return
        request, plan = due
        asked, self._asked = self._asked, None
        if asked is None or plan is None or self._mode != Mode.TRACK or request.t < self._t_ref:
            return
        scale, arm = asked
        if arm is None:
            arm = perturbed(self.plan.arm, 1.0, scale)
        if arm is not self._arm:
            self._use(arm)
        self._scale = scale
        self._reference, self._t_ref = plan, request.t

    def close(self) -> None:
        """Stop the re-planning worker process, if any (also when the controller is collected)."""
        if self._service is not None:
            self._service.close()

    def copy_for_run(self) -> RobustController:
        """An independent copy for another run, with its own re-planning service."""
        twin = super().copy_for_run()
        assert isinstance(twin, RobustController)
        twin._service = copy.deepcopy(self._service)
        return twin

    def _estimated_scale(self) -> float | None:
        """The K scale of the model with the K estimate, None to keep the current model; the
        K estimate, and the friction estimate, each adopted while it lies
        :data:`CONFIDENCE` standard errors away from its prior (the nominal K, no friction) and
        the prior used otherwise. Measured: with a looser test (half the estimate) a b ten times
        too large, from the first five rows under noise, was adopted and the run fell into
        gamma ~ 0. The current model is kept while K has not moved by 1e-4 of itself. A K that no
        rigid link has (K <= d3, the centre of mass's distance: I3 would be negative) is not
        adopted: measured, velocity noise of 0.035 rad/s led the estimate to K x0.68 on the 3R
        arm, whose model then could not be built."""
        if not self.estimate_link:
            return None
        nominal = self.plan.arm
        found = self._link.estimate()
        K, K_error = found.K, found.K_error
        beta = max(CONFIDENCE * found.beta_error, SMALLEST_DELTA)
        phi = max(CONFIDENCE * found.phi_error, SMALLEST_DELTA)
        self._friction = found.damping if found.beta > beta else 0.0
        self._dry = found.friction if found.phi > phi else 0.0
        confident = abs(K - nominal.K) > CONFIDENCE * K_error
        scale = K / nominal.K
        if not (confident and 0.5 < scale < 1.5 and scale > smallest_K_scale(nominal)):
            K = nominal.K
        self._K_hat = K
        if abs(K - self._arm.K) <= 1e-4 * nominal.K:
            return None
        return K / nominal.K

    def _guard(self, t: float, m: Measurement) -> None:
        """Rescue instead of a stop: once sign gamma falls below ``rescue_margin``, restart the
        compensator at gamma = sign ``margin`` (then 2 and 4 times it) and re-plan at once
        (event ``replan``). Where no plan exists, track on while the guard allows it, else brake
        the base (mode hold, compensator frozen), retrying every :data:`RETRY_PERIODS` periods:
        the controller never gives up before T."""
        xi = require_reset(self._state)[0]
        sign, K = self.plan.sign, self._arm.K
        g = gamma(xi, m.thetad, K)
        tracking = self._mode == Mode.TRACK
        if tracking and g * sign >= self.rescue_margin:
            return
        if self._k >= self._next_rescue:
            for restart in (self.margin, 2.0 * self.margin, 4.0 * self.margin):
                if self._replan(t, m, (K * m.thetad * m.thetad + sign * restart, 0.0)):
                    self._switch(
                        t, Mode.TRACK, EventKind.REPLAN,
                        f"gamma = {g:.3g} m/s^2 came within {self.rescue_margin:g} of the "
                        f"singularity: compensator restarted at gamma = {sign * restart:.3g}",
                    )  # fmt: skip
                    return
            self._next_rescue = self._k + RETRY_PERIODS
        if tracking and not self.guard.gamma_ok(g, sign):
            detail = self.guard.singularity(g, sign).replace(": switched to hold", "")
            self._switch(
                t, Mode.HOLD, EventKind.REPLAN,
                f"{detail}, and no plan from here exists: braking the base, re-planning every "
                f"{RETRY_PERIODS} periods",
            )  # fmt: skip
