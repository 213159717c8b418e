"""The simulator itself: no torque reaches the passive joint, energy is conserved without
torques and dissipated by passive friction, and the adaptive integrator agrees with RK4."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from passive_arm import REST_TO_REST, InvalidTimeStepError
from passive_arm.controllers import FlatController
from passive_arm.plants import PinocchioPlant, PlantErrors
from passive_arm.simulation import simulate_open_loop


def _kinetic_energy(arm, q, qd) -> np.ndarray:
    return np.array([0.5 * v @ arm.mass_matrix(p) @ v for p, v in zip(q, qd, strict=True)])


@pytest.mark.parametrize("name", ["rrr", "prr"])
def test_torque_free_motion_conserves_energy(arms, name) -> None:
    arm = arms[name]
    q0, qd0 = np.array([0.2, 0.9, -0.4]), np.array([0.5, -0.8, 2.0])
    _t, q, qd = simulate_open_loop(arm, q0, qd0, lambda t, q, qd: np.zeros(2), t_end=2.0, dt=1e-3)
    energy = _kinetic_energy(arm, q, qd)
    assert energy[0] > 0.1
    assert np.max(np.abs(energy - energy[0])) < 1e-9 * energy[0]


def test_passive_friction_dissipates_energy(rrr) -> None:
    q0, qd0 = np.array([0.2, 0.9, -0.4]), np.array([0.0, 0.0, 3.0])
    plant = PinocchioPlant(rrr, PlantErrors(passive_damping=0.05))
    _, q, qd = simulate_open_loop(plant, q0, qd0, lambda t, q, qd: np.zeros(2), 1.0, dt=1e-3)
    energy = _kinetic_energy(rrr, q, qd)
    assert np.all(np.diff(energy) < 0.0)


def test_plant_applies_the_actuated_torques_and_none_on_the_passive_joint(rrr) -> None:
    tau = np.array([3.0, -1.5])
    q0, qd0 = np.array([0.1, 1.2, 0.3]), np.array([0.2, -0.1, 0.5])
    dt = 1e-3
    _t, q, qd = simulate_open_loop(rrr, q0, qd0, lambda t, q, qd: tau, 0.2, dt=dt)
    qdd = (qd[2:] - qd[:-2]) / (2 * dt)  # central differences at the interior samples
    data = rrr.model.createData()
    for k in range(0, qdd.shape[0], 20):
        generalized = pin.rnea(rrr.model, data, rrr.configuration(q[k + 1]), qd[k + 1], qdd[k])
        assert np.allclose(generalized, [tau[0], tau[1], 0.0], atol=1e-4)


def test_adaptive_integrator_agrees_with_rk4(rrr) -> None:
    q0, qd0 = np.array([0.2, 0.9, -0.4]), np.array([0.5, -0.8, 2.0])
    args = (rrr, q0, qd0, lambda t, q, qd: np.array([1.0, 0.5]), 1.0)
    _, q_rk4, _ = simulate_open_loop(*args, dt=1e-3)
    _, q_dp, _ = simulate_open_loop(*args, dt=0.05, integrator="rk45")
    assert np.allclose(q_dp[-1], q_rk4[-1], atol=1e-8)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan")])
def test_bad_steps(rrr, dt) -> None:
    with pytest.raises(InvalidTimeStepError, match="dt must be a positive number of seconds"):
        simulate_open_loop(rrr, np.zeros(3), np.zeros(3), lambda t, q, qd: np.zeros(2), 1.0, dt=dt)


def test_controller_is_built_from_the_plan(rrr) -> None:
    plan = REST_TO_REST.plan(rrr)
    controller = FlatController(plan)
    assert controller.plan.sign == plan.sign == -1.0
    assert np.allclose(controller.gains.F, [8, 24, 32, 16])
