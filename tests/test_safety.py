"""The safety layer: limits from the URDF, the monitor's checks, the safe stop's brake and its
stop distance, and the layer in every controller on the runs that fail without it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from passive_arm import (
    REST_TO_REST,
    TRACKING_START,
    ControllerStateError,
    EventKind,
    InvalidSafetyLimitError,
    InvalidTypeError,
    Mode,
    make_controller,
    make_plant,
    simulate,
)
from passive_arm.controllers import (
    Brake,
    Controller,
    FlatController,
    SafeStop,
    SafetyLimits,
    stop_distance,
)
from passive_arm.controllers.safety import RISE_TIME, PairConditioning
from passive_arm.kinematics import jacobian
from passive_arm.model import Arm
from passive_arm.simulation import TrackingResult
from passive_arm.tracking import initial_joints
from passive_arm.trajectory import Plan


@pytest.fixture(scope="module")
def plan(rrr: Arm) -> Plan:
    return REST_TO_REST.plan(rrr)


def test_limits_are_the_urdfs(rrr: Arm) -> None:
    limits = SafetyLimits.for_arm(rrr)
    effort = rrr.effort_limits[:2].tolist()
    velocity = rrr.model.velocityLimit.tolist()  # rrr.urdf: 10, 10, 100 in chain order
    assert list(limits.torque) == effort
    assert list(limits.torque_rate) == [e / RISE_TIME for e in effort]
    assert list(limits.speed) == velocity[:2] and limits.passive_speed == velocity[2]
    assert list(limits.lower) == rrr.lower_limits[:2].tolist()
    assert list(limits.upper) == rrr.upper_limits[:2].tolist()
    assert rrr.velocity_limits.tolist() == velocity


BAD_LIMITS = {
    "zero torque": (
        {"torque": (0.0, 300.0)},
        r"torque of joint 1 must be a positive finite number .*, got 0.0",
    ),
    "negative rate": (
        {"torque_rate": (1e4, -1.0)},
        r"torque_rate of joint 2 must be a positive finite number .*, got -1.0",
    ),
    "infinite speed": (
        {"speed": (math.inf, 10.0)},
        r"speed of joint 1 must be a positive finite number \(None switches a bound's check "
        r"off\), got inf",
    ),
    "NaN passive speed": ({"passive_speed": math.nan}, r"passive_speed must be .*, got nan"),
    "one torque": ({"torque": (1.0,)}, r"torque must be two positive finite numbers"),
    "text torque": ({"torque": ("a", 1.0)}, r"torque of joint 1 must be .*, got 'a'"),
    "conditioning of 1": ({"conditioning": 1.0}, r"conditioning must be a number in \(0, 1\)"),
    "lower above upper": (
        {"lower": (1.0, None), "upper": (0.5, None)},
        r"lower of joint 1 must be smaller than its upper limit 0.5 by more than twice",
    ),
    "NaN position": ({"upper": (math.nan, 1.0)}, r"upper of joint 1 must be a finite position"),
    "negative margin": (
        {"position_margin": (-0.1, 0.0)},
        r"position_margin of joint 1 must be a finite number >= 0",
    ),
    "unknown limit": ({"stroke": 1.0}, r"stroke must be one of the limits torque, torque_rate"),
}


@pytest.mark.parametrize("case", sorted(BAD_LIMITS))
def test_bad_limits_are_refused_by_name(rrr: Arm, case: str) -> None:
    overrides, message = BAD_LIMITS[case]
    with pytest.raises(InvalidSafetyLimitError, match=message) as error:
        SafetyLimits.for_arm(rrr, **overrides)
    assert "SafetyLimits.for_arm(arm)" in str(error.value)


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"deceleration": (0.0, 1.0)}, r"brake deceleration of joint 1 must be .*, got 0.0"),
        ({"deceleration": (1.0, 1.0), "time_constant": math.nan}, r"time_constant .*, got nan"),
        ({"deceleration": (1.0, 1.0), "rest_speed": -1.0}, r"rest_speed .*, got -1.0"),
        ({"deceleration": 1.0}, r"deceleration must be two positive finite numbers"),
    ],
)
def test_bad_brakes_are_refused(settings: dict[str, object], message: str) -> None:
    with pytest.raises(InvalidSafetyLimitError, match=message):
        Brake(**settings)


def test_a_brake_needs_a_torque_or_speed_limit_to_derive_its_deceleration(rrr: Arm) -> None:
    brake = Brake.for_arm(rrr, (None, 300.0), (10.0, None), time_constant=0.5)
    assert brake.deceleration[0] == 10.0 / 0.5  # the speed limit's decay never reaches it
    with pytest.raises(InvalidSafetyLimitError, match=r"give Brake\(deceleration=\(a1, a2\)\)"):
        Brake.for_arm(rrr, (None, 300.0))


def test_the_conditioning_is_the_jacobians(arms: dict[str, Arm]) -> None:
    """|det J| / (|J_1| |J_2|) on floats from q2 alone equals the Jacobian's at any q1."""
    rng = np.random.default_rng(3)
    for arm in arms.values():
        qa = rng.uniform(-2.0, 2.0, (50, 2))
        J = jacobian(arm, qa)
        expected = np.abs(np.linalg.det(J)) / np.prod(np.linalg.norm(J, axis=1), axis=-1)
        pair = PairConditioning(arm)
        assert np.allclose([pair(q2) for q2 in qa[:, 1]], expected, atol=1e-12), arm.name


@settings(max_examples=40, deadline=None)
@given(
    speed=st.floats(-20.0, 20.0),
    deceleration=st.floats(0.5, 50.0),
    time_constant=st.floats(0.05, 1.0),
)
def test_the_stop_distance_is_the_brakes_travel(
    speed: float, deceleration: float, time_constant: float
) -> None:
    """qdd = -sat(qd / T, a), integrated exactly piece by piece (constant deceleration, then the
    exponential decay), travels stop_distance (docs/derivations.md, D16)."""
    v, travelled = abs(speed), 0.0
    knee = deceleration * time_constant
    if v > knee:
        ramp = (v - knee) / deceleration
        travelled += v * ramp - 0.5 * deceleration * ramp * ramp
        v = knee
    travelled += v * time_constant  # the decay's integral to infinity
    assert stop_distance(speed, deceleration, time_constant) == pytest.approx(travelled, rel=1e-9)


@settings(max_examples=25, deadline=None)
@given(
    q=st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
    qd=st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
    limit=st.floats(1.0, 100.0),
)
def test_the_brake_gives_its_joint_accelerations_with_the_passive_joint_free(
    rrr: Arm, q: list[float], qd: list[float], limit: float
) -> None:
    """ABA under the brake's torques (passive torque zero) gives qdd_a = -sat(qd / T, a); under
    torque limits, s times that for one s in [0, 1] (the direction kept) where the torques at
    zero actuated acceleration, b = h_a - M_a3 h3 / m33, are within the limits."""
    brake = Brake((5.0, 20.0), time_constant=0.25)
    config, velocity = rrr.configuration(np.array(q)), np.array(qd)
    data = rrr.model.createData()

    def accelerations(tau: tuple[float, float]) -> NDArray[np.float64]:
        return np.asarray(pin.aba(rrr.model, data, config, velocity, np.r_[tau, 0.0]))[:2]

    free = SafeStop(rrr, brake, (None, None))
    wanted = np.array(free.accelerations(qd[0], qd[1]))
    assert np.allclose(accelerations(free.torques(q, qd)), wanted, atol=1e-9)
    tau = SafeStop(rrr, brake, (limit, limit)).torques(q, qd)
    M = rrr.mass_matrix(q)
    h = rrr.nonlinear_effects(q, qd)
    b = h[:2] - M[:2, 2] * h[2] / M[2, 2]
    if np.all(np.abs(b) < limit):
        assert np.all(np.abs(tau) <= limit * (1 + 1e-12))
        reached = accelerations(tau)
        size = float(np.linalg.norm(wanted))
        if size <= 1e-6:  # nearly at rest: nothing to scale, the brake asks nearly nothing
            assert np.all(np.abs(reached) <= np.abs(wanted) + 1e-8)
            return
        scale = float(reached @ wanted) / size**2
        assert -1e-9 <= scale <= 1.0 + 1e-9
        assert np.allclose(reached, scale * wanted, atol=1e-8)


class Faulty(FlatController):
    """The flat controller whose law returns ``value`` from ``after`` [s] on."""

    def __init__(self, plan: Plan, value: float, after: float) -> None:
        super().__init__(plan, 1e-3)
        self.value, self.after = value, after

    def _track(self, t: float, q: list[float], qd: list[float]) -> NDArray[np.float64] | None:
        tau = super()._track(t, q, qd)
        return np.full(2, self.value) if t >= self.after else tau


def _stopped(result: TrackingResult, safe: Controller, arm: Arm) -> None:
    """The run ended at rest within the limits, every applied torque within the limits, no
    divergence, the cause named, the joints within the distance predicted."""
    layer = safe.safety
    assert layer is not None
    kinds = [e.kind for e in result.events]
    assert EventKind.DIVERGED not in kinds and EventKind.SAFE_STOP in kinds
    assert safe.mode == Mode.SAFE_STOP and layer.stop_start is not None
    assert np.all(np.abs(result.tau) <= np.array(layer.limits.torque))
    assert np.all(np.isfinite(result.tau))
    assert np.all(np.abs(result.qd[-1, :2]) < layer.brake.rest_speed)
    assert np.all(result.q[:, :2] >= arm.lower_limits[:2])
    assert np.all(result.q[:, :2] <= arm.upper_limits[:2])
    assert EventKind.AT_REST in kinds


LIMITS = {
    EventKind.TORQUE_LIMIT, EventKind.TORQUE_RATE_LIMIT, EventKind.SPEED_LIMIT,
    EventKind.PASSIVE_SPEED_LIMIT, EventKind.POSITION_LIMIT, EventKind.ARM_SINGULARITY,
}  # fmt: skip


@pytest.mark.parametrize("value", [math.nan, 1e9])
def test_a_law_returning_nan_or_1e9_is_stopped_within_the_predicted_distance(
    rrr: Arm, plan: Plan, value: float
) -> None:
    """NaN torques give up at once; 1e9 is clipped to the actuators' limits (an event) until the
    state meets a limit: either way the arm ends at rest, the brake's travel within its
    prediction."""
    safe = Faulty(plan, value, after=1.0)
    q0, qd0 = initial_joints(plan, plan.start)
    result = simulate(safe, q0, qd0, 3.0, make_plant(rrr))
    _stopped(result, safe, rrr)
    start = safe.safety.stop_start
    assert start is not None
    if math.isnan(value):
        assert start.cause == "non_finite_torque" and start.time == pytest.approx(1.0)
    else:
        # one period of clipped torques, then a state limit or the flat law's own guard
        assert start.cause in LIMITS | {EventKind.SINGULARITY} and start.time > 1.0
        clipped = next(e for e in result.events if e.kind == EventKind.TORQUE_LIMIT)
        assert clipped.time == pytest.approx(1.0) and clipped.value == pytest.approx(1e9)
    k = int(np.searchsorted(result.t, start.time - 1e-9))
    travelled = np.abs(result.q[k:, :2] - result.q[k, :2]).max(axis=0)
    assert np.all(travelled <= 1.05 * np.array(start.distances) + 1e-3)


def test_the_sweep_case_that_diverged_ends_at_rest(rrr: Arm, plan: Plan) -> None:
    """The hold mode ran this arm into q2 -> 0 and 3e7 N m (issue: mass x1.013, K x0.9995,
    passive damping 1.7e-4, 2 cm off): with the layer it is stopped at rest, within limits."""
    initial = dataclasses.replace(plan.start, x=plan.start.x - 0.0198, y=plan.start.y - 0.0029)
    q0, qd0 = initial_joints(plan, initial)
    plant = make_plant(rrr, mass_scale=1.0132, K_scale=0.99947, passive_damping=0.000171)
    safe = make_controller(plan, "flat", 1e-3)
    result = simulate(safe, q0, qd0, 3.5, plant)
    _stopped(result, safe, rrr)
    start = safe.safety.stop_start
    assert start is not None and start.time < 2.07  # before the hold's run into q2 -> 0
    k = int(np.searchsorted(result.t, start.time - 1e-9))
    travelled = np.abs(result.q[k:, :2] - result.q[k, :2]).max(axis=0)
    assert np.all(travelled <= 1.0132 * 1.05 * np.array(start.distances) + 1e-3)


def test_the_rotor_inertia_divergence_is_caught_by_a_limit(rrr: Arm, plan: Plan) -> None:
    """Flat controller, 0.05 kg m^2 of rotor inertia on joints 1-2 that the model lacks: without
    the layer it diverged at 6.95 s with no event, gamma far from zero. With it a limit gives up
    tracking, and the arm ends at rest."""
    plant = make_plant(rrr, rotor_inertia=0.05)
    bare = simulate(make_controller(plan, "flat", 1e-3, safety=False), *initial_joints(
        plan, TRACKING_START), 8.0, plant)  # fmt: skip
    assert [e.kind for e in bare.events] == [EventKind.DIVERGED]
    safe = make_controller(plan, "flat", 1e-3)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    result = simulate(safe, q0, qd0, 8.0, plant)
    _stopped(result, safe, rrr)
    start = safe.safety.stop_start
    assert start is not None and start.cause in LIMITS | {EventKind.SINGULARITY}
    assert any(e.kind in LIMITS for e in result.events)


def test_a_plan_ending_at_a_stroke_limit_is_stopped_before_it(rrr: Arm, plan: Plan) -> None:
    """The plan's q1 ends at its largest value; with that value as q1's upper limit the layer
    stops the arm (position limit) before it reaches it."""
    end = float(plan.joints([plan.duration]).q[0, 0])
    assert end == pytest.approx(plan.joints(plan.times(501)).q[:, 0].max())
    limits = SafetyLimits.for_arm(rrr, upper=(end, math.pi))
    safe = make_controller(plan, "flat", 5e-3, safety=limits)
    q0, qd0 = initial_joints(plan, plan.start)
    result = simulate(safe, q0, qd0, plan.duration, make_plant(rrr), dt=5e-3)
    layer = safe.safety
    assert layer is not None and layer.stop_start is not None
    assert layer.stop_start.cause == "position_limit"
    assert result.q[:, 0].max() < end
    assert np.all(np.abs(result.qd[-1, :2]) < layer.brake.rest_speed)
    event = next(e for e in result.events if e.kind == EventKind.POSITION_LIMIT)
    assert "of 'joint1'" in event.detail and "upper limit less the braking margin" in event.detail
    assert event.limit == pytest.approx(end - limits.position_margin[0])


def test_it_changes_nothing_where_nothing_is_violated(plan: Plan) -> None:
    """From the paper's off-path start (the feedback at work), the flat controller's run with
    the layer (the default) is the one without, sample for sample."""
    q0, qd0 = initial_joints(plan, TRACKING_START)
    bare = simulate(make_controller(plan, "flat", 1e-3, safety=False), q0, qd0, 0.5)
    safe = make_controller(plan, "flat", 1e-3)
    assert safe.safety is not None
    wrapped = simulate(safe, q0, qd0, 0.5)
    assert np.array_equal(bare.tau, wrapped.tau) and np.array_equal(bare.q, wrapped.q)
    assert wrapped.events == bare.events and safe.mode == Mode.TRACK


class Raising(FlatController):
    def _track(self, t: float, q: list[float], qd: list[float]) -> NDArray[np.float64] | None:
        raise ZeroDivisionError("float division by zero")


def test_a_non_finite_measurement_or_a_raising_law_brakes(plan: Plan) -> None:
    q0, qd0 = initial_joints(plan, plan.start)
    safe = make_controller(plan, "flat", 1e-3)
    safe.reset(q0, qd0)
    tau = safe.update(0.0, q0, qd0)
    off = safe.update(0.001, [math.nan, 0.0, 0.0], qd0)
    step = np.array(safe.safety.limits.torque_rate) * 1e-3
    assert safe.mode == Mode.SAFE_STOP and np.all(np.abs(off - tau) <= step + 1e-9)
    assert [e.kind for e in safe.events] == [EventKind.NON_FINITE_STATE, EventKind.SAFE_STOP]
    raising = Raising(plan, 1e-3)
    raising.reset(q0, qd0)
    raising.update(0.0, q0, qd0)
    assert raising.mode == Mode.SAFE_STOP
    assert "ZeroDivisionError: float division by zero" in raising.events[0].detail


def test_bad_safety_options(plan: Plan) -> None:
    with pytest.raises(InvalidTypeError, match=r"safety must be True, False, None or a Safety"):
        make_controller(plan, "flat", 1e-3, safety="yes")
    assert make_controller(plan, "tvlqr", 1e-3, safety=False).safety is None
    with pytest.raises(ControllerStateError, match=r"call reset\(q, qd\)"):
        make_controller(plan, "flat", 1e-3).update(0.0, [0.0] * 3, [0.0] * 3)


def test_a_package_error_inside_the_law_brakes(plan: Plan, monkeypatch: pytest.MonkeyPatch) -> None:
    """The inputs and the clock are checked before the law runs; an error of the package raised
    by the law itself (a model it cannot build) is a reason to stop, not a crash of the loop."""
    from passive_arm.exceptions import InvalidScaleError

    controller = make_controller(plan, "flat", period=1e-3)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    controller.reset(q0, qd0)

    def failing(*args: object) -> object:
        raise InvalidScaleError(1.0, 0.5, "K would need a negative passive-link inertia")

    monkeypatch.setattr(controller, "_evaluate", failing)  # the law that fails
    controller.update(0.0, q0, qd0)
    assert controller.mode is Mode.SAFE_STOP
    assert controller.events[0].kind is EventKind.CONTROLLER_ERROR
