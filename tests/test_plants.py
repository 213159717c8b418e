"""The plant family: every member gives the rigid-body accelerations of its arm with no torque on
the passive joint but its friction, batched or not; wrappers change only what they say."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from passive_arm import (
    InvalidPlantError,
    MeasurementNoise,
    PinocchioPlant,
    TorqueLimits,
    make_plant,
)


def _states(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return rng.uniform(-1.0, 1.0, (n, 3)), rng.normal(size=(n, 3)), rng.normal(size=(n, 2)) * 3


@pytest.mark.parametrize("name", ["rrr", "rpr", "prr", "ppr"])
def test_accelerations_solve_the_dynamics_with_a_free_passive_joint(arms, name) -> None:  # type: ignore[no-untyped-def]
    arm = arms[name]
    plant = PinocchioPlant(arm, passive_friction=0.02)
    q, qd, tau = _states(np.random.default_rng(1), 10)
    data = arm.model.createData()
    for k in range(10):
        qdd = np.array(plant.accelerations(q[k].tolist(), qd[k].tolist(), tau[k].tolist()))
        generalized = pin.rnea(arm.model, data, arm.configuration(q[k]), qd[k], qdd)
        expected = [tau[k, 0], tau[k, 1], -0.02 * qd[k, 2]]
        assert np.allclose(generalized, expected, atol=1e-10)
    batch = plant.accelerations_batch(q, qd, tau)
    single = [
        plant.accelerations(a.tolist(), b.tolist(), c.tolist())
        for a, b, c in zip(q, qd, tau, strict=True)
    ]
    assert np.allclose(batch, single, atol=1e-12)


@pytest.mark.parametrize("name", ["rrr", "prr"])
def test_per_run_model_errors_equal_the_perturbed_models(arms, name) -> None:  # type: ignore[no-untyped-def]
    """One nominal model with per-run mass, K and friction errors (docs/derivations.md, D8) gives
    each perturbed model's own ABA."""
    arm = arms[name]
    rng = np.random.default_rng(2)
    q, qd, tau = _states(rng, 6)
    mass, k_scale = rng.uniform(0.9, 1.1, 6), rng.uniform(0.95, 1.05, 6)
    friction = rng.uniform(0.0, 0.01, 6)
    batch = PinocchioPlant(arm, mass, k_scale, friction).accelerations_batch(q, qd, tau)
    for k in range(6):
        one = PinocchioPlant(arm, float(mass[k]), float(k_scale[k]), float(friction[k]))
        expected = one.accelerations(q[k].tolist(), qd[k].tolist(), tau[k].tolist())
        assert np.allclose(batch[k], expected, rtol=1e-10, atol=1e-10)
    assert pytest.approx(k_scale[-1] * arm.K) == one.arm.K


def test_per_run_plants_refuse_single_steps(rrr) -> None:  # type: ignore[no-untyped-def]
    plant = PinocchioPlant(rrr, mass_scale=[1.0, 1.1])
    with pytest.raises(InvalidPlantError, match="one model error per run"):
        plant.accelerations([0.0] * 3, [0.0] * 3, [0.0] * 2)


def test_torque_limits_clip_and_noise_restarts_with_its_seed(rrr) -> None:  # type: ignore[no-untyped-def]
    plant = MeasurementNoise(TorqueLimits(PinocchioPlant(rrr), (2.0, 1.0)), 1e-3, 1e-2, seed=7)
    assert plant.actuate(np.array([5.0, -0.5])).tolist() == [2.0, -0.5]
    first = [plant.measurement_noise() for _ in range(3)]
    plant.reset()
    assert [plant.measurement_noise() for _ in range(3)] == first
    noise = np.array(first)
    assert np.all(np.abs(noise[:, :3]) < 5e-3) and np.any(np.abs(noise[:, 3:]) > 1e-4)
    assert plant.arm is rrr
    assert "clipped at [2.0, 1.0]" in plant.describe() and "noise 0.001" in plant.describe()


def test_make_plant_composes_the_options(rrr) -> None:  # type: ignore[no-untyped-def]
    plant = make_plant(rrr, mass_scale=1.1, K_scale=1.05, passive_friction=0.01)
    heavy = rrr.perturbed(1.1, 1.05)
    assert pytest.approx(heavy.K) == plant.arm.K and plant.arm.m3 == pytest.approx(heavy.m3)
    assert plant.measurement_noise() is None
    assert make_plant(rrr, noise=(0.0, 0.0)).measurement_noise() is None


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"mass_scale": 0.0}, "mass_scale must be positive, got 0"),
        ({"K_scale": float("nan")}, "K_scale must be a finite number or one per run"),
        ({"passive_friction": -0.1}, "passive_friction must be zero or positive, got -0.1"),
        ({"torque_limits": (1.0, -1.0)}, "torque limits must be two positive numbers"),
        ({"noise": (-1.0, 0.0)}, "position noise must be a standard deviation >= 0"),
        ({"engine": "bullet"}, "unknown engine 'bullet'; engines are pinocchio, mujoco"),
    ],
)
def test_bad_plant_options(rrr, options, message) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InvalidPlantError) as info:
        make_plant(rrr, **options)
    assert message in str(info.value)
