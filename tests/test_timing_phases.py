"""Timing under limits (no shorter duration works, checked by brute force) and phased plans."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import REST_TO_REST, LinkState, PassiveArmError, SingularityError, plan_motion
from passive_arm.exceptions import InfeasibleTimingError, NotATranslationError
from passive_arm.phases import Segment, plan_phases, pure_translation
from passive_arm.timing import check_limits, scale_to_limits, shortest_duration, time_scaled

TORQUE, VELOCITY = (100.0, 30.0), 3.0


def test_shortest_duration_meets_the_limits_and_nothing_shorter_does(rrr) -> None:
    task = REST_TO_REST
    timed = shortest_duration(
        rrr, task.start, task.goal, torque_limit=TORQUE, velocity_limit=VELOCITY
    )
    T = timed.plan.duration
    sample = timed.plan.sample(timed.plan.times(4001))  # denser than the routine's own check
    assert np.all(np.abs(sample.tau[:, :2]) <= np.array(TORQUE) * (1 + 1e-3))
    assert np.all(np.abs(sample.joints.qd) <= VELOCITY * (1 + 1e-3))
    for duration in np.linspace(0.2, 0.99 * T, 120):  # brute force below the answer
        try:
            plan = plan_motion(rrr, task.start, task.goal, float(duration))
        except PassiveArmError:
            continue
        assert not check_limits(plan, TORQUE, VELOCITY, 1001)[0], duration


def test_impossible_limits(rrr) -> None:
    with pytest.raises(InfeasibleTimingError, match="no duration up to 12 s meets the limits"):
        shortest_duration(
            rrr, REST_TO_REST.start, REST_TO_REST.goal, torque_limit=(0.01, 0.01), longest=12.0
        )


def test_pure_translation_needs_two_phases(rrr) -> None:
    start, goal = LinkState(0.5, 1.0, 0.0), LinkState(1.5, 1.0, 0.0)
    with pytest.raises(SingularityError, match="split the motion in two phases"):
        plan_motion(rrr, start, goal, 10.0)
    phased = pure_translation(rrr, start, goal, 10.0)
    parts = phased.sample(phased.times(1001))
    assert len(parts) == 2
    for _, sample in parts:
        assert np.max(np.abs(sample.tau[:, 2])) < 1e-8
        assert np.allclose(sample.link.theta, 0.0)  # the link only translates
        assert np.allclose(np.abs(sample.link.gamma), 0.04)  # 4 d / T^2, far from zero
    (_, first), (_, second) = parts
    assert first.link.x[0] == pytest.approx(0.5) and second.link.x[-1] == pytest.approx(1.5)
    assert second.link.xd[-1] == pytest.approx(0.0, abs=1e-12)
    # positions and velocities continue across the junction; xi changes sign there
    junction = phased.plans[0].joints([5.0]), phased.plans[1].joints([0.0])
    assert np.allclose(junction[0].q, junction[1].q) and np.allclose(junction[0].qd, junction[1].qd)
    assert np.sign(phased.plans[0].xi[1]) == -np.sign(phased.plans[1].xi[0])


def test_via_point_on_a_plan_reproduces_it(rrr) -> None:
    """Split at t = 5 s with the plan's own state and (xi, eta) there, the two degree-7 segments
    meet the same boundary conditions as the plan's restrictions, so they are the same curves."""
    plan = REST_TO_REST.plan(rrr)
    link = plan.link([5.0])
    via = LinkState(
        float(link.x[0]), float(link.y[0]), float(link.theta[0]),
        float(link.xd[0]), float(link.yd[0]), float(link.thetad[0]),
    )  # fmt: skip
    xi, eta = float(link.xi[0]), float(link.eta[0])
    phased = plan_phases(
        rrr,
        [
            Segment(REST_TO_REST.start, via, 5.0, (plan.xi[0], xi), (plan.eta[0], eta)),
            Segment(via, REST_TO_REST.goal, 5.0, (xi, plan.xi[1]), (eta, plan.eta[1])),
        ],
    )
    times = np.linspace(0.0, 10.0, 2001)
    parts = phased.sample(times)
    q = np.vstack([sample.joints.q for _, sample in parts])
    tau = np.vstack([sample.tau for _, sample in parts])
    whole = plan.sample(times)
    assert np.allclose(q, whole.joints.q, atol=1e-8)  # angles continue across the via point
    assert np.allclose(tau, whole.tau, atol=1e-6)


def test_pure_translation_must_be_along_the_link(rrr) -> None:
    with pytest.raises(ValueError, match="along its own axis") as info:
        pure_translation(rrr, LinkState(0.5, 1.0, 0.0), LinkState(0.5, 2.0, 0.0), 10.0)
    assert isinstance(info.value, NotATranslationError)
    assert info.value.goal[:2] == (0.5, 2.0)


def test_time_scaling_keeps_the_path_and_scales_torques_by_k_squared(rrr) -> None:
    plan = REST_TO_REST.plan(rrr)
    scaled = time_scaled(plan, 14.0)
    k = 10.0 / 14.0
    t = np.linspace(0.0, 10.0, 401)
    before, after = plan.sample(t), scaled.sample(t / k)
    assert np.allclose(after.flat[:, 0], before.flat[:, 0], atol=1e-12)  # the same CP path
    assert np.allclose(after.tau, k**2 * before.tau, atol=1e-9)  # no gravity: tau ~ k^2
    assert np.allclose(after.joints.qd, k * before.joints.qd, atol=1e-12)
    assert np.allclose(after.link.gamma, k**2 * before.link.gamma, atol=1e-12)


def test_scale_to_limits_makes_the_binding_limit_tight(rrr) -> None:
    timed = scale_to_limits(REST_TO_REST.plan(rrr), TORQUE, VELOCITY)
    sample = timed.plan.sample(timed.plan.times(4001))
    speed = np.max(np.abs(sample.joints.qd))
    torque = np.max(np.abs(sample.tau[:, :2]) / np.array(TORQUE))
    assert speed <= VELOCITY * (1 + 1e-9) and torque <= 1 + 1e-9
    assert max(speed / VELOCITY, torque) == pytest.approx(1.0, rel=1e-6)
    # re-timing the path beats re-planning with the same xi here
    assert (
        timed.plan.duration
        < shortest_duration(
            rrr,
            REST_TO_REST.start,
            REST_TO_REST.goal,
            torque_limit=TORQUE,
            velocity_limit=VELOCITY,
        ).plan.duration
    )


def test_time_scaling_refuses_gravity(tmp_path) -> None:
    from pathlib import Path

    from passive_arm import TimingOptionsError, load_arm

    text = (Path(__file__).parents[1] / "urdf" / "rrr.urdf").read_text()
    path = tmp_path / "vertical.urdf"
    path.write_text(text.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 1 0"/>'))
    arm = load_arm(path)
    plan = plan_motion(arm, LinkState(1.0, 1.0, -1.2), LinkState(1.5, 0.8, -1.8), 3.0, (-9, -9))
    with pytest.raises(TimingOptionsError, match="only without gravity"):
        scale_to_limits(plan, TORQUE)
