"""The least-squares fit of base parameters and joint friction to a recorded run (D15).

Each sample gives three equations, one per joint: the actuated joints' recorded torques, and the
passive joint's zero (no motor: only its friction acts), which is what ties the passive link's
parameters to the others without a torque sensor on it. Both sides are filtered alike and
decimated (:mod:`~passive_arm.identify.filtering`); near zero speed a joint's equation is left
out, where the Coulomb term's sign is not known. A torque logged at t_k acts over the following
period under a zero-order hold, on average half a period later: left uncorrected, that lag
reads as negative viscous friction (about -M omega^2 h / 2 for motion at omega), so the torques
are taken ``torque_delay`` earlier than the positions. The fit is weighted by each joint's residual
scatter from an unweighted first fit (the passive equations, free of torque noise, weigh most),
and gives standard errors from the weighted residuals and the condition number of the
column-normalized weighted regressor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from passive_arm.exceptions import PoorExcitationError, RunTooShortError
from passive_arm.identify.base_parameters import BaseParameters
from passive_arm.identify.filtering import ZeroPhaseFilter, central_derivatives
from passive_arm.identify.regressor import friction_regressor, torque_regressor
from passive_arm.model import Arm
from passive_arm.recordings.run import RecordedRun

Array = NDArray[np.float64]
Indices = NDArray[np.intp]

MIN_SPEED = 0.05
"""Below this joint speed [rad/s or m/s] a joint's equation is left out of the fit."""
MAX_CONDITION = 1e8
"""A regressor more ill-conditioned than this does not determine the parameters."""


@dataclass(frozen=True)
class Fit:
    """The fitted ``values`` (r base parameters, then b1, b2, b3, f1, f2, f3), their
    ``covariance``, the ``condition`` number of the weighted regressor, the residual ``scatter``
    (3,) of each joint's equations [N m or N] and the number of equations ``rows`` (3,) used."""

    values: Array
    covariance: Array
    condition: float
    scatter: Array
    rows: Array


@dataclass(frozen=True)
class Equations:
    """The stacked equations ``regressor`` (n, r + 6) @ theta = ``torques`` (n,) and the joint
    ``joint`` (n,) each belongs to."""

    regressor: Array
    torques: Array
    joint: Indices


def equations(
    arm: Arm,
    run: RecordedRun,
    base: BaseParameters,
    smoothing: ZeroPhaseFilter,
    min_speed: float,
    torque_delay: float,
) -> Equations:
    """The run's equations after the filter, its settling and the decimation, without the
    equations of joints slower than ``min_speed``; the torques are those logged
    ``torque_delay`` [s] before the positions (a command acts after it is logged: half a period
    on average under a zero-order hold)."""
    rate = 1.0 / run.period
    edge, every = smoothing.settling(rate), smoothing.decimation(rate)
    if run.samples < 2 * edge + 4 * every:
        raise RunTooShortError(
            run.source,
            f"it lasts {run.duration:.3g} s ({run.samples} samples)",
            f"the filter's transients alone take {edge / rate:.3g} s at each end",
        )
    q = smoothing.apply(run.q, rate)
    qd, qdd = central_derivatives(q, run.period)
    Y = torque_regressor(arm, q, qd, qdd)[:, :, list(base.kept)]
    regressor = np.concatenate([Y, friction_regressor(qd)], axis=2)
    torques = np.column_stack([run.tau, np.zeros(run.samples)])
    columns = regressor.shape[2]
    filtered = smoothing.apply(regressor.reshape(run.samples, 3 * columns), rate)
    kept = slice(edge, run.samples - edge, every)
    regressor = filtered.reshape(run.samples, 3, columns)[kept]
    torques = smoothing.apply(torques, rate)
    if torque_delay:
        torques = np.column_stack(
            [np.interp(run.t - torque_delay, run.t, column) for column in torques.T]
        )
    torques = torques[kept]
    moving = np.abs(qd[kept]) >= min_speed
    joint = np.broadcast_to(np.arange(3), moving.shape)[moving]
    return Equations(regressor[moving], torques[moving], joint)


def fit(equations: Equations, names: tuple[str, ...]) -> Fit:
    """Weighted least squares on ``equations`` (module docstring); ``names`` of the unknowns
    for the error raised when the regressor does not determine them."""
    A, y, joint = equations.regressor, equations.torques, equations.joint
    counts = np.bincount(joint, minlength=3)
    if len(y) < 2 * A.shape[1]:
        raise RunTooShortError(
            "",
            f"{len(y)} equations are left after filtering",
            f"{A.shape[1]} unknowns need at least {2 * A.shape[1]}",
        )
    first, *_ = np.linalg.lstsq(A, y, rcond=None)
    scatter = _scatter(y - A @ first, joint, counts, float(np.abs(y).max()))
    weight = 1.0 / scatter[joint]
    Aw, yw = A * weight[:, None], y * weight
    norms = np.linalg.norm(Aw, axis=0)
    unused = norms == 0.0
    if unused.any():
        raise PoorExcitationError(np.inf, [n for n, u in zip(names, unused, strict=True) if u])
    U, s, Vt = np.linalg.svd(Aw / norms, full_matrices=False)
    condition = float(s[0] / s[-1]) if s[-1] > 0.0 else np.inf
    if condition > MAX_CONDITION:
        weakest = np.abs(Vt[-1])
        raise PoorExcitationError(
            condition, [names[j] for j in np.flatnonzero(weakest > 0.3 * weakest.max())]
        )
    values = (Vt.T @ ((U.T @ yw) / s)) / norms
    residual = yw - Aw @ values
    variance = float(residual @ residual) / max(1, len(yw) - len(values))
    inverse = (Vt.T / s**2) @ Vt
    covariance = variance * inverse / np.outer(norms, norms)
    final = _scatter(y - A @ values, joint, counts, float(np.abs(y).max()))
    return Fit(values, covariance, condition, final, counts.astype(float))


def _scatter(residual: Array, joint: Indices, counts: Indices, size: float) -> Array:
    """The root-mean-square residual of each joint's equations (3,), at least a 1e-12 of the
    largest torque (an exact run's passive equations would otherwise weigh infinitely)."""
    sums = np.bincount(joint, weights=residual**2, minlength=3)
    rms = np.sqrt(sums / np.maximum(counts, 1))
    return np.maximum(rms, 1e-12 * max(size, 1.0))
