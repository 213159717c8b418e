"""Tracking (Section 5): with an exact model the CP error obeys the linear error dynamics
e'''' + 8e''' + 24e'' + 32e' + 16e = 0 of the paper's poles at -2."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import REST_TO_REST
from passive_arm import kinematics as kin
from passive_arm.controllers import FlatController, Gains
from passive_arm.exceptions import NonFiniteInputError
from passive_arm.flat import flat_outputs
from passive_arm.linearization import measure
from passive_arm.simulation import simulate_continuous


def test_gains_from_poles() -> None:
    assert np.allclose(Gains.from_poles([-2.0]).F, [8.0, 24.0, 32.0, 16.0])
    assert np.allclose(Gains.from_poles([-1.0, -2.0, -3.0, -4.0]).F, [10.0, 35.0, 50.0, 24.0])


@pytest.mark.parametrize("poles", [[0.0], [-1.0, -1.0, 2.0, -1.0], [-1.0, -2.0]])
def test_poles_must_be_stable(poles: list[float]) -> None:
    with pytest.raises(ValueError, match="poles"):
        Gains.from_poles(poles)


def _repeated_pole_solution(e0: np.ndarray, t: np.ndarray) -> np.ndarray:
    """e(t) = exp(-2t)(c0 + c1 t + c2 t^2 + c3 t^3) with derivatives e0 (4,) at t = 0."""
    A = np.array([[1, 0, 0, 0], [-2, 1, 0, 0], [4, -4, 2, 0], [-8, 12, -12, 6]], dtype=float)
    c = np.linalg.solve(A, e0)
    return np.asarray(np.exp(-2 * t) * (c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3))


def test_cp_error_follows_the_linear_error_dynamics(rrr) -> None:
    """The paper's case: the arm starts at rest at (0.5 m, 0.9 m, 15 deg), off the plan."""
    plan = REST_TO_REST.plan(rrr)
    q0 = kin.joint_positions(rrr, 0.5, 0.9, np.radians(15.0), plan.branch)
    assert rrr.link_pose(q0)[1] == pytest.approx(np.radians(15.0))
    xi0, eta0 = REST_TO_REST.xi[0], 0.0
    flags = flat_outputs(measure(rrr, q0, np.zeros(3)).link, xi0, eta0, rrr.K, rrr.gravity)
    initial_errors = plan.flat_at(0.0)[:4] - flags  # (4 derivatives, 2 coordinates)
    stepped = FlatController(plan, 2e-3, xi0=xi0, eta0=eta0)
    result = simulate_continuous(stepped, q0, np.zeros(3), t_end=3.0, dt=2e-3)
    for i in range(2):
        expected = _repeated_pole_solution(initial_errors[:, i], result.t)
        assert np.allclose(result.cp_error[:, i], expected, atol=1e-7)
    assert np.max(np.abs(result.cp_error[0])) > 1e-2  # it started off the plan


def test_simulation_rejects_a_bad_step(rrr) -> None:
    plan = REST_TO_REST.plan(rrr)
    controller = FlatController(plan)
    with pytest.raises(ValueError, match="dt must be a positive number of seconds"):
        simulate_continuous(controller, np.zeros(3), np.zeros(3), 1.0, dt=0.0)


def test_controller_refuses_non_finite_measurements(rrr) -> None:
    controller = FlatController(REST_TO_REST.plan(rrr))
    q = np.array([0.3, 1.0, 0.2])
    controller.reset(q, np.zeros(3))
    with pytest.raises(NonFiniteInputError, match="the measured joint positions and velocities"):
        controller.update(0.0, q, [0.0, np.nan, 0.0])
    with pytest.raises(NonFiniteInputError):
        controller.update(0.0, [np.inf, 0.0, 0.0], np.zeros(3))
    controller.update(0.0, q, np.zeros(3))  # a refused update does not step the clock


def test_the_law_is_the_same_on_floats_and_arrays() -> None:
    gains = Gains.from_poles([-1.0, -2.0, -3.0, -4.0])
    rng = np.random.default_rng(5)
    desired, measured = rng.normal(size=(5, 7)), rng.normal(size=(4, 7))
    arrays = gains.law(list(desired[:, 0]), list(measured))[0]
    floats = gains.law(desired[:, 0].tolist(), measured[:, 0].tolist())
    f3, f2, f1, f0 = gains.F
    e = desired[:4, 0] - measured[:, 0]
    assert floats == pytest.approx(desired[4, 0] + f3 * e[3] + f2 * e[2] + f1 * e[1] + f0 * e[0])
    assert arrays == pytest.approx(floats)
