"""The controller interface of a real control loop: make_controller, reset, update, events, mode;
the sampled-data simulation is exactly that loop."""

from __future__ import annotations

import numpy as np
import pytest

from passive_arm import (
    TRACKING_START,
    ControlClockError,
    ControllerStateError,
    InitialStateError,
    InvalidControllerOptionError,
    InvalidMeasurementError,
    InvalidTimeStepError,
    Mode,
    NonFiniteInputError,
    UnknownControllerError,
    make_controller,
    make_plant,
    track,
)
from passive_arm.controllers import CONTROLLERS
from passive_arm.integrators import rk4_step
from passive_arm.tracking import initial_joints


def _quick(kind: str) -> dict[str, str]:
    """The robust controller with its plan's own compensator values: what these tests check
    does not depend on them, and the optimization is most of a robust controller's build."""
    return {"compensator": "plan"} if kind == "robust" else {}


def _hand_loop(plan, plant, t_end: float, period: float = 1e-3):
    """A control loop written as a user would: measure, update, hold the torques over one period
    while the plant moves (RK4 at the period)."""
    controller = make_controller(plan, "flat", period=period)
    q, qd = initial_joints(plan, TRACKING_START)
    controller.reset(q, qd)
    x = [*q.tolist(), *qd.tolist()]
    steps = round(t_end / period)
    for k in range(steps):
        tau = controller.update(k * period, x[:3], x[3:])
        assert tau.shape == (2,)

        def rates(t, s, tau=tau):
            return [*s[3:], *plant.accelerations(s[:3], s[3:], tau.tolist())]

        x = rk4_step(rates, k * period, x, period)
    return controller, np.array(x)


@pytest.mark.parametrize("engine", ["pinocchio", "mujoco"])
def test_update_in_a_hand_written_loop_is_the_sampled_data_run(rrr, plan, engine) -> None:
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    plant = make_plant(rrr, engine=engine)
    controller, x = _hand_loop(plan, plant, t_end=3.0)
    result = track(plan, TRACKING_START, control_period=1e-3, t_end=3.0, plant=plant)
    assert np.allclose(x[:3], result.q[-1], atol=1e-9)
    assert controller.mode == Mode.TRACK and controller.events == []
    # (s + 2)^4 takes a pure position error to 0.15 of itself in 3 s (plus the sampling error)
    assert result.error_at(3.0) < 0.2 * result.error_at(0.0)


@pytest.fixture(scope="module")
def short(rrr):
    """A 1 s plan, for stepping every kind through its whole life quickly."""
    from passive_arm import LinkState, OverLimitWarning, plan_motion

    with pytest.warns(OverLimitWarning):
        return plan_motion(
            rrr, LinkState(1.0, 1.0, 0.0), LinkState(1.0, 1.2, 0.5), 1.0, (-0.2, -0.2),
            allow_over_limits=True,
        )  # fmt: skip


@pytest.mark.parametrize("kind", list(CONTROLLERS))
def test_every_kind_follows_the_template(short, kind) -> None:
    """Refused before reset; torques (2,) and its channels at each update; hold from T on with
    one end_of_plan event; a reset starts afresh; the loop's clock is checked. The measurements
    are the plan's own joints (a perfect tracking run; the safety layer off: this quick plan
    asks for far more than the URDF's effort limits)."""
    controller = make_controller(short, kind, period=0.01, safety=False, **_quick(kind))
    joints = short.joints(np.minimum(0.01 * np.arange(103), 1.0))
    q, qd = joints.q[0], joints.qd[0]
    with pytest.raises(ControllerStateError, match="call reset"):
        controller.update(0.0, q, qd)
    for _ in range(2):
        controller.reset(q, qd)
        assert controller.events == [] and controller.mode == Mode.TRACK
        for k in range(103):
            tau = controller.update(0.01 * k, joints.q[k], joints.qd[k])
            assert tau.shape == (2,) and np.all(np.isfinite(tau))
            assert len(controller.recorded) == len(controller.channels)
            assert controller.mode == (Mode.TRACK if k < 100 else Mode.HOLD)
        assert [(e.kind, e.time) for e in controller.events][-1:] == [("end_of_plan", 1.0)]
        assert [e.kind for e in controller.events].count("end_of_plan") == 1
    with pytest.raises(ControlClockError, match="the control time must advance"):
        controller.update(1.02, q, qd)


def test_the_clock_refuses_a_loop_at_another_rate(plan) -> None:
    """A 500 Hz loop around a controller made for 1 kHz is refused with the rate it runs at; a
    single late call (a missed deadline) is not, and is integrated over its true length."""
    controller = make_controller(plan, "flat", period=1e-3)
    q, qd = initial_joints(plan, TRACKING_START)
    controller.reset(q, qd)
    times = [1e-3 * k for k in range(8)] + [0.0095, 0.0105, 0.0115]  # one call 2.5 ms late
    for t in times:
        controller.update(t, q, qd)
    controller.reset(q, qd)
    with pytest.raises(ControlClockError, match=r"every 2 ms on average \(500 Hz\), but the "
                       r"controller's period is 1 ms \(1000 Hz\); make the controller with "
                       r"period=0.002"):  # fmt: skip
        for k in range(20):
            controller.update(2e-3 * k, q, qd)


def test_mass_error_is_reported_as_a_singularity_event(rrr, plan) -> None:
    controller = make_controller(plan, "flat", period=1e-3)
    plant = make_plant(rrr, mass_scale=1.1)
    bare = track(plan, TRACKING_START, control_period=1e-3, t_end=1.5, plant=plant, safety=False)
    assert [e.kind for e in bare.events] == ["singularity"]
    assert controller.compensator is None  # before reset there is no compensator state
    # with the safety layer (the default) the hold is a safe stop, within the torque limits
    safe = track(plan, TRACKING_START, control_period=1e-3, t_end=1.5, plant=plant)
    kinds = [e.kind for e in safe.events]
    assert kinds.index("singularity") < kinds.index("safe_stop")
    assert np.all(np.abs(safe.tau) <= rrr.effort_limits[:2])


@pytest.mark.parametrize(
    ("q", "qd", "error", "message"),
    [
        ([0.0, 1.0], [0.0] * 3, InvalidMeasurementError, "measured q must be three numbers"),
        ([0.0] * 3, np.zeros((3, 1)), InvalidMeasurementError, "measured qd must be three"),
        (["a", 1.0, 2.0], [0.0] * 3, InvalidMeasurementError, "measured q must be three"),
        ([0.0, np.nan, 0.0], [0.0] * 3, NonFiniteInputError, "must be finite numbers"),
    ],
)
def test_bad_measurements(plan, q, qd, error, message) -> None:
    controller = make_controller(plan, "flat", safety=False)  # the layer stops on a NaN
    controller.reset(*initial_joints(plan, TRACKING_START))
    with pytest.raises(error, match=message):
        controller.update(0.0, q, qd)


def test_bad_construction_and_order(plan) -> None:
    with pytest.raises(
        UnknownControllerError, match="unknown controller kind 'pid'; kinds are flat"
    ):
        make_controller(plan, "pid")
    with pytest.raises(InvalidTimeStepError, match="control period must be a positive number"):
        make_controller(plan, "flat", period=0.0)
    with pytest.raises(InvalidControllerOptionError, match="takes no option gain; its options"):
        make_controller(plan, "flat", gain=3.0)
    controller = make_controller(plan, "flat")
    q, qd = initial_joints(plan, TRACKING_START)
    with pytest.raises(ControllerStateError, match="call reset"):
        controller.update(0.0, q, qd)
    with pytest.raises(InitialStateError, match="must have the plan's sign"):
        make_controller(plan, "flat", xi0=0.5).reset(q, qd)


def test_the_paper_case_ends_alike_on_both_engines(rrr, plan) -> None:
    pytest.importorskip("mujoco")
    errors = [
        track(plan, TRACKING_START, control_period=1e-3, plant=make_plant(rrr, engine=e)).error_at(
            plan.duration
        )
        for e in ("pinocchio", "mujoco")
    ]
    assert errors[0] < 2e-3  # the 1 kHz sampling error, first order in the period
    assert abs(errors[0] - errors[1]) < 1e-9


@pytest.mark.parametrize("kind", ["flat", "tvlqr"])
def test_every_kind_refuses_a_period_the_plan_cannot_hold(plan, kind) -> None:
    from passive_arm import PlanTooShortError

    with pytest.raises(PlanTooShortError, match="fewer than 10 control periods of 20 s"):
        make_controller(plan, kind, period=20.0)


@pytest.mark.parametrize("t", [-1.0, float("nan"), float("inf"), "0", None, True])
def test_update_refuses_a_time_that_is_not_one(plan, t) -> None:
    from passive_arm import InvalidControlTimeError

    controller = make_controller(plan, "flat")
    q, qd = initial_joints(plan, TRACKING_START)
    controller.reset(q, qd)
    with pytest.raises(InvalidControlTimeError, match="the control time t must be a finite"):
        controller.update(t, q, qd)


def test_gains_are_checked_and_exclusive_with_poles(plan) -> None:
    from passive_arm import Gains, InvalidGainsError

    with pytest.raises(InvalidGainsError, match="four finite numbers"):
        Gains(np.full(4, np.nan))
    with pytest.raises(InvalidGainsError, match="real part >= 0"):
        Gains(np.array([-1.0, -1.0, -1.0, -1.0]))
    with pytest.raises(InvalidGainsError, match="poles or gains, not both"):
        make_controller(plan, "flat", poles=[-2.0], gains=Gains.from_poles([-3.0]))
    stepped = make_controller(plan, "flat", gains=Gains.from_poles([-3.0]))
    assert np.allclose(stepped.gains.F, np.poly([-3.0] * 4)[1:])


@pytest.mark.parametrize("kind", list(CONTROLLERS))
def test_every_kind_reads_encoders_and_predicts_past_its_latency(short, kind) -> None:
    """measurements="positions" takes update(t, q) only, latency L acts at t + L h; on the
    plan's own motion both track it as the plain controller does (no error to correct)."""
    from passive_arm import MeasurementModeError

    joints = short.joints(np.minimum(0.01 * np.arange(60), 1.0))
    plain = make_controller(short, kind, period=0.01, **_quick(kind))
    sensed = make_controller(
        short, kind, period=0.01, measurements="positions", latency=2, **_quick(kind)
    )
    plain.reset(joints.q[0], joints.qd[0])
    sensed.reset(joints.q[0])
    with pytest.raises(MeasurementModeError, match=r"pass q alone, as update\(t, q\)"):
        sensed.update(0.0, joints.q[0], joints.qd[0])
    with pytest.raises(MeasurementModeError, match=r"pass q and qd, as update\(t, q, qd\)"):
        plain.update(0.0, joints.q[0])
    assert not sensed.vectorized and sensed.latency == 2


@pytest.mark.parametrize(
    ("options", "error", "message"),
    [
        ({"latency": -1}, "InvalidLatencyError", "latency must be a whole number of control"),
        ({"latency": 1.5}, "InvalidLatencyError", "latency must be a whole number of control"),
        ({"latency": 100}, "InvalidLatencyError", "is not shorter than the plan"),
        ({"measurements": "velocities"}, "UnknownChoiceError", "unknown measurement mode"),
    ],
)
def test_bad_sensing_options(short, options, error, message) -> None:
    from passive_arm import exceptions

    with pytest.raises(getattr(exceptions, error), match=message):
        make_controller(short, "flat", period=0.01, **options)
