"""The passive-link regression with the dry-friction column: K, b and f from measured kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from passive_arm import make_plant
from passive_arm.controllers.estimators import PassiveLinkEstimator
from passive_arm.integrators import rk4_step
from passive_arm.linearization import measure

H = 1e-3
DAMPING, FRICTION = 0.01, 0.02  # the passive joint's b [N m s/rad] and f [N m]


@pytest.fixture(scope="module")
def motion(rrr):
    """4 s of an open-loop motion of ``rrr`` whose passive joint swings back and forth (its rate
    crosses zero many times) on a plant with viscous and dry friction on that joint: the
    measured kinematics per sample (thetad, q3, xd, yd, cos, sin, qd3)."""
    plant = make_plant(rrr, passive_damping=DAMPING, friction=(0.0, 0.0, FRICTION))
    x = [0.4, 1.2, 0.0, 0.0, 0.0, 0.0]
    data = rrr.model.createData()
    samples = []
    for k in range(4000):
        t = k * H
        m = measure(rrr, x[:3], x[3:], data)
        samples.append((m.thetad, x[2], m.xd, m.yd, math.cos(m.theta), math.sin(m.theta), x[5]))
        tau = [6.0 * math.sin(2.1 * t) + 2.0 * math.sin(5.3 * t), 3.0 * math.cos(3.7 * t)]

        def rates(_t, s, tau=tau):
            return [*s[3:], *plant.accelerations(s[:3], s[3:], tau)]

        x = rk4_step(rates, t, x, H)
    return samples


def _estimator(rrr, coulomb: bool) -> PassiveLinkEstimator:
    return PassiveLinkEstimator(
        rrr.K, rrr.m3 * rrr.d3, float(rrr.twists[2].omega), (0.0, 0.0), H, 100, 1.0,
        coulomb=coulomb,
    )  # fmt: skip


def test_the_friction_estimate_converges_to_the_plant_dry_and_viscous_friction(rrr, motion) -> None:
    crossings = int(np.sum(np.diff(np.sign([s[6] for s in motion])) != 0))
    assert crossings >= 4  # the dry friction's sign changes: the columns are told apart
    estimator = _estimator(rrr, coulomb=True)
    for sample in motion:
        estimator.add(*sample)
    estimate = estimator.estimate()
    assert abs(estimate.K / rrr.K - 1.0) < 1e-3
    assert estimate.damping == pytest.approx(DAMPING, rel=0.05)
    assert estimate.friction == pytest.approx(FRICTION, rel=0.05)
    # normalized by the link's m3 d3: the law's units (D11: delta = -omega3 (beta qd3 + phi tanh))
    assert estimate.beta == pytest.approx(DAMPING / (rrr.m3 * rrr.d3), rel=0.05)
    assert estimate.phi_error < 0.1 * estimate.phi and estimate.beta_error < 0.1 * estimate.beta
    K, b, _, _ = estimator.solve()  # the robust controller's view: the same K and b
    assert (K, b) == (estimate.K, estimate.damping)


def test_without_the_dry_column_the_viscous_estimate_absorbs_the_dry_friction(rrr, motion) -> None:
    estimator = _estimator(rrr, coulomb=False)
    for sample in motion:
        estimator.add(*sample)
    estimate = estimator.estimate()
    assert estimate.friction == 0.0 and math.isinf(estimate.phi_error)
    assert abs(estimate.damping - DAMPING) > 0.2 * DAMPING


def test_no_rows_give_the_prior(rrr) -> None:
    estimate = _estimator(rrr, coulomb=True).estimate()
    assert (estimate.K, estimate.beta, estimate.phi) == (rrr.K, 0.0, 0.0)
    assert math.isinf(estimate.K_error) and math.isinf(estimate.phi_error)
