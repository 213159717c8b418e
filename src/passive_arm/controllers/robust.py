"""Flat tracking made consistent with a plant that differs from its model.

:class:`RobustController` runs the law of Section 5 (:mod:`passive_arm.controllers.flat`, eqs.
(12), (14)) on a model it keeps up to date, and keeps re-planning the reference from the measured
state so that the model's errors never accumulate into the singularity gamma = 0:

1. boundary values of the compensator with margin: the paper's rest-to-rest plan keeps
   |gamma| >= 0.025 m/s^2 only (at t = 5.96 s, docs/derivations.md D6), while xi reaches about
   10 m/s^2 there; a 1 % error of the base acceleration crosses that margin. Measured: every
   failure of the first prototype (friction, torque limits, 14 of 50 random plants) stopped at
   5.96-6.82 s. The controller therefore plans with the (xi_s, eta_s, xi_g, eta_g) of
   :func:`~passive_arm.optimize.optimize_compensator` (least peak torque with |gamma| >=
   ``margin``), which doubles the margin and lowers the peak torques about threefold;
2. a disturbance observer on the base acceleration (:class:`~.estimators.BaseObserver`);
3. K and the passive friction from the passive-link equation (D1, D9), the mass scale from the
   energy balance (D8); the friction enters the passive row of the partial linearization (D2),
   the mass scale multiplies the torques, K rebuilds the model at the next re-plan;
4. re-planning every ``replan_period`` from the measured state to the plan's goal at the plan's
   end time, with the current compensator: on the plan, the re-plan is the remaining plan itself
   (a degree-7 polynomial restricted to [t, T] meets the same eight boundary conditions);
5. a rescue when gamma still comes within ``rescue_margin`` of zero: the compensator is restarted
   at gamma = sign ``margin`` and the reference re-planned at once from there (event
   ``replan``). Only if no plan exists does the guard hold the arm (event ``singularity``).

After T the arm is held as by the flat controller (event ``end_of_plan``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from passive_arm.controllers.base import (
    DEFAULT_GUARD,
    Array,
    Controller,
    Guard,
    compensator_step,
    measured_joints,
)
from passive_arm.controllers.estimators import (
    BaseObserver,
    Estimates,
    MassScaleEstimator,
    PassiveLinkEstimator,
)
from passive_arm.controllers.flat import DEFAULT_POLES, Gains
from passive_arm.controllers.frictional import frictional_feedback
from passive_arm.events import EventKind, Mode
from passive_arm.exceptions import (
    ControllerStateError,
    InvalidControllerSettingError,
    PassiveArmError,
)
from passive_arm.flat import LinkState
from passive_arm.linearization import Measurement, measure, partial_linearization
from passive_arm.model import Arm
from passive_arm.optimize import optimize_compensator
from passive_arm.planner import plan_motion
from passive_arm.trajectory import Plan

CompensatorChoice = Literal["torque", "margin", "plan"]
GOAL_STEPS: tuple[tuple[float, float], ...] = (
    (2.0, 0.0), (1.0, -0.5), (1.0, 0.5), (4.0, 0.0), (0.5, 0.0), (2.0, -0.5), (2.0, 0.5),
)  # fmt: skip
"""Goal-value steps (factor on gamma_g, offset on eta_g [m/s^3]) a thin re-plan tries."""
CONFIDENCE = 3.0
"""An estimate is used once it lies this many standard errors away from its prior."""
THIN = 0.8
"""A re-plan whose min |gamma| is below THIN times the margin tries other goal values."""
QDD3_TIME_CONSTANT = 0.02
"""Low-pass time constant [s] of the predicted passive acceleration in D9's delta': unfiltered,
the one-sample loop through delta' grew a two-sample oscillation (measured at gamma ~ 0.15)."""
COMPENSATOR_CHOICES: tuple[str, ...] = ("torque", "margin", "plan")


class RobustController(Controller):
    """The flat law with estimation, disturbance observer and re-planning (module docstring).

    Options: ``poles`` [1/s] of the CP error dynamics; ``guard`` the last-resort hold;
    ``compensator`` how the boundary values (xi, eta) are chosen: ``"torque"`` (least peak torque
    with min |gamma| >= ``margin`` [m/s^2]), ``"margin"`` (largest min |gamma|) or ``"plan"``
    (the plan's own); ``observer_bandwidth`` [rad/s] of the base observer (None: none);
    ``estimate_link`` (K and passive friction), ``estimate_mass`` (mass scale);
    ``replan_period`` [s] (None: only at t = 0) and ``replan_stop`` [s]: no periodic re-plan in
    the last seconds before T; ``estimation_window`` [s] per regression row and the forgetting
    factors per row; ``rescue_margin`` [m/s^2]: sign gamma below it restarts the compensator.
    """

    kind = "robust"

    def __init__(
        self,
        plan: Plan,
        period: float = 1e-3,
        poles: Sequence[float] = DEFAULT_POLES,
        guard: Guard = DEFAULT_GUARD,
        compensator: CompensatorChoice = "torque",
        margin: float = 0.05,
        observer_bandwidth: float | None = 30.0,
        estimate_link: bool = True,
        estimate_mass: bool = True,
        replan_period: float | None = 0.1,
        replan_stop: float = 1.0,
        estimation_window: float = 0.02,
        forgetting: float = 0.995,
        mass_forgetting: float = 0.98,
        rescue_margin: float = 0.01,
    ) -> None:
        super().__init__(plan, period)
        self._check(locals())
        self.gains = Gains.from_poles(poles)
        self.guard, self.margin, self.rescue_margin = guard, float(margin), float(rescue_margin)
        self.bandwidth = observer_bandwidth
        self.estimate_link, self.estimate_mass = estimate_link, estimate_mass
        self.replan_every = None if replan_period is None else max(1, round(replan_period / period))
        self.replan_stop = float(replan_stop)
        self.window = max(1, round(estimation_window / period))
        self.forgetting, self.mass_forgetting = float(forgetting), float(mass_forgetting)
        self.boundary = boundary_values(plan, compensator, margin)
        self._state: tuple[float, float] | None = None
        self._qdd3_gain = min(1.0, period / QDD3_TIME_CONSTANT)

    def _check(self, options: dict[str, object]) -> None:
        """Refuse option values the controller cannot use, naming the option."""

        def bad(name: str, requirement: str) -> InvalidControllerSettingError:
            return InvalidControllerSettingError(self.kind, name, options[name], requirement)

        if options["compensator"] not in COMPENSATOR_CHOICES:
            raise bad("compensator", "one of " + ", ".join(map(repr, COMPENSATOR_CHOICES)))
        positive = ["margin", "replan_stop", "estimation_window", "rescue_margin"]
        positive += [n for n in ("observer_bandwidth", "replan_period") if options[n] is not None]
        for name in positive:
            value = options[name]
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise bad(name, "a positive number" + (" or None" if name in (
                    "observer_bandwidth", "replan_period") else ""))  # fmt: skip
        for name in ("forgetting", "mass_forgetting"):
            value = options[name]
            if not (isinstance(value, (int, float)) and 0.0 < value <= 1.0):
                raise bad(name, "a number in (0, 1]")
        if not options["rescue_margin"] < options["margin"]:  # type: ignore[operator]
            raise bad("rescue_margin", f"smaller than margin = {options['margin']}")

    @property
    def compensator(self) -> tuple[float, float] | None:
        return self._state

    @property
    def estimates(self) -> Estimates:
        """The plant as currently estimated (the nominal values before any data)."""
        scale = self._mass.scale if self.estimate_mass else 1.0
        return Estimates(self._K_hat, scale * self._friction, scale)

    @property
    def reference(self) -> tuple[float, Plan]:
        """The reference being tracked and the time [s] it started at."""
        return self._t_ref, self._reference

    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        """Start from the measured state: nominal model, fresh estimators, compensator at the
        chosen start values; the first update re-plans from the measured state."""
        measured_joints(q, qd)
        arm, h = self.plan.arm, self.period
        self._use(arm)
        self._reference, self._t_ref = self.plan, 0.0
        self._state = self.boundary[0], self.boundary[1]
        self._goal = self.boundary[2], self.boundary[3]
        self._K_hat, self._friction, self._k, self._qdd3 = arm.K, 0.0, 0, 0.0
        self._gravity = (float(arm.gravity[0]), float(arm.gravity[1]))
        omega3 = float(arm.twists[2].omega)
        self._link = PassiveLinkEstimator(
            arm.K, arm.m3 * arm.d3, omega3, self._gravity, h, self.window, self.forgetting
        )
        self._mass = MassScaleEstimator(h, self.window, self.mass_forgetting)
        self._observer = None if self.bandwidth is None else BaseObserver(self.bandwidth, h)
        self.events.clear()
        self._mode = Mode.TRACK

    def _use(self, arm: Arm) -> None:
        """Make ``arm`` the controller's model (kinematics, CP, linearization)."""
        self._arm, self._data = arm, arm.model.createData()

    def update(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        q_f, qd_f = measured_joints(q, qd)
        if self._state is None:
            raise ControllerStateError("call reset(q, qd) with the measured state before update")
        if self._mode == Mode.TRACK and t >= self.plan.duration - 1e-12:
            self._mode = Mode.HOLD
            self._event(t, EventKind.END_OF_PLAN, "plan finished: holding the arm at rest")
        m = measure(self._arm, q_f, qd_f, self._data)
        c, s = math.cos(m.theta), math.sin(m.theta)
        dx, dy = self._observe(m, q_f, qd_f, c, s)
        model = self._arm
        if self._mode == Mode.TRACK and self._replan_due(t):
            self._replan(t, m, self._state)
        if self._mode == Mode.TRACK:
            self._guard(t, m, self._state)
        if self._arm is not model:  # a re-plan adopted the estimated K
            m = measure(self._arm, q_f, qd_f, self._data)
        xi, eta = self._state
        if self._mode == Mode.HOLD:
            ax, ay = self.guard.hold_acceleration(m.xd, m.yd)
            alpha1 = alpha2 = 0.0
        else:
            desired = self._reference.flat_at(t - self._t_ref).T.tolist()
            ax, ay, alpha1, alpha2, _ = frictional_feedback(
                self.gains, desired, (m.x, m.y, m.theta, m.xd, m.yd, m.thetad), c, s, (xi, eta),
                self._arm.K, self._friction_term(qd_f[2]), self._gravity,
            )  # fmt: skip
            self._state = compensator_step(xi, eta, m.thetad, alpha1, alpha2, self.period)
        ax, ay = ax - dx, ay - dy
        if self._observer is not None:
            self._observer.predict(ax, ay)
        return self._torques(m, qd_f, ax, ay)

    def _observe(
        self, m: Measurement, q: list[float], qd: list[float], c: float, s: float
    ) -> tuple[float, float]:
        """Feed the estimators one sample; the base observer's disturbance estimate [m/s^2]."""
        self._k += 1
        if self.estimate_link:
            self._link.add(m.thetad, q[2], m.xd, m.yd, c, s)
        if self.estimate_mass:
            energy = float(self._data.kinetic_energy + self._data.potential_energy)
            self._mass.add(energy, qd, self._friction)
        if self._observer is None:
            return 0.0, 0.0
        return self._observer.correct(m.xd, m.yd)

    def _torques(self, m: Measurement, qd: list[float], ax: float, ay: float) -> Array:
        """Partial linearization (D2) for base acceleration (ax, ay) with the estimated friction
        in the passive row, h3 + b qd3 (D9), times the estimated mass scale (D8)."""
        if self._friction:
            m = m._replace(h3=m.h3 + self._friction * qd[2])
        tau1, tau2, _, _, qdd3 = partial_linearization(m, ax, ay)
        self._qdd3 += self._qdd3_gain * (qdd3 - self._qdd3)
        if self.estimate_mass:
            scale = self._mass.scale
            tau1, tau2 = scale * tau1, scale * tau2
            self._mass.applied(qd, tau1, tau2)
        return np.array((tau1, tau2))

    def _friction_term(self, qd3: float) -> tuple[float, float]:
        """D9's delta = -omega3 b qd3 / (m3 d3) [m/s^2] and its rate from the last predicted
        passive acceleration (zero without a friction estimate)."""
        if not self._friction:
            return 0.0, 0.0
        arm = self.plan.arm
        k = -float(arm.twists[2].omega) * self._friction / (arm.m3 * arm.d3)
        return k * qd3, k * self._qdd3

    def _replan_due(self, t: float) -> bool:
        if self._k == 1:
            return True
        every = self.replan_every
        late = t >= self.plan.duration - self.replan_stop - 1e-9
        return every is not None and (self._k - 1) % every == 0 and not late

    def _replan(self, t: float, m: Measurement, compensator: tuple[float, float]) -> bool:
        """A new reference from the measured link state and ``compensator`` (xi, eta) to the
        plan's goal at the plan's end time, on the model with the estimated K; True if made.

        The goal values (xi_g, eta_g) are the last ones used; if the plan from them keeps
        |gamma| below :data:`THIN` times ``margin``, the goal values :data:`GOAL_STEPS` away are
        tried and the first that restores the margin (else the widest) is kept for the later
        re-plans. A plan that cannot be made (singular, out of reach) keeps the reference.
        """
        arm = self._estimated_arm()
        start = LinkState(m.x, m.y, m.theta, m.xd, m.yd, m.thetad)
        best: Plan | None = None
        for goal in self._goal_candidates():
            plan = self._plan_from(arm, start, t, compensator, goal)
            if plan is not None and (best is None or _margin(plan) > _margin(best)):
                best, self._goal = plan, goal
            if best is not None and _margin(best) >= THIN * self.margin:
                break
        if best is None:
            return False
        if arm is not self._arm:
            self._use(arm)
        self._reference, self._t_ref, self._state = best, t, compensator
        return True

    def _goal_candidates(self) -> Iterator[tuple[float, float]]:
        """The current goal values, then those steps of :data:`GOAL_STEPS` away: gamma_g times
        a factor, eta_g plus an offset [m/s^3] (xi_g - gamma_g = K thetad_g^2 is kept)."""
        xi_g, eta_g = self._goal
        yield xi_g, eta_g
        offset = xi_g - self._arm.K * self.plan.goal.thetad**2
        gamma_g = xi_g - offset
        for factor, shift in GOAL_STEPS:
            yield offset + factor * gamma_g, eta_g + shift

    def _plan_from(
        self,
        arm: Arm,
        start: LinkState,
        t: float,
        compensator: tuple[float, float],
        goal: tuple[float, float],
    ) -> Plan | None:
        """The plan from ``start`` at time t [s] to the goal, or None if there is none."""
        try:
            plan = plan_motion(
                arm, start, self.plan.goal, self.plan.duration - t, (compensator[0], goal[0]),
                (compensator[1], goal[1]), self.plan.branch, self.guard.gamma_threshold,
            )  # fmt: skip
        except PassiveArmError:
            return None
        return plan if plan.sign == self.plan.sign else None

    def _estimated_arm(self) -> Arm:
        """The model with the K estimate, and the friction estimate, each adopted while it lies
        :data:`CONFIDENCE` standard errors away from its prior (the nominal K, no friction) and
        the prior used otherwise. Measured: with a looser test (half the estimate) a b ten times
        too large, from the first five rows under noise, was adopted and the run fell into
        gamma ~ 0. The current model is kept while K has not moved by 1e-4 of itself."""
        if not self.estimate_link:
            return self._arm
        nominal = self.plan.arm
        K, friction, K_error, friction_error = self._link.solve()
        self._friction = friction if friction > CONFIDENCE * friction_error else 0.0
        if not (abs(K - nominal.K) > CONFIDENCE * K_error and 0.5 < K / nominal.K < 1.5):
            K = nominal.K
        self._K_hat = K
        if abs(K - self._arm.K) <= 1e-4 * nominal.K:
            return self._arm
        return nominal.perturbed(1.0, K / nominal.K)

    def _guard(self, t: float, m: Measurement, compensator: tuple[float, float]) -> None:
        """Rescue, then hold: restart the compensator with margin once sign gamma falls below
        ``rescue_margin``; hold (event ``singularity``) only if no new plan can be made."""
        xi = compensator[0]
        sign, K = self.plan.sign, self._arm.K
        gamma = xi - K * m.thetad * m.thetad
        if gamma * sign >= self.rescue_margin:
            return
        for restart in (self.margin, 2.0 * self.margin, 4.0 * self.margin):
            fresh = (K * m.thetad * m.thetad + sign * restart, 0.0)
            if self._replan(t, m, fresh):
                self._event(
                    t, EventKind.REPLAN,
                    f"gamma = {gamma:.3g} m/s^2 came within {self.rescue_margin:g} of the "
                    f"singularity: compensator restarted at gamma = {sign * restart:.3g}",
                )  # fmt: skip
                return
        if not self.guard.gamma_ok(gamma, sign):
            self._mode = Mode.HOLD
            self._event(
                t, EventKind.SINGULARITY,
                f"gamma = {gamma:.3g} m/s^2 reached the singularity and no plan from here "
                "exists: switched to hold",
            )  # fmt: skip


def _margin(plan: Plan) -> float:
    return abs(plan.min_gamma[1])


def boundary_values(
    plan: Plan, choice: CompensatorChoice, margin: float
) -> tuple[float, float, float, float]:
    """(xi_s, eta_s, xi_g, eta_g) for the plan's start, goal and duration: the plan's own, or
    those of :func:`~passive_arm.optimize.optimize_compensator` with objective ``choice``
    (the plan's own if that finds no plan with |gamma| >= ``margin`` [m/s^2])."""
    own = (plan.xi[0], plan.eta[0], plan.xi[1], plan.eta[1])
    if choice == "plan":
        return own
    try:
        best = optimize_compensator(
            plan.arm, plan.start, plan.goal, plan.duration, plan.xi, plan.eta, choice, margin,
            plan.branch,
        ).plan  # fmt: skip
    except PassiveArmError:
        return own
    if abs(best.min_gamma[1]) <= abs(plan.min_gamma[1]):
        return own
    return best.xi[0], best.eta[0], best.xi[1], best.eta[1]
