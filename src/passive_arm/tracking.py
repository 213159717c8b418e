"""Track a planned motion in closed loop, in one call (Section 5 of the paper).

:func:`track` puts the arm at an initial link state, builds the
:class:`~passive_arm.controller.FlatTrackingController` with gains from poles and runs
:func:`~passive_arm.simulation.simulate`; the CLI's ``passive-arm track`` is a thin layer over it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np

from passive_arm import kinematics
from passive_arm.angles import preferred_turn
from passive_arm.controller import DEFAULT_POLES, FlatTrackingController, Gains
from passive_arm.exceptions import InitialStateError
from passive_arm.flat import LinkState, gamma
from passive_arm.simulation import Integrator, Plant, TrackingResult, check_steps, simulate
from passive_arm.trajectory import Plan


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
    initial: LinkState | None = None,
    xi0: float | None = None,
    eta0: float = 0.0,
    poles: Sequence[float] = DEFAULT_POLES,
    dt: float = 1e-3,
    control_period: float | None = None,
    t_end: float | None = None,
    integrator: Integrator = "rk4",
    compensator_integrator: Literal["rk4", "euler"] = "rk4",
    plant: Plant | None = None,
    gamma_threshold: float = 1e-3,
    progress: Callable[[float], None] | None = None,
) -> TrackingResult:
    """Simulate the tracking of ``plan`` from ``initial`` (default: the plan's start).

    ``xi0`` defaults to the plan's xi_s, ``eta0`` to 0; ``poles`` [1/s] set the CP error dynamics
    (one value for all four, or four); ``t_end`` defaults to T, after which the arm is held.
    """
    initial = initial or plan.start
    values = np.r_[initial.as_array(), eta0, dt, xi0 if xi0 is not None else 0.0]
    if not np.all(np.isfinite(values)):
        raise InitialStateError(f"the initial state must be finite numbers, got {values.tolist()}")
    t_end = plan.duration if t_end is None else t_end
    check_steps(dt, t_end, control_period)
    gains = Gains.from_poles(poles)
    q0, qd0 = initial_joints(plan, initial)
    xi_start = plan.xi[0] if xi0 is None else float(xi0)
    gamma0 = float(gamma(xi_start, initial.thetad, plan.arm.K))
    if gamma0 * plan.sign < gamma_threshold:
        raise InitialStateError(
            f"initial gamma = xi0 - K*thetad^2 = {gamma0:.4g} m/s^2 must have the plan's sign "
            f"({plan.sign:+.0f}) and |gamma| >= {gamma_threshold:g}; choose an initial xi like "
            f"the plan's xi_s = {plan.xi[0]:g}"
        )
    controller = FlatTrackingController(plan.arm, plan, gains, plan.sign, gamma_threshold)
    return simulate(
        controller,
        q0,
        qd0,
        xi_start,
        eta0,
        t_end,
        dt=dt,
        control_period=control_period,
        integrator=integrator,
        compensator_integrator=compensator_integrator,
        plant=plant,
        progress=progress,
    )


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
