"""A numerical optimal-control baseline: Crocoddyl's box-constrained FDDP on the arm itself.

The arm's Pinocchio model with an actuation that drives the first two joints only (tau3 = 0), RK4
integration over ``knots`` intervals, a control-effort cost, a soft terminal cost on the goal
state, and the URDF's effort limits as control bounds. It finds its own motion, with no flat
outputs and no compensator. Needs the ``crocoddyl`` extra (crocoddyl 3.2.1 with pin 4.1.0).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pinocchio as pin

from passive_arm import kinematics
from passive_arm.baselines.motion import BaselineMotion, LinkTrajectory
from passive_arm.dynamics import inverse_dynamics
from passive_arm.exceptions import BaselineTaskError, MissingExtraError
from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.trajectory import JointMotion


def _crocoddyl() -> Any:
    try:
        import crocoddyl
    except ImportError as error:
        raise MissingExtraError("the Crocoddyl baseline", "crocoddyl", "crocoddyl") from error
    return crocoddyl


def crocoddyl_plan(
    arm: Arm,
    start: LinkState,
    goal: LinkState,
    duration: float,
    knots: int = 100,
    effort_weight: float = 1e-2,
    goal_weight: float = 1e4,
    iterations: int = 300,
    branch: int = 1,
) -> BaselineMotion:
    """Rest-to-rest optimal motion from start to goal in ``duration`` [s] (soft goal)."""
    crocoddyl = _crocoddyl()
    if any((start.xd, start.yd, start.thetad, goal.xd, goal.yd, goal.thetad)):
        raise BaselineTaskError(
            "Crocoddyl box-FDDP", "this baseline is set up from rest to rest; give rest states"
        )
    begin = time.perf_counter()
    state = crocoddyl.StateMultibody(arm.model)
    actuation = _passive_last(crocoddyl, state)
    q0 = kinematics.joint_positions(arm, start.x, start.y, start.theta, branch, "start")
    qg = kinematics.joint_positions(arm, goal.x, goal.y, goal.theta, branch, "goal")
    x0 = np.r_[arm.configuration(q0), np.zeros(3)]
    xg = np.r_[arm.configuration(qg), np.zeros(3)]

    def action(terminal: bool, dt: float) -> Any:
        costs = crocoddyl.CostModelSum(state, actuation.nu)
        to_goal = crocoddyl.ResidualModelState(state, xg, actuation.nu)
        if terminal:
            costs.addCost("goal", crocoddyl.CostModelResidual(state, to_goal), goal_weight)
        else:
            effort = crocoddyl.ResidualModelControl(state, actuation.nu)
            costs.addCost("effort", crocoddyl.CostModelResidual(state, effort), effort_weight)
        differential = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, costs)
        return crocoddyl.IntegratedActionModelRK(differential, crocoddyl.RKType.four, dt)

    running = action(False, duration / knots)
    running.u_lb, running.u_ub = -arm.effort_limits[:2], arm.effort_limits[:2]
    problem = crocoddyl.ShootingProblem(x0, [running] * knots, action(True, 0.0))
    solver = crocoddyl.SolverBoxFDDP(problem)
    solver.solve([x0] * (knots + 1), [np.zeros(2)] * knots, iterations)
    elapsed = time.perf_counter() - begin
    link, joints, tau = _motion(arm, np.array(solver.xs), np.array(solver.us), duration)
    name = f"Crocoddyl box-FDDP ({knots} knots, RK4)"
    return BaselineMotion(name, link, joints, tau, elapsed)


def _passive_last(crocoddyl: Any, state: Any) -> Any:
    """Crocoddyl's actuation model driving the first two joints only (tau3 = 0)."""
    selection = np.vstack([np.eye(2), np.zeros((1, 2))])

    class PassiveLast(crocoddyl.ActuationModelAbstract):  # type: ignore[misc]
        def __init__(self) -> None:
            crocoddyl.ActuationModelAbstract.__init__(self, state, 2)

        def calc(self, data: Any, x: np.ndarray, u: np.ndarray) -> None:
            data.tau[:] = selection @ u

        def calcDiff(self, data: Any, x: np.ndarray, u: np.ndarray) -> None:
            data.dtau_du[:, :] = selection

        def commands(self, data: Any, x: np.ndarray, tau: np.ndarray) -> None:
            data.u[:] = tau[:2]

        def torqueTransform(self, data: Any, x: np.ndarray, u: np.ndarray) -> None:
            data.Mtau[:, :] = selection.T

    return PassiveLast()


def _motion(
    arm: Arm, xs: np.ndarray, us: np.ndarray, duration: float
) -> tuple[LinkTrajectory, JointMotion, np.ndarray]:
    """The link trajectory, joint motion and torques (N, 3) of the solver's knots: ABA
    accelerations of the applied controls, and the passive torque that the knots' own
    finite-difference accelerations would need."""
    knots = len(us)
    t = np.linspace(0.0, duration, knots + 1)
    q = arm.joint_coordinates(xs[:, : arm.model.nq])
    q[:, 2] = np.unwrap(q[:, 2])
    qd = xs[:, arm.model.nq :]
    u = np.vstack([us, us[-1:]])
    data = arm.model.createData()
    qdd = np.array(
        [pin.aba(arm.model, data, arm.configuration(q[k]), qd[k], np.r_[u[k], 0.0])
         for k in range(knots + 1)]
    )  # fmt: skip
    tau_fd = inverse_dynamics(arm, q, qd, np.gradient(qd, t, axis=0))
    tau = np.column_stack([u, tau_fd[:, 2]])
    base = kinematics.base_position(arm, q[:, :2])
    J = kinematics.jacobian(arm, q[:, :2])
    pd = np.einsum("nij,nj->ni", J, qd[:, :2])
    pdd = np.einsum("nij,nj->ni", J, qdd[:, :2]) + kinematics.bias_acceleration(
        arm, q[:, :2], qd[:, :2]
    )
    link = LinkTrajectory(
        t, base, pd, pdd, kinematics.link_angle(arm, q), kinematics.link_rate(arm, qd),
        kinematics.link_rate(arm, qdd), stops=0,
    )  # fmt: skip
    return link, JointMotion(q, qd, qdd), tau
