"""python-control's flat point-to-point solver, given passive-arm's flat maps.

The dynamically extended arm (states x, y, theta, their rates, xi, eta; inputs alpha1, alpha2) is
declared as a ``control.flatsys.FlatSystem`` whose forward and reverse maps are passive-arm's
(eqs. (4)-(12)); ``point_to_point`` then fits a polynomial per output. It needs at least
2 (states + inputs) = 20 coefficients, so degree 9 (it rejects the paper's degree 7), and it also
pins the inputs alpha at both ends (to zero here). Needs the ``baselines`` extra
(python-control).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from passive_arm.angles import continuous_angles
from passive_arm.baselines.motion import BaselineMotion, LinkTrajectory, to_joints
from passive_arm.exceptions import MissingExtraError
from passive_arm.flat import LinkState, flat_outputs, fourth_derivative, gamma, link_from_flat
from passive_arm.model import Arm


def _control() -> Any:
    try:
        import control.flatsys
    except ImportError as error:
        raise MissingExtraError("the flatsys baseline", "python-control", "baselines") from error
    return control.flatsys


def flatsys_plan(
    arm: Arm,
    start: LinkState,
    goal: LinkState,
    duration: float,
    xi: tuple[float, float],
    eta: tuple[float, float] = (0.0, 0.0),
    degree: int = 9,
    samples: int = 3001,
) -> BaselineMotion:
    """The degree-``degree`` flat plan of python-control from start to goal in ``duration`` [s]."""
    fs = _control()
    begin = time.perf_counter()
    K, g = arm.K, arm.gravity
    sign = 1.0 if float(gamma(xi[0], start.thetad, K)) > 0.0 else -1.0

    def forward(x: np.ndarray, u: np.ndarray, params: object = None) -> list[np.ndarray]:
        flags = flat_outputs(x[:6], x[6], x[7], K, g)
        y4 = fourth_derivative(x[:6], x[6], x[7], u, K)
        full = np.vstack([flags, y4])
        return [full[:, 0].copy(), full[:, 1].copy()]

    def reverse(zflag: list[np.ndarray], params: object = None) -> tuple[np.ndarray, np.ndarray]:
        flags = np.column_stack([zflag[0][:5], zflag[1][:5]])
        m = link_from_flat(flags, K, sign, g)
        x = np.array([m.x, m.y, m.theta, m.xd, m.yd, m.thetad, m.xi, m.eta], dtype=float)
        return x, np.array([m.alpha1, m.alpha2], dtype=float)

    system = fs.FlatSystem(forward, reverse, inputs=2, states=8)
    x0 = np.r_[start.as_array(), xi[0], eta[0]]
    xf = np.r_[goal.as_array(), xi[1], eta[1]]
    trajectory = fs.point_to_point(
        system, duration, x0, np.zeros(2), xf, np.zeros(2), basis=fs.PolyFamily(degree + 1)
    )
    t = np.linspace(0.0, duration, samples)
    x, u = trajectory.eval(t)
    theta = continuous_angles(np.asarray(x[2]), start.theta)
    e = np.column_stack([np.cos(theta), np.sin(theta)])
    nrm = np.column_stack([-np.sin(theta), np.cos(theta)])
    pdd = x[6][:, None] * e + u[1][:, None] * nrm + g
    link = LinkTrajectory(t, x[0:2].T, x[3:5].T, pdd, theta, x[5], -u[1] / K, stops=0)
    joints, tau = to_joints(arm, link)
    elapsed = time.perf_counter() - begin
    return BaselineMotion(f"python-control flatsys (degree {degree})", link, joints, tau, elapsed)
