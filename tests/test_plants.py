"""The plant family: every member gives the rigid-body accelerations of its arm with no torque on
the passive joint but its friction, batched or not; wrappers change only what they say."""

from __future__ import annotations

import importlib.util

import numpy as np
import pinocchio as pin
import pytest

from passive_arm import (
    EventKind,
    InvalidPlantError,
    MeasurementNoise,
    PinocchioPlant,
    TorqueLimits,
    make_controller,
    make_plant,
    simulate,
    track,
)
from passive_arm.exceptions import NonFiniteStateError, PlantInputError
from passive_arm.plants import PlantErrors, PlantWrapper, Push, perturbed
from passive_arm.plants.base import COULOMB_SPEED
from passive_arm.tasks import REST_TO_REST


def _states(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return rng.uniform(-1.0, 1.0, (n, 3)), rng.normal(size=(n, 3)), rng.normal(size=(n, 2)) * 3


@pytest.mark.parametrize("name", ["rrr", "rpr", "prr", "ppr"])
def test_accelerations_solve_the_dynamics_with_a_free_passive_joint(arms, name) -> None:
    arm = arms[name]
    plant = PinocchioPlant(arm, PlantErrors(passive_damping=0.02))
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
def test_per_run_model_errors_equal_the_perturbed_models(arms, name) -> None:
    """One nominal model with per-run mass, K and friction errors (docs/derivations.md, D8) gives
    each perturbed model's own ABA."""
    arm = arms[name]
    rng = np.random.default_rng(2)
    q, qd, tau = _states(rng, 6)
    mass, k_scale = rng.uniform(0.9, 1.1, 6), rng.uniform(0.95, 1.05, 6)
    friction = rng.uniform(0.0, 0.01, 6)
    batch = PinocchioPlant(arm, PlantErrors(mass, k_scale, friction)).accelerations_batch(
        q, qd, tau
    )
    for k in range(6):
        one = PinocchioPlant(
            arm, PlantErrors(float(mass[k]), float(k_scale[k]), float(friction[k]))
        )
        expected = one.accelerations(q[k].tolist(), qd[k].tolist(), tau[k].tolist())
        assert np.allclose(batch[k], expected, rtol=1e-10, atol=1e-10)
    assert pytest.approx(k_scale[-1] * arm.K) == one.arm.K


def test_per_run_plants_refuse_single_steps(rrr) -> None:
    plant = PinocchioPlant(rrr, PlantErrors(mass_scale=[1.0, 1.1]))
    with pytest.raises(InvalidPlantError, match="one model error per run"):
        plant.accelerations([0.0] * 3, [0.0] * 3, [0.0] * 2)


def test_torque_limits_clip_and_noise_restarts_with_its_seed(rrr) -> None:
    plant = MeasurementNoise(TorqueLimits(PinocchioPlant(rrr), (2.0, 1.0)), 1e-3, 1e-2, seed=7)
    assert plant.actuate(np.array([5.0, -0.5]), 0.25).tolist() == [2.0, -0.5]
    [saturation] = plant.events()
    assert saturation.kind == "torque_saturation" and saturation.time == 0.25
    truth = [0.1, 0.2, 0.3, 1.0, 2.0, 3.0]
    first = [plant.measure(truth) for _ in range(3)]
    plant.reset()
    assert plant.events() == []
    assert [plant.measure(truth) for _ in range(3)] == first
    noise = np.array(first) - truth
    assert np.all(np.abs(noise[:, :3]) < 5e-3) and np.any(np.abs(noise[:, 3:]) > 1e-4)
    assert plant.arm is rrr
    assert "clipped at [2.0, 1.0]" in plant.describe() and "noise 0.001" in plant.describe()


def test_make_plant_composes_the_options(rrr) -> None:
    plant = make_plant(rrr, mass_scale=1.1, K_scale=1.05, passive_damping=0.01)
    heavy = perturbed(rrr, 1.1, 1.05)
    assert pytest.approx(heavy.K) == plant.arm.K and plant.arm.m3 == pytest.approx(heavy.m3)
    assert plant.exact_sensors and plant.stateless_actuators
    assert make_plant(rrr, noise=(0.0, 0.0)).exact_sensors


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"mass_scale": 0.0}, "mass_scale must be positive, got 0"),
        (
            {"K_scale": float("nan")},
            "K_scale must be a finite number (or one per run, for a Pinocchio batch)",
        ),
        ({"passive_damping": -0.1}, "passive_damping must be zero or positive, got -0.1"),
        ({"torque_limits": (1.0, -1.0)}, "torque limits must be two positive numbers"),
        ({"noise": (-1.0, 0.0)}, "position noise must be a standard deviation >= 0"),
        ({"engine": "bullet"}, "unknown engine 'bullet'; engines are pinocchio, mujoco"),
    ],
)
def test_bad_plant_options(rrr, options, message) -> None:
    with pytest.raises(InvalidPlantError) as info:
        make_plant(rrr, **options)
    assert message in str(info.value)


def _engines(arm):
    plants = [PinocchioPlant(arm)]
    if importlib.util.find_spec("mujoco") is not None:
        plants.append(make_plant(arm, "mujoco"))
    return plants


@pytest.mark.parametrize(
    ("q", "qd", "tau", "shapes"),
    [
        ([0.0] * 4, [0.0] * 3, [1.0] * 2, "got q (4,), qd (3,), tau (2,)"),
        ([0.0] * 3, [0.0] * 2, [1.0] * 2, "got q (3,), qd (2,), tau (2,)"),
        ([0.0] * 3, [0.0] * 3, [1.0] * 3, "got q (3,), qd (3,), tau (3,)"),
        ("abc", [0.0] * 3, [1.0] * 2, "got q a str, qd (3,), tau (2,)"),
    ],
)
def test_a_plant_refuses_joint_values_of_the_wrong_shape(rrr, q, qd, tau, shapes) -> None:
    for plant in _engines(rrr):
        with pytest.raises(PlantInputError) as caught:
            plant.accelerations(q, qd, tau)
        assert str(caught.value) == (
            "a plant's accelerations take q and qd (3 numbers each) and tau (2, the actuated "
            f"joints) [rad or m, rad/s or m/s, N m or N]; {shapes}"
        )


def test_a_plant_refuses_a_non_finite_state_and_a_batch_marks_its_run(rrr) -> None:
    for plant in _engines(rrr):
        with pytest.raises(NonFiniteStateError, match=r"not finite at q = \[0.0, 0.0, nan\]"):
            plant.accelerations([0.0, 0.0, float("nan")], [0.0] * 3, [1.0, 1.0])
        with pytest.raises(NonFiniteStateError, match=r"tau = \[inf, 1.0\]"):
            plant.accelerations([0.0] * 3, [0.0] * 3, [float("inf"), 1.0])
        q, qd, tau = _states(np.random.default_rng(3), 3)
        q[1, 0] = np.nan
        out = plant.accelerations_batch(q, qd, tau)
        assert np.all(np.isnan(out[1])) and np.all(np.isfinite(out[[0, 2]]))
        assert np.allclose(
            out[0], plant.accelerations(q[0].tolist(), qd[0].tolist(), tau[0].tolist())
        )
        with pytest.raises(PlantInputError, match=r"take q and qd \(B, 3\) and tau \(B, 2\)"):
            plant.accelerations_batch(q, qd, tau[:2])
        with pytest.raises(PlantInputError, match=r"got q \(3,\)"):
            plant.accelerations_batch(q[0], qd[0], tau[0])


class _Failing(PlantWrapper):
    """A plant whose actuators send NaN after a number of updates (a broken driver)."""

    def __init__(self, plant: PinocchioPlant, after: int) -> None:
        super().__init__(plant)
        self.calls, self.after = 0, after

    def actuate(self, tau: np.ndarray, t: float) -> np.ndarray:
        self.calls += 1
        return tau if self.calls <= self.after else np.full(2, np.nan)


def test_a_simulation_reports_non_finite_accelerations_as_divergence(rrr) -> None:
    plan = REST_TO_REST.plan(rrr)
    controller = make_controller(plan, "flat", 1e-3)
    q0, qd0 = plan.joints([0.0]).q[0], plan.joints([0.0]).qd[0]
    result = simulate(controller, q0, qd0, 1.0, plant=_Failing(PinocchioPlant(rrr), 100))
    kinds = [event.kind for event in result.events]
    assert EventKind.DIVERGED in kinds
    assert result.t[-1] == pytest.approx(0.1, abs=2e-3)


def test_encoders_round_positions_to_whole_counts(arms) -> None:
    """Revolute joints in counts of 2 pi / N, prismatic ones in the resolution; velocities pass."""
    for name in ("rrr", "prr"):
        arm = arms[name]
        plant = make_plant(arm, encoder_counts=2**12)
        truth = np.random.default_rng(3).uniform(-1.0, 1.0, 6).tolist()
        measured = plant.measure(truth)
        steps = [2 * np.pi / 2**12 if kind == "R" else 1e-6 for kind in arm.joint_types]
        counts = np.array(measured[:3]) / steps
        assert np.allclose(counts, np.round(counts), atol=1e-9)
        assert np.all(np.abs(np.array(measured[:3]) - truth[:3]) <= 0.5 * np.array(steps) + 1e-15)
        assert measured[3:] == truth[3:] and not plant.exact_sensors


def test_actuators_delay_lag_add_noise_and_push_in_order(rrr) -> None:
    command = [np.array([float(k), -2.0 * k]) for k in range(1, 8)]
    late = make_plant(rrr, delay=3)
    out = [late.actuate(tau, 1e-3 * k) for k, tau in enumerate(command)]
    assert [o.tolist() for o in out[:3]] == [[0.0, 0.0]] * 3
    assert all(np.array_equal(out[k], command[k - 3]) for k in range(3, 7))
    k = 0.3
    lag = make_plant(rrr, actuator_response=k)
    applied = [lag.actuate(np.array([10.0, 1.0]), 0.0) for _ in range(5)]
    assert np.allclose(applied[-1], (1.0 - (1.0 - k) ** 5) * np.array([10.0, 1.0]), rtol=1e-14)
    lag.reset()
    assert np.allclose(lag.actuate(np.array([10.0, 1.0]), 0.0), [k * 10.0, k])
    noisy = make_plant(rrr, torque_noise=0.5, seed=4)
    draws = np.array([noisy.actuate(np.zeros(2), 0.0) for _ in range(4000)])
    assert abs(draws.std() - 0.5) < 0.03 and abs(draws.mean()) < 0.03
    noisy.reset()
    assert np.array_equal(noisy.actuate(np.zeros(2), 0.0), draws[0])
    pushed = make_plant(rrr, pushes=[Push(0.5, 0.1, 2, 7.0)], torque_limits=(1.0, 1.0))
    assert pushed.actuate(np.array([5.0, 5.0]), 0.55).tolist() == [1.0, 8.0]  # pushes not clipped
    assert pushed.actuate(np.array([5.0, 5.0]), 0.6).tolist() == [1.0, 1.0]
    assert not (late.stateless_actuators or lag.stateless_actuators or pushed.stateless_actuators)


def test_dry_friction_and_rotor_inertia_enter_the_dynamics(rrr) -> None:
    """ABA of the plant = the nominal M(q) + diag(rotor inertia) solved against tau - friction."""
    friction, rotor = (0.3, 0.2, 0.05), (0.04, 0.02)
    plant = make_plant(rrr, friction=friction, rotor_inertia=rotor)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd, tau = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3), rng.uniform(-5, 5, 2)
        M = rrr.mass_matrix(q) + np.diag([*rotor, 0.0])
        applied = np.r_[tau, 0.0] - np.array(friction) * np.tanh(qd / COULOMB_SPEED)
        expected = np.linalg.solve(M, applied - rrr.nonlinear_effects(q, qd))
        got = plant.accelerations(q.tolist(), qd.tolist(), tau.tolist())
        assert np.allclose(got, expected, rtol=1e-10, atol=1e-12)
    assert "dry friction" in plant.describe() and "rotor inertia" in plant.describe()


def test_the_continuous_loop_refuses_actuators_with_state(rrr) -> None:
    plan = REST_TO_REST.plan(rrr)
    with pytest.raises(InvalidPlantError, match="give a control period"):
        track(plan, t_end=0.1, plant=make_plant(rrr, delay=1))
    result = track(plan, t_end=0.1, control_period=1e-3, plant=make_plant(rrr, delay=1))
    assert result.t[-1] == pytest.approx(0.1)
