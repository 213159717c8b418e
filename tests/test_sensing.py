"""The sensing front end: the joint observer, the latency predictor and their input checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from passive_arm import REST_TO_REST, TRACKING_START, make_controller, make_plant
from passive_arm.controllers.observer import ModelStep, fusion_gains, observer_gains
from passive_arm.controllers.sensing import Sensing
from passive_arm.exceptions import (
    ControllerStateError,
    InvalidControllerSettingError,
    InvalidLatencyError,
    InvalidShapeError,
    MeasurementModeError,
    UnknownChoiceError,
)
from passive_arm.integrators import rk4_step
from passive_arm.tracking import initial_joints

H = 1e-3


@pytest.fixture(scope="module")
def plan(rrr):
    return REST_TO_REST.plan(rrr)


def _closed_loop(plan, sensing, steps, qd_guess=None, noise=0.0):
    """The flat controller on the exact plant through ``sensing``, the torques delayed by its
    latency (zero for the first L periods), the measured velocities with Gaussian ``noise``
    [rad/s] (and, with state measurements, the first one ``qd_guess`` off); the estimates given
    and the true states (N, 6) at t_1 .. t_N."""
    rng = np.random.default_rng(5)
    plant = make_plant(plan.arm)
    controller = make_controller(plan, "flat", period=H)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    x = [*q0.tolist(), *qd0.tolist()]
    positions = sensing.measurements == "positions"
    if positions:
        sensing.reset(x[:3], qd_guess)
    else:
        sensing.reset(x[:3], np.add(x[3:], 0.0 if qd_guess is None else qd_guess).tolist())
    controller.reset(x[:3], x[3:])
    queue = [[0.0, 0.0]] * sensing.latency
    estimates, states = [], []
    for k in range(steps):
        measured = None if positions else (np.array(x[3:]) + rng.normal(0.0, noise, 3)).tolist()
        q, qd = sensing.estimate(x[:3], measured)
        estimates.append([*q, *qd])
        tau = controller.update(k * H + sensing.lead, q, qd)
        sensing.sent(tau)
        queue.append(tau.tolist())
        applied = queue.pop(0)

        def rates(t, s, a=applied):
            return [*s[3:], *plant.accelerations(s[:3], s[3:], a)]

        x = rk4_step(rates, k * H, x, H)
        states.append(x)
    return np.array(estimates), np.array(states)


def test_gains_place_the_three_error_poles(rrr) -> None:
    l1, l2, l3 = observer_gains(60.0, H)
    A = np.array([[1.0, H, H * H / 2], [0.0, 1.0, H], [0.0, 0.0, 1.0]])
    error = (np.eye(3) - np.outer([l1, l2, l3], [1.0, 0.0, 0.0])) @ A
    poles = np.linalg.eigvals(error)
    assert np.allclose(poles, math.exp(-60.0 * H), atol=1e-4)  # a triple root: 1e-12 ** (1/3)
    assert np.allclose(np.poly(error), np.poly([math.exp(-60.0 * H)] * 3), atol=1e-12)


def test_velocity_estimate_converges_from_a_wrong_initial_velocity(plan) -> None:
    sensing = Sensing(plan.arm, H, "positions")
    estimates, states = _closed_loop(plan, sensing, 800, qd_guess=[0.5, -0.5, 1.0])
    error = np.abs(estimates[1:, 3:] - states[:-1, 3:]).max(axis=1)  # estimate k is of t_k
    assert error[0] > 0.4
    # poles at exp(-60 h): the error falls by e^-60 per second, t^2-weighted (a triple pole)
    assert error[100] < 0.1 * error[0]
    assert error[-50:].max() < 1e-9  # the exact model: the prediction is the plant's next state


@pytest.mark.parametrize(("measurements", "latency"), [("state", 3), ("positions", 2)])
def test_prediction_is_the_plant_state_latency_periods_ahead(plan, measurements, latency) -> None:
    sensing = Sensing(plan.arm, H, measurements, latency, duration=plan.duration)
    _, qd0 = initial_joints(plan, TRACKING_START)
    estimates, states = _closed_loop(plan, sensing, 300, qd_guess=qd0.tolist())
    # estimate k predicts t_{k+L}; states[j] is the state at t_{j+1}
    ahead = states[latency - 1 : len(states) - 1]
    assert np.abs(estimates[: len(ahead)] - ahead).max() < 1e-9
    assert sensing.lead == latency * H


def test_prediction_on_a_wrong_model_stays_near_the_full_integration(plan) -> None:
    """On a plant 10 % heavier than the model the incremental prediction (one RK4 step a period)
    stays within 0.1 % of the distance the state travels in the latency from the L periods
    integrated anew from the same measured state (4 L ABA calls). Without the check every L
    periods it is 0.26 % after 0.3 s, and grows on."""
    latency = 10
    sensing = Sensing(plan.arm, H, "state", latency, duration=plan.duration)
    plant = make_plant(plan.arm, mass_scale=1.1)
    controller = make_controller(plan, "tvlqr", period=H)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    x = [*q0.tolist(), *qd0.tolist()]
    sensing.reset(x[:3], x[3:])
    controller.reset(x[:3], x[3:])
    model = make_plant(plan.arm)
    queue = [[0.0, 0.0]] * latency
    gaps, travels = [], []
    for k in range(300):
        q, qd = sensing.estimate(x[:3], x[3:])
        full = x
        for tau_i in queue:  # the torques in flight, oldest first

            def model_rates(t, s, a=tau_i):
                return [*s[3:], *model.accelerations(s[:3], s[3:], a)]

            full = rk4_step(model_rates, 0.0, full, H)
        gaps.append(np.abs(np.subtract([*q, *qd], full)).max())
        travels.append(np.abs(np.subtract(full, x)).max())
        tau = controller.update(k * H + sensing.lead, q, qd)
        sensing.sent(tau)
        applied, queue = queue[0], [*queue[1:], tau.tolist()]

        def rates(t, s, a=applied):
            return [*s[3:], *plant.accelerations(s[:3], s[3:], a)]

        x = rk4_step(rates, k * H, x, H)
    assert max(gaps[latency:]) < 1e-3 * max(travels)


def test_state_without_latency_passes_the_measurement_through(rrr) -> None:
    sensing = Sensing(rrr, H)
    q, qd = [0.1, 0.2, 0.3], [0.0, 0.0, 0.0]
    sensing.reset(q, qd)
    got = sensing.estimate(q, qd)
    assert got[0] is q and got[1] is qd
    sensing.sent(np.zeros(2))


@pytest.mark.parametrize(
    ("latency", "message"),
    [
        (-1, "latency must be a whole number of control periods >= 0 (the torque returned at "
         "t_k reaches the motors at t_k+L), got -1; measure it on the bench and round it to "
         "periods of 0.001 s"),
        (1.5, "latency must be a whole number of control periods >= 0 (the torque returned at "
         "t_k reaches the motors at t_k+L), got 1.5; measure it on the bench and round it to "
         "periods of 0.001 s"),
        ("2", "latency must be a whole number of control periods >= 0 (the torque returned at "
         "t_k reaches the motors at t_k+L), got '2'; measure it on the bench and round it to "
         "periods of 0.001 s"),
        (10000, "a latency of 10000 periods (10 s) is not shorter than the plan (10 s): no "
         "torque computed would reach the motors before its end; plan a longer motion or "
         "reduce the latency"),
    ],
)  # fmt: skip
def test_bad_latency_is_refused(plan, latency, message) -> None:
    with pytest.raises(InvalidLatencyError) as info:
        Sensing(plan.arm, H, "state", latency, duration=plan.duration)
    assert str(info.value) == message
    assert isinstance(info.value, ValueError)


def test_whole_float_latency_is_taken(rrr) -> None:
    assert Sensing(rrr, H, "state", 2.0).latency == 2


def test_unknown_measurement_mode_is_refused(rrr) -> None:
    with pytest.raises(UnknownChoiceError, match=r"unknown measurement mode 'velocity'; "):
        Sensing(rrr, H, "velocity")
    with pytest.raises(UnknownChoiceError) as info:
        Sensing(rrr, H, "velocity")
    assert str(info.value) == "unknown measurement mode 'velocity'; choose 'state' or 'positions'"


def test_measurements_of_the_other_mode_are_refused(rrr) -> None:
    q = [0.1, 0.2, 0.3]
    positions = Sensing(rrr, H, "positions")
    positions.reset(q)
    with pytest.raises(MeasurementModeError) as info:
        positions.estimate(q, [0.0, 0.0, 0.0])
    assert str(info.value) == (
        "this controller measures joint positions only (measurements='positions'): pass q alone, "
        "as update(t, q); it estimates the velocities"
    )
    state = Sensing(rrr, H, "state", 1)
    with pytest.raises(MeasurementModeError) as info:
        state.reset(q)
    assert str(info.value) == (
        "this controller measures the whole state (measurements='state'): pass q and qd, as "
        "update(t, q, qd), or make it with measurements='positions'"
    )
    state.reset(q, [0.0, 0.0, 0.0])
    with pytest.raises(MeasurementModeError):
        state.estimate(q)


def test_calls_out_of_order_are_refused(rrr) -> None:
    sensing = Sensing(rrr, H, "positions", 1)
    q = [0.1, 0.2, 0.3]
    with pytest.raises(ControllerStateError, match=r"^call reset\(q, qd\) with the measured"):
        sensing.estimate(q)
    sensing.reset(q)
    with pytest.raises(ControllerStateError, match=r"^call estimate with this period's"):
        sensing.sent([0.0, 0.0])
    sensing.estimate(q)
    with pytest.raises(InvalidShapeError, match=r"^tau must be an array of shape \(2,\), got"):
        sensing.sent([0.0, 0.0, 0.0])
    with pytest.raises(ControllerStateError) as info:
        sensing.estimate(q)
    assert str(info.value) == (
        "call sent(tau) with the torque the controller returned before the next estimate"
    )


@pytest.mark.parametrize("mass_scale", [0.8, 1.25])
def test_a_mass_scale_given_to_the_model_is_the_scaled_arm(plan, mass_scale) -> None:
    """D8: the model with every inertia times s (what Sensing.use_model sets) steps as the plant
    of the scaled arm."""
    step = ModelStep(plan.arm, H)
    step.use(plan.arm, mass_scale)
    plant = make_plant(plan.arm, mass_scale=mass_scale)
    rng = np.random.default_rng(3)
    for _ in range(3):
        x = rng.normal(size=6).tolist()
        tau = rng.normal(size=2).tolist()

        def rates(t, s, a=tau):
            return [*s[3:], *plant.accelerations(s[:3], s[3:], a)]

        assert np.allclose(step(x, tau), rk4_step(rates, 0.0, x, H), atol=1e-13)


@pytest.mark.parametrize("options", [{"measurements": "positions"}, {"latency": 2}])
def test_the_continuous_loop_refuses_sensing_it_cannot_do(plan, options) -> None:
    """Inside every integrator stage the law sees the true state: an observer or a prediction
    there would be silently ignored, so the continuous loop refuses them."""
    from passive_arm import track
    from passive_arm.exceptions import InvalidControllerSettingError

    with pytest.raises(InvalidControllerSettingError, match="give a control period"):
        track(plan, TRACKING_START, t_end=0.1, **options)


def test_the_track_command_reads_encoders_and_predicts_its_latency(tmp_path) -> None:
    """--measurements positions --latency 2 on a plant with encoders and 2 periods of delay: the
    run goes, and on the exact model it keeps the paper's correction (the CP error falls)."""
    import csv

    from passive_arm.cli import main

    out = tmp_path / "run.csv"
    argv = ["track", "--control-period", "0.001", "--t-end", "2", "--measurements", "positions",
            "--latency", "2", "--plant-delay", "2", "--plant-encoder-counts", "131072",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    rows = list(csv.DictReader(out.open()))
    error = [
        math.hypot(float(r["cp_x"]) - float(r["cp_x_ref"]), float(r["cp_y"]) - float(r["cp_y_ref"]))
        for r in rows
    ]
    assert error[-1] < 0.5 * error[0]


def test_fusion_weighs_each_measurement_by_its_noise() -> None:
    """Velocities far noisier than the positions times the bandwidth barely move the estimate
    (the position-only filter then has its slowest pole at exp(-60 h), the bisection's target);
    velocities far better dominate it."""
    A = np.array([[1.0, H, H * H / 2], [0.0, 1.0, H], [0.0, 0.0, 1.0]])
    noisy = fusion_gains(60.0, H, 10.0)
    error = (np.eye(3) - np.outer(noisy.position, [1.0, 0.0, 0.0])) @ A
    assert np.abs(np.linalg.eigvals(error)).max() == pytest.approx(math.exp(-60.0 * H), abs=1e-4)
    weights = [fusion_gains(60.0, H, sigma).velocity.velocity for sigma in (1e-6, 1e-3, 0.1)]
    assert weights[0] > 0.9 and weights[0] > weights[1] > weights[2] and weights[2] < 1e-3
    assert noisy.velocity.velocity < 1e-6


def test_noisy_velocities_are_filtered_and_a_wrong_one_forgotten(plan) -> None:
    sensing = Sensing(plan.arm, H, "state", velocity_noise=0.05)
    estimates, states = _closed_loop(plan, sensing, 800, qd_guess=[0.5, -0.5, 1.0], noise=0.05)
    error = np.abs(estimates[1:, 3:] - states[:-1, 3:])
    assert error[0].max() > 0.4  # the first measurement's error, taken at first
    late = error[300:]
    assert np.sqrt(np.mean(late**2)) < 0.005  # a tenth of the measurement's noise
    assert late.max() < 0.02


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"measurements": "positions", "velocity_noise": 0.01}, "None with measurements='pos"),
        ({"velocity_noise": -0.1}, "a number from 1e-06 to 1000 .*, or None"),
        ({"velocity_noise": "high"}, "a number from 1e-06 to 1000"),
        ({"velocity_noise": 1e-200}, "a number from 1e-06 to 1000"),
        ({"velocity_noise": 1e200}, "a number from 1e-06 to 1000"),
    ],
)
def test_bad_velocity_noise_is_refused(rrr, options, message) -> None:
    with pytest.raises(InvalidControllerSettingError, match=message):
        Sensing(rrr, H, **options)


def test_velocity_noise_takes_numpy_numbers_and_names_the_kind(plan) -> None:
    assert Sensing(plan.arm, H, velocity_noise=np.float32(0.5)).velocity_noise == 0.5
    with pytest.raises(InvalidControllerSettingError, match="the 'tvlqr' controller's option"):
        make_controller(plan, "tvlqr", velocity_noise=-1.0)


@pytest.mark.parametrize("kind", ["flat", "tvlqr", "robust"])
def test_every_kind_takes_the_velocity_noise(plan, kind) -> None:
    quick = {"compensator": "plan"} if kind == "robust" else {}  # no optimization: not tested here
    controller = make_controller(plan, kind, velocity_noise=0.02, **quick)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    controller.reset(q0, qd0)
    assert np.all(np.isfinite(controller.update(0.0, q0, qd0)))
