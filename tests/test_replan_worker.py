"""The robust controller's deferred re-plans: a worker process gives the same run as the same
re-plans computed in the update call, the update calls of a worker run compute none, a deferred
run still reaches the goal, and the options are checked."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from passive_arm import (
    TRACKING_START,
    InvalidControllerSettingError,
    RobustController,
    make_controller,
    make_plant,
    simulate,
)
from passive_arm.controllers import replanning
from passive_arm.controllers.replanning import Replan
from passive_arm.tracking import initial_joints

PLANT = {"mass_scale": 1.1, "K_scale": 1.05, "passive_damping": 0.01}


@pytest.fixture(scope="module")
def boundary(plan):
    """The compensator values, found once (the optimization is the costly part of a build)."""
    controller = make_controller(plan, "robust")
    assert isinstance(controller, RobustController)
    return controller.boundary


def _robust(plan, boundary, **options) -> RobustController:
    controller = make_controller(plan, "robust", compensator=boundary, **options)
    assert isinstance(controller, RobustController)
    return controller


def _run(controller, plan, t_end):
    q0, qd0 = initial_joints(plan, TRACKING_START)
    return simulate(controller, q0, qd0, t_end, plant=make_plant(plan.arm, **PLANT), dt=1e-3)


def test_a_worker_process_gives_the_run_of_the_same_deferred_replans(
    plan, boundary, monkeypatch
) -> None:
    inline = _robust(plan, boundary, replan_delay=10)
    expected = _run(inline, plan, 1.5)
    worker = _robust(plan, boundary, replan_delay=10, replan_worker=True)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    worker.reset(q0, qd0)  # the worker process starts (and plans the first reference) here
    computed = []
    original = replanning.Replanner.best
    monkeypatch.setattr(replanning.Replanner, "best", lambda *a: computed.append(a) or original(*a))
    result = _run(worker, plan, 1.5)
    assert computed == []  # no re-plan in this process: each came from the worker
    np.testing.assert_array_equal(result.tau, expected.tau)
    assert worker.reference[0] == inline.reference[0] > 1.0  # the same re-plans adopted
    worker.close()


def test_a_deferred_replan_starts_where_it_was_measured(plan, boundary) -> None:
    """The first re-plan is made by reset, before the first period; a later one is adopted
    ``replan_delay`` periods after its request but starts at the request's time."""
    controller = _robust(plan, boundary, replan_delay=10)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    controller.reset(q0, qd0)
    t_ref, reference = controller.reference
    assert t_ref == 0.0 and isinstance(reference, Replan)
    plant = make_plant(plan.arm, **PLANT)
    simulate(controller, q0, qd0, 0.105, plant=plant, dt=1e-3)  # the request at 0.1 s is out
    assert controller.reference[0] == 0.0
    simulate(controller, q0, qd0, 0.115, plant=plant, dt=1e-3)  # adopted at 0.11 s
    assert controller.reference[0] == pytest.approx(0.1)


def test_deferred_replans_reach_the_goal(plan, boundary) -> None:
    from passive_arm import kinematics

    result = _run(_robust(plan, boundary, replan_delay=10), plan, plan.duration)
    kinds = [e.kind for e in result.events]
    assert "singularity" not in kinds and "diverged" not in kinds and "safe_stop" not in kinds
    cp = kinematics.cp_position(plan.arm, result.q[-1:])[0]
    assert np.linalg.norm(plan.flat([plan.duration])[0, 0] - cp) < 0.01


def test_closing_the_worker_during_a_run_stops_the_arm_safely(plan, boundary) -> None:
    """A worker closed during the run fails the next request with its own error, which the
    safety layer turns into a safe stop; ``with`` closes the controller at the block's end."""
    q0, qd0 = initial_joints(plan, TRACKING_START)
    with _robust(plan, boundary, replan_delay=10, replan_worker=True) as controller:
        controller.reset(q0, qd0)
        for k in range(1, 120):
            if k == 50:
                controller.close()
            controller.update(k * 1e-3, q0, qd0)
        kinds = [e.kind for e in controller.events]
        assert kinds[:2] == ["controller_error", "safe_stop"]
        assert "worker was closed" in controller.events[0].detail
    assert controller._service._process is None


def test_a_controller_with_a_worker_pickles_without_it(plan, boundary) -> None:
    controller = _robust(plan, boundary, replan_delay=5, replan_worker=True)
    copy = pickle.loads(pickle.dumps(controller))
    assert copy.replan_delay == 5 and copy._service is not controller._service


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"replan_delay": -1}, "option replan_delay must be a whole number of periods from 0"),
        ({"replan_delay": 2.5}, "option replan_delay must be a whole number of periods"),
        ({"replan_delay": 100}, r"from 0 to 99 \(fewer than the 100 periods between two"),
        ({"replan_delay": 5, "replan_period": None}, "0 with replan_period=None"),
        ({"replan_worker": True}, r"False with replan_delay = 0 \(give replan_delay >= 1"),
        ({"replan_worker": "yes", "replan_delay": 3}, "option replan_worker must be True or"),
    ],
)
def test_bad_deferral_options(plan, boundary, options, message) -> None:
    with pytest.raises(InvalidControllerSettingError, match=message):
        _robust(plan, boundary, **options)
