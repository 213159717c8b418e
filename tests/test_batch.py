"""The batch is the single run's loop driven for many runs at once: a batch of one equals
``track`` for every controller kind, per-run model errors are exact, events are per run."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import TRACKING_START, InvalidPlantError, make_controller, make_plant, track
from passive_arm.controllers import CONTROLLERS
from passive_arm.plants import PinocchioPlant, PlantErrors
from passive_arm.simulation import simulate_batch
from passive_arm.tracking import initial_joints


@pytest.mark.parametrize("kind", list(CONTROLLERS))
def test_a_batch_of_one_is_the_sampled_data_run(plan, kind) -> None:
    quick = {"compensator": "plan"} if kind == "robust" else {}  # no optimization: not tested here
    controller = make_controller(plan, kind, 2e-3, safety=False, **quick)
    assert controller.vectorized == (kind != "robust")  # the robust runs go one by one
    q0, qd0 = initial_joints(plan, TRACKING_START)
    batch = simulate_batch(controller, q0[None], qd0[None], 1.0)
    single = track(plan, TRACKING_START, controller=controller, control_period=2e-3, t_end=1.0)
    assert batch.runs == 1 and batch.q.shape == (1, *single.q.shape)
    assert np.allclose(batch.q[0], single.q, atol=1e-10)
    assert np.allclose(batch.tau[0], single.tau, atol=1e-9)
    assert np.array_equal(batch.mode[0], single.mode)
    assert batch.events == (single.events,)
    assert batch.channels.keys() == single.channels.keys()
    for name in single.channels:
        assert np.allclose(batch.channel(name)[0], single.channel(name), atol=1e-9)


def test_per_run_errors_equal_perturbed_plants_and_events_are_per_run(rrr, plan) -> None:
    """Uniform scaling of masses and inertias is exactly ABA at torques / scale (D8); each run
    of the batch records the events its own single run records, in time order."""
    q0, qd0 = initial_joints(plan, TRACKING_START)
    scales, k_scales = np.array([0.97, 1.0, 1.05]), np.array([1.0, 1.02, 0.99])
    plant = PinocchioPlant(rrr, PlantErrors(scales, k_scales, [0.0, 0.0, 0.002]))
    controller = make_controller(plan, "flat", 2e-3, safety=False)
    assert controller.vectorized
    batch = simulate_batch(controller, np.repeat(q0[None], 3, 0), np.repeat(qd0[None], 3, 0),
                           1.2, plant)  # fmt: skip
    for k in range(3):
        one = make_plant(rrr, mass_scale=float(scales[k]), K_scale=float(k_scales[k]),
                         passive_damping=[0.0, 0.0, 0.002][k])  # fmt: skip
        single = track(
            plan, TRACKING_START, control_period=2e-3, t_end=1.2, plant=one, safety=False
        )
        assert np.allclose(batch.q[k], single.q, atol=1e-8)
        assert [(e.kind, e.time) for e in batch.events[k]] == [
            (e.kind, e.time) for e in single.events
        ]
    assert any(batch.events[k] for k in range(3))  # the perturbed runs stop at the singularity


def test_runs_a_kind_cannot_vectorize_one_by_one_through_the_same_loop(plan) -> None:
    q0, qd0 = initial_joints(plan, TRACKING_START)
    noisy = make_plant(plan.arm, noise=(1e-5, 1e-4), seed=3)
    controller = make_controller(plan, "flat", 1e-3)
    batch = simulate_batch(controller, np.repeat(q0[None], 2, 0), np.repeat(qd0[None], 2, 0),
                           0.5, noisy)  # fmt: skip
    single = track(plan, TRACKING_START, control_period=1e-3, t_end=0.5, plant=noisy)
    assert np.allclose(batch.q[0], single.q) and np.allclose(batch.q[1], single.q)


def test_a_batch_checks_its_inputs(rrr, plan) -> None:
    q0, qd0 = initial_joints(plan, TRACKING_START)
    controller = make_controller(plan, "flat", 1.5e-3)
    with pytest.raises(ValueError, match=r"control period must be a whole multiple of dt"):
        simulate_batch(controller, q0[None], qd0[None], 0.3)
    controller = make_controller(plan, "flat", 1e-3)
    plant = PinocchioPlant(rrr, PlantErrors(mass_scale=[1.0, 1.1]))
    with pytest.raises(InvalidPlantError, match="errors for 2 runs but the batch starts 1"):
        simulate_batch(controller, q0[None], qd0[None], 0.3, plant)
    with pytest.raises(InvalidPlantError, match=r"shape \(B, 3\)"):
        simulate_batch(controller, q0[None, :2], qd0[None], 0.3)


@pytest.mark.parametrize("threads", [1, 2, None])
def test_the_controller_takes_its_plants_threads_and_the_same_run(rrr, plan, threads) -> None:
    """The vectorized controller's batched RNEA runs on the plant's threads (a plant of one
    thread keeps the whole batch on one; None: chosen by the batch's size, 2 from 5000
    samples); the result does not depend on them."""
    from passive_arm.dynamics import default_threads

    runs = 600  # 6000 samples a call: two threads by default
    q0, qd0 = initial_joints(plan, TRACKING_START)
    controller = make_controller(plan, "flat", 1e-3, safety=False)
    plant = PinocchioPlant(rrr, PlantErrors(np.linspace(0.99, 1.01, runs)), threads=threads)
    Q0, QD0 = np.repeat(q0[None], runs, 0), np.repeat(qd0[None], runs, 0)
    result = simulate_batch(controller, Q0, QD0, 0.02, plant)
    used = controller._linearization.threads
    assert used == (default_threads(10 * runs) if threads is None else threads)
    one = simulate_batch(controller, Q0, QD0, 0.02, PinocchioPlant(rrr, plant.errors, threads=1))
    np.testing.assert_allclose(result.tau, one.tau, rtol=0, atol=1e-9)
