"""Track a planned motion in closed loop, in one call (Section 5 of the paper).

:func:`track` puts the arm at an initial link state, builds a controller of a kind (or takes one
built already) and runs it on a plant; the CLI's ``passive-arm track`` is a thin layer over it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from passive_arm import kinematics
from passive_arm._numbers import FRACTION, callback, link_state, real
from passive_arm.angles import preferred_turn
from passive_arm.controllers import Controller, make_controller
from passive_arm.controllers.base import ContinuousLaw
from passive_arm.exceptions import (
    IgnoredOptionError,
    InitialStateError,
    InvalidControllerSettingError,
    InvalidTimeStepError,
)
from passive_arm.flat import LinkState
from passive_arm.integrators import Integrator
from passive_arm.plants import Plant
from passive_arm.simulation import TrackingResult, check_steps, simulate, simulate_continuous
from passive_arm.trajectory import Plan, plan_of


def initial_joints(plan: Plan, initial: LinkState) -> tuple[np.ndarray, np.ndarray]:
    """Joint positions and velocities (3,) of the arm at link state ``initial``, plan's branch.

    The point is checked by :func:`~passive_arm.kinematics.solve_point`, which raises its errors
    naming the "initial state"."""
    arm = plan.arm
    qa = kinematics.solve_point(arm, initial.x, initial.y, plan.branch, "initial state").qa
    q, qd, _ = kinematics.joint_motion(
        arm, qa[None], np.array([[initial.xd, initial.yd]]), np.zeros((1, 2)),
        np.array([initial.theta]), np.array([initial.thetad]), np.zeros(1),
    )  # fmt: skip
    q[0, 2] = preferred_turn(float(q[0, 2]), arm.lower_limits[2], arm.upper_limits[2])
    return q[0], qd[0]


def track(
    plan: Plan,
    initial: LinkState | Sequence[float] | None = None,
    controller: str | Controller = "flat",
    control_period: float | None = None,
    *,
    dt: float = 1e-3,
    t_end: float | None = None,
    plant: Plant | None = None,
    integrator: Integrator = "rk4",
    progress: Callable[[float], None] | None = None,
    **options: Any,
) -> TrackingResult:
    """Simulate the tracking of ``plan`` from ``initial`` (default: the plan's start, at rest
    where the plan starts at rest) by ``controller``: a kind of
    :data:`~passive_arm.controllers.CONTROLLERS` (built with ``options``), or a controller
    already built for this plan (reused: its :meth:`~passive_arm.controllers.Controller.reset`
    starts the run).

    ``control_period`` [s] selects the sampled-data loop (:func:`~passive_arm.simulation.simulate`,
    a kind built with that period). Without it a controller with a continuous-time law (the flat
    one) runs in continuous time (the paper's simulations), and the others are sampled at every
    step ``dt`` [s]. ``t_end`` defaults to T, after which the arm is held; ``plant`` to
    Pinocchio's ABA of the plan's arm.
    """
    plan = plan_of(plan)
    callback("progress", progress, FRACTION)
    initial = plan.start if initial is None else link_state("initial state", initial)
    dt = real("dt", dt, "s")
    t_end = plan.duration if t_end is None else real("t_end", t_end, "s")
    control_period = None if control_period is None else real("control_period", control_period, "s")
    if not np.all(np.isfinite(initial.as_array())):
        raise InitialStateError(
            f"the initial state must be finite numbers, got {initial.as_array().tolist()}"
        )
    check_steps(dt, t_end, control_period)
    q0, qd0 = initial_joints(plan, initial)
    stepped = _controller(plan, controller, dt if control_period is None else control_period,
                          options)  # fmt: skip
    if control_period is None and isinstance(stepped, ContinuousLaw):
        return simulate_continuous(
            stepped, q0, qd0, t_end, plant, dt=dt, integrator=integrator, progress=progress
        )
    return simulate(stepped, q0, qd0, t_end, plant, dt=dt, integrator=integrator, progress=progress)


def _controller(
    plan: Plan, controller: str | Controller, period: float, options: dict[str, Any]
) -> Controller:
    """The controller ``track`` runs: one made of a kind, or the given one, checked to be for
    ``plan`` and stepped at ``period`` [s]."""
    if not isinstance(controller, Controller):
        return make_controller(plan, controller, period, **options)
    if options:
        raise IgnoredOptionError(
            ", ".join(sorted(options)), "is for a controller track builds, not a given one"
        )
    if controller.plan is not plan:
        raise InvalidControllerSettingError(
            controller.kind, "plan", controller.plan, "the plan being tracked (build the "
            "controller with make_controller(plan, ...))",
        )  # fmt: skip
    if abs(controller.period - period) > 1e-12 * period:
        raise InvalidTimeStepError(
            f"control period (the given controller steps every {controller.period:g} s)", period
        )
    return controller


def tracking_summary(result: TrackingResult, plan: Plan) -> list[str]:
    """Human-readable lines: CP error at the start, at T and at the end, peak torques, events."""
    duration, end = plan.duration, float(result.t[-1])
    at_plan_end = (
        f"{result.error_at(duration):.3g} m at T = {duration:g} s, " if end >= duration else ""
    )
    lines = [
        f"|CP error| = {result.error_at(0.0):.3g} m at t = 0, {at_plan_end}"
        f"{result.error_at(end):.3g} m at t = {end:g} s"
    ]
    peaks = np.abs(result.tau).max(axis=0)
    when = result.t[np.abs(result.tau).argmax(axis=0)]
    units = ["N m" if kind == "R" else "N" for kind in plan.arm.joint_types[:2]]
    lines += [
        f"peak |tau{k + 1}| = {peaks[k]:.4g} {units[k]} at t = {when[k]:.3f} s" for k in range(2)
    ]
    lines += [f"event at t = {e.time:.3f} s: {e.kind} ({e.detail})" for e in result.events]
    return lines
