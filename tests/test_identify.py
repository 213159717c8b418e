"""Identification: the regressor and base parameters are exact, an exact run gives back the URDF,
a noisy run of a perturbed plant gives back the plant, and the identified arm plans."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import passive_arm
from passive_arm import REST_TO_REST, Arm, load_arm, make_plant, simulate_open_loop
from passive_arm.exceptions import (
    InvalidNumberError,
    MissingJointError,
    PoorExcitationError,
    RunTooShortError,
    URDFDynamicsWarning,
)
from passive_arm.identify import ZeroPhaseFilter, base_parameters
from passive_arm.identify.excitation import ExcitationPlan, excitation_plan
from passive_arm.identify.filtering import central_derivatives
from passive_arm.identify.physical import _shaped, complete, is_rigid_body
from passive_arm.identify.recording import record_excitation
from passive_arm.identify.regressor import inertial_parameters, torque_regressor
from passive_arm.plants import PlantErrors, perturbed
from passive_arm.recordings import RecordedRun, recorded_run


def _random_states(arm: Arm, n: int, seed: int = 1) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    low = np.maximum(arm.lower_limits, -3.0)
    high = np.minimum(arm.upper_limits, 3.0)
    return rng.uniform(low, high, (n, 3)), rng.normal(size=(n, 3)), rng.normal(size=(n, 3))


@pytest.mark.parametrize("name", ["rrr", "rpr", "prr", "ppr"])
def test_the_base_regressor_gives_every_torque(arms: dict[str, Arm], name: str) -> None:
    arm = arms[name]
    q, qd, qdd = _random_states(arm, 30)
    Y = torque_regressor(arm, q, qd, qdd)
    rnea = passive_arm.inverse_dynamics(arm, q, qd, qdd)
    assert np.max(np.abs(Y @ inertial_parameters(arm) - rnea)) <= 1e-10 * np.abs(rnea).max()
    base = base_parameters(arm)
    pi = np.random.default_rng(2).normal(size=30)  # any parameters, physical or not
    full, reduced = Y @ pi, Y[:, :, list(base.kept)] @ base.of(pi)
    assert np.max(np.abs(full - reduced)) <= 1e-9 * np.abs(full).max()
    stacked = Y[:, :, list(base.kept)].reshape(-1, base.count)
    assert np.linalg.matrix_rank(stacked) == base.count  # and no fewer would do
    assert base_parameters(arm, seed=5).kept == base.kept


def test_the_rrr_arm_has_the_textbook_base_parameters(rrr: Arm) -> None:
    assert base_parameters(rrr).names() == (
        "Izz_3", "mx_3", "my_3", "Izz_2 + 2.25 m_3", "mx_2 + 1.5 m_3", "my_2",
        "Izz_1 + 2.25 m_2 + 2.25 m_3",
    )  # fmt: skip


@pytest.fixture(scope="module")
def exact_run(rrr: Arm) -> RecordedRun:
    """The friction-free 3R arm under known torques, its positions exact."""

    def torques(t: float, q: np.ndarray, qd: np.ndarray) -> list[float]:
        return [30 * np.sin(1.3 * t) + 10 * np.sin(3.1 * t) - 5 * qd[0],
                8 * np.sin(2.1 * t) + 3 * np.cos(4.3 * t) - 2 * qd[1]]  # fmt: skip

    t, q, qd = simulate_open_loop(rrr, [0.1, 0.5, 0.2], [0.0, 0.0, 0.0], torques, 3.0, 1e-3)
    tau = [torques(tk, qk, vk) for tk, qk, vk in zip(t, q, qd, strict=True)]
    return recorded_run(t, q, tau, rrr.joint_names, source="exact")


@pytest.fixture(scope="module")
def exact(rrr: Arm, exact_run: RecordedRun) -> passive_arm.identify.Identification:
    # the torques are exact at each sample (no zero-order hold): no delay between them
    return passive_arm.identify(rrr, exact_run, smoothing=None, min_speed=0.0, torque_delay=0.0)


def test_an_exact_run_gives_back_the_urdf(rrr: Arm, exact) -> None:
    r = exact.base.count
    truth = exact.base.of(inertial_parameters(rrr))
    scale = np.maximum(np.abs(truth), 1e-3 * np.abs(truth).max())
    assert np.max(np.abs(exact.fit.values[:r] - truth) / scale) <= 1e-6
    assert np.max(np.abs(exact.fit.values[r:])) <= 1e-6  # no friction
    assert exact.K.value == pytest.approx(rrr.K, rel=1e-6) and exact.K.determined
    # the data agree with the URDF, so the completion gives all 30 of its values
    prior = inertial_parameters(rrr)
    assert np.max(np.abs(exact.inertial - prior)) <= 1e-6 * np.abs(prior).max()
    assert exact.problems == ()


def test_the_completion_meets_the_data_and_follows_the_centres_of_mass(rrr: Arm) -> None:
    """A heavier plant with the URDF's centres of mass: the masses the data do not fix alone
    come back exactly through the first moments they do fix."""
    base = base_parameters(rrr)
    truth = inertial_parameters(perturbed(rrr, 1.3))
    done = complete(base, base.of(truth), inertial_parameters(rrr))
    assert np.max(np.abs(base.of(done.parameters) - base.of(truth))) <= 1e-12
    assert done.parameters[[10, 20]] == pytest.approx(truth[[10, 20]], rel=1e-9)  # m2, m3
    assert done.gain @ base.of(truth) + done.offset == pytest.approx(done.parameters, abs=1e-12)


def test_a_rod_with_a_smaller_in_plane_moment_is_reshaped_into_a_rigid_body() -> None:
    rod = np.diag([5e-5, 0.0833, 0.0833])  # thin rod along x about its centre
    normal = np.array([0.0, 0.0, 1.0])
    wrong = rod.copy()
    wrong[2, 2] = 0.05  # the in-plane moment the data gave: no rigid body with the rest kept
    assert not is_rigid_body(wrong)
    shaped = _shaped(rod, 0.05, normal)
    assert shaped is not None and is_rigid_body(shaped)
    assert shaped[2, 2] == pytest.approx(0.05, rel=1e-12)


def test_the_arm_round_trips_its_parameters(rrr: Arm) -> None:
    same = rrr.with_parameters(rrr.parameters)
    q = [0.3, -1.0, 2.0]
    assert np.array_equal(same.mass_matrix(q), rrr.mass_matrix(q)) and same.K == rrr.K


def test_the_filter_has_zero_phase_and_the_differences_fourth_order() -> None:
    rate = 1000.0
    t = np.arange(0.0, 4.0, 1.0 / rate)
    signal = np.sin(2 * np.pi * 0.7 * t)[:, None]
    smooth = ZeroPhaseFilter(10.0).apply(signal, rate)
    inner = slice(500, -500)
    assert np.max(np.abs(smooth - signal)[inner]) <= 1e-6  # no lag, no loss below the cutoff
    errors = []
    for step in (0.02, 0.01):
        grid = np.arange(0.0, 4.0, step)
        _, second = central_derivatives(np.sin(3.0 * grid), step)
        errors.append(np.max(np.abs(second + 9.0 * np.sin(3.0 * grid))[2:-2]))
    assert 14.0 < errors[0] / errors[1] < 18.0  # halving the step divides the error by 16


@pytest.fixture(scope="module")
def motion(rrr: Arm) -> ExcitationPlan:
    return excitation_plan(rrr, 6.0, harmonics=3, candidates=2)


def test_the_excitation_keeps_its_limits_and_starts_and_ends_at_rest(
    rrr: Arm, motion: ExcitationPlan
) -> None:
    q, qd, qdd = motion.actuated(motion.times(500.0))
    low, high = np.maximum(rrr.lower_limits[:2], -np.pi), np.minimum(rrr.upper_limits[:2], np.pi)
    margin = 0.1 * (high - low)
    assert np.all(q >= low + margin - 1e-12) and np.all(q <= high - margin + 1e-12)
    assert np.all(np.abs(qd) <= 0.5 * np.asarray(rrr.model.velocityLimit[:2]) + 1e-9)
    for k in (0, -1):
        assert np.allclose(q[k], motion.centre, atol=1e-12) and np.allclose(qd[k], 0, atol=1e-12)
        assert np.allclose(qdd[k], 0.0, atol=1e-9)
    assert 1.0 < motion.condition < 100.0


def test_a_perturbed_arm_is_identified_from_encoders_and_noisy_torques(
    rrr: Arm, motion: ExcitationPlan, tmp_path: Path
) -> None:
    errors = PlantErrors(mass_scale=1.2, K_scale=0.9, passive_damping=0.02, friction=(2, 2, 0.02))
    plant = make_plant(rrr, "pinocchio", errors, torque_noise=0.5, encoder_counts=2**17)
    run = record_excitation(motion, plant, period=2e-3)  # a 500 Hz log
    steps = 2 * np.pi / 2**17
    assert np.allclose(run.q / steps, np.round(run.q / steps), atol=1e-6)  # whole counts
    found = passive_arm.identify(rrr, run)
    truth = perturbed(rrr, 1.2, 0.9)
    assert found.K.value == pytest.approx(truth.K, rel=0.01)
    assert abs(found.K.value - truth.K) < 5 * found.K.standard_error + 1e-4
    assert found.inertial[[10, 20]] == pytest.approx([6.0, 1.2], rel=0.02)  # m2, m3
    friction = found.joint_friction
    assert friction.friction[:2] == pytest.approx((2.0, 2.0), rel=0.1)
    assert friction.damping[2] == pytest.approx(0.02, rel=0.1)
    assert found.problems == ()
    found.write_urdf(tmp_path / "identified.urdf")
    with pytest.warns(URDFDynamicsWarning, match="declares damping"):  # the identified friction
        arm = load_arm(tmp_path / "identified.urdf")
    assert abs(arm.K - found.K.value) <= 1e-12 * arm.K
    q = [0.4, 1.1, -2.0]
    assert np.allclose(arm.mass_matrix(q), found.arm.mass_matrix(q), rtol=1e-12, atol=1e-12)
    sample = REST_TO_REST.plan(arm).sample(np.linspace(0.0, 10.0, 201))
    assert np.abs(sample.tau[:, 2]).max() < 1e-8
    _the_rest_is_untouched(rrr.urdf_path.read_text(), (tmp_path / "identified.urdf").read_text())


def _the_rest_is_untouched(before: str, after: str) -> None:
    """The two files agree once the inertials and dynamics are taken out (and the whitespace
    their removal leaves)."""

    def rest(text: str) -> str:
        text = re.sub(r"<inertial>.*?</inertial>", "", text, flags=re.S)
        return re.sub(r"\s+", " ", re.sub(r"<dynamics[^>]*/>", "", text))

    assert rest(before) == rest(after)
    assert before.count("<!--") == after.count("<!--")


def test_bad_runs_get_clear_errors(rrr: Arm, exact_run: RecordedRun) -> None:
    short = recorded_run(exact_run.t[:100], exact_run.q[:100], exact_run.tau[:100])
    with pytest.raises(RunTooShortError, match=r"it lasts 0.099 s \(100 samples\), but the filter"):
        passive_arm.identify(rrr, short)
    other = recorded_run(exact_run.t, exact_run.q, exact_run.tau, ("a", "joint2", "joint3"))
    with pytest.raises(MissingJointError, match="no joint named 'joint1'"):
        passive_arm.identify(rrr, other)
    with pytest.raises(InvalidNumberError, match="torque_delay"):
        passive_arm.identify(rrr, exact_run, torque_delay=-1.0)
    still = recorded_run(exact_run.t, np.ones_like(exact_run.q), exact_run.tau)
    with pytest.raises(RunTooShortError, match="0 equations are left after filtering"):
        passive_arm.identify(rrr, still)
    swing = exact_run.q.copy()
    swing[:, :2] = 0.3  # only the passive joint moves: its link's scale is not determined
    with pytest.raises(PoorExcitationError, match="record a run of an excitation motion"):
        passive_arm.identify(rrr, recorded_run(exact_run.t, swing, exact_run.tau), min_speed=0.0)


def test_the_module_is_the_function(rrr: Arm, exact_run: RecordedRun) -> None:
    found = passive_arm.identify(rrr, exact_run, smoothing=None, torque_delay=0.0)
    same = passive_arm.identify.identify(rrr, exact_run, smoothing=None, torque_delay=0.0)
    assert found.K.value == same.K.value
    assert pin.Inertia(found.parameters.inertias[2]).mass == pytest.approx(1.0, rel=1e-6)
