"""The batched closed loop is the single-run loop, run for many plants at once."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import REST_TO_REST, TRACKING_START, Plant, track
from passive_arm.batch import simulate_batch
from passive_arm.robustness import perturbed_arm
from passive_arm.tracking import initial_joints


@pytest.fixture(scope="module")
def plan(rrr):  # type: ignore[no-untyped-def]
    return REST_TO_REST.plan(rrr)


def test_batch_of_one_is_the_sampled_data_run(plan) -> None:  # type: ignore[no-untyped-def]
    q0, qd0 = initial_joints(plan, TRACKING_START)
    single = track(plan, TRACKING_START, dt=1e-3, control_period=2e-3, t_end=1.0)
    batch = simulate_batch(plan, q0[None], qd0[None], -0.1, 0.0, t_end=1.0, control_period=2e-3)
    assert np.allclose(batch.q[0], single.q[-1], atol=1e-10)
    assert np.allclose(batch.cp_error[:, 0], single.cp_error[::2], atol=1e-10)


def test_mass_scaled_runs_equal_perturbed_plants(rrr, plan) -> None:  # type: ignore[no-untyped-def]
    """Uniform scaling of masses and inertias is exactly ABA at torques / scale."""
    q0, qd0 = initial_joints(plan, TRACKING_START)
    scales = np.array([0.97, 1.0, 1.05])
    batch = simulate_batch(
        plan, np.repeat(q0[None], 3, 0), np.repeat(qd0[None], 3, 0), -0.1, 0.0,
        mass_scale=scales, t_end=1.0, control_period=2e-3,
    )  # fmt: skip
    for k, scale in enumerate(scales):
        plant = Plant(arm=perturbed_arm(rrr, mass_scale=float(scale)))
        single = track(plan, TRACKING_START, control_period=2e-3, t_end=1.0, plant=plant)
        assert np.allclose(batch.q[k], single.q[-1], atol=1e-9)
        events = [e.time for e in single.events if e.kind == "singularity"]
        if events:
            assert batch.singular[k] and batch.singular_time[k] == pytest.approx(events[0])
        else:
            assert not batch.singular[k]
