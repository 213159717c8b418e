"""Base parameters: the combinations of the 30 inertial parameters that joint torques determine.

A planar arm's torques depend on far fewer than 30 parameters: inertias about axes the joints do
not turn about never act, and a link's mass acts only together with the previous links'
parameters (for a revolute chain, m3 l2 adds to link 2's first moment and m3 l2^2 to its
inertia). Which combinations act is a property of the arm, not of the data, so it is found from
the regressor at random states: a column that is a combination of the columns kept before it is
folded into them (docs/derivations.md, D15). The columns are tried in :func:`preference` order,
so that the passive link's own in-plane inertia and first moment (which give K) stay base
parameters, and masses are folded into inertias and first moments rather than the reverse.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from passive_arm.identify.regressor import INERTIAL, parameter_names, torque_regressor
from passive_arm.model import Arm

Array = NDArray[np.float64]

RANK_TOLERANCE = 1e-8
"""A column whose distance from the span of the kept columns, relative to its own norm, is below
this is a combination of them."""
SAMPLES = 40
"""Random states the structure is found from (3 equations each, against 30 parameters)."""


@dataclass(frozen=True)
class BaseParameters:
    """The base parameters of an arm: ``beta = combination @ pi`` (r,) for its 30 inertial
    parameters pi (:func:`~passive_arm.identify.regressor.parameter_names`).

    ``kept`` are the indices of the parameters whose regressor columns are kept (the base
    regressor is ``Y[..., kept]``), each base parameter being that parameter plus the
    combination of the folded ones in its row of ``combination`` (r, 30); ``unused`` the
    parameters that act on no torque at all.
    """

    kept: tuple[int, ...]
    combination: Array
    unused: tuple[int, ...]

    @property
    def count(self) -> int:
        """The number r of base parameters."""
        return len(self.kept)

    def of(self, parameters: Array) -> Array:
        """The base parameters (r,) of 30 inertial parameters."""
        return np.asarray(self.combination @ parameters)

    def names(self) -> tuple[str, ...]:
        """Each base parameter written out, e.g. ``Izz_2 + 2.25 m_3``."""
        labels = parameter_names()
        out = []
        for kept, row in zip(self.kept, self.combination, strict=True):
            terms = []
            for j in [kept, *(int(j) for j in np.flatnonzero(row) if j != kept)]:
                c = float(row[j])
                coefficient = "" if abs(abs(c) - 1.0) < 1e-12 else f"{abs(c):.4g} "
                sign = "-" if c < 0 else "+"
                terms.append(f"{sign} {coefficient}{labels[j]}")
            text = " ".join(terms)
            out.append(text[2:] if text.startswith("+ ") else text)
        return tuple(out)

    def determines(self, direction: Array) -> bool:
        """Whether the data determine the linear function ``direction @ pi`` (30,) of the
        parameters: it is one of the base parameters' combinations."""
        coefficients, *_ = np.linalg.lstsq(self.combination.T, direction, rcond=None)
        residual = self.combination.T @ coefficients - direction
        return bool(np.linalg.norm(residual) <= 1e-9 * max(1.0, float(np.linalg.norm(direction))))


def preference() -> tuple[int, ...]:
    """The order the 30 columns are tried in: bodies from the passive link down, their inertias
    and first moments first, then the masses from the passive link down."""
    order = []
    for body in (2, 1, 0):
        order += [10 * body + k for k in (9, 1, 2, 4, 5, 6, 7, 8, 3)]  # Izz, mx, my, Ixx.., mz
    return (*order, 20, 10, 0)


def base_parameters(arm: Arm, seed: int = 0) -> BaseParameters:
    """The base parameters of ``arm``, from its regressor at :data:`SAMPLES` random states
    (positions uniform within the joint limits, or over a turn; velocities and accelerations
    standard normal): a structural property of the arm, the same for every seed."""
    Y = _random_regressor(arm, np.random.default_rng(seed))
    scale = np.linalg.norm(Y, axis=0)
    largest = float(scale.max())
    kept: list[int] = []
    folded: list[int] = []
    unused: list[int] = []
    basis = np.zeros((Y.shape[0], 0))
    for j in preference():
        if scale[j] <= RANK_TOLERANCE * largest:
            unused.append(j)
            continue
        column = Y[:, j] / scale[j]
        residual = column - basis @ (basis.T @ column) if basis.size else column
        if np.linalg.norm(residual) <= RANK_TOLERANCE:
            folded.append(j)
            continue
        kept.append(j)
        basis = np.column_stack([basis, residual / np.linalg.norm(residual)])
    combination = np.zeros((len(kept), 30))
    combination[np.arange(len(kept)), kept] = 1.0
    if folded:
        coefficients, *_ = np.linalg.lstsq(Y[:, kept], Y[:, folded], rcond=None)
        coefficients[np.abs(coefficients) < 1e-10 * max(1.0, np.abs(coefficients).max())] = 0.0
        combination[:, folded] = coefficients
    return BaseParameters(tuple(kept), combination, tuple(sorted(unused)))


def _random_regressor(arm: Arm, rng: np.random.Generator) -> Array:
    """The stacked regressor (3 SAMPLES, 30) at random states of ``arm``."""
    low = np.where(np.isfinite(arm.lower_limits), arm.lower_limits, -np.pi)
    high = np.where(np.isfinite(arm.upper_limits), arm.upper_limits, np.pi)
    q = rng.uniform(low, high, (SAMPLES, 3))
    qd = rng.standard_normal((SAMPLES, 3))
    qdd = rng.standard_normal((SAMPLES, 3))
    return torque_regressor(arm, q, qd, qdd).reshape(3 * SAMPLES, len(INERTIAL) * 3)
