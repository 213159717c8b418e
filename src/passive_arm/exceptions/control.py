"""Errors of plants, controllers, simulations and sweeps."""

from __future__ import annotations

from collections.abc import Sequence

from passive_arm.exceptions.base import PassiveArmError, shown


class InvalidPlantError(PassiveArmError, ValueError):
    """A plant option (model error, friction, noise, torque limits, engine) is out of range."""


class PlantInputError(PassiveArmError, ValueError):
    """A plant was asked for accelerations at joint values of the wrong shape."""

    def __init__(
        self, q: object, qd: object, tau: object, batch: bool = False, runs: int | None = None
    ) -> None:
        self.q, self.qd, self.tau = q, qd, tau
        shapes = ", ".join(
            f"{name} {_shape(v)}" for name, v in (("q", q), ("qd", qd), ("tau", tau))
        )
        if runs is not None:
            expected = f"q and qd ({runs}, 3) and tau ({runs}, 2), one row per run of its errors"
        elif batch:
            expected = "q and qd (B, 3) and tau (B, 2) for B runs"
        else:
            expected = "q and qd (3 numbers each) and tau (2, the actuated joints)"
        super().__init__(
            f"a plant's accelerations take {expected} [rad or m, rad/s or m/s, N m or N]; got "
            f"{shapes}"
        )


class NonFiniteStateError(PassiveArmError, ArithmeticError):
    """A plant's accelerations at one state are NaN or infinite, from non-finite or absurd joint
    values or torques (a simulation reports this as a ``diverged`` event)."""

    def __init__(self, q: object, qd: object, tau: object) -> None:
        self.q, self.qd, self.tau = q, qd, tau
        super().__init__(
            f"a plant's accelerations are not finite at q = {shown(q)}, qd = {shown(qd)}, "
            f"tau = {shown(tau)}; pass finite joint values and torques of a physical size"
        )


def _shape(value: object) -> str:
    """The shape of ``value`` for a message: an array's shape, (n,) or (n, m) for sequences, else
    its type."""
    shape = getattr(value, "shape", None)
    if shape is not None:
        kind = getattr(getattr(value, "dtype", None), "kind", "f")
        return str(tuple(shape)) + ("" if kind in "biuf" else " not numbers")
    if isinstance(value, (list, tuple)):
        rows = {len(v) for v in value if isinstance(v, (list, tuple))}
        shown_shape = f"({len(value)}, {rows.pop()})" if len(rows) == 1 else f"({len(value)},)"
        flat = [x for v in value for x in (v if isinstance(v, (list, tuple)) else [v])]
        numbers = all(isinstance(x, (int, float)) or hasattr(x, "__float__") for x in flat)
        return shown_shape + ("" if numbers else " not numbers")
    return f"a {type(value).__name__}"


class InvalidScaleError(InvalidPlantError):
    """A perturbed copy of an arm that would not be a physical plant."""

    def __init__(self, mass_scale: float, K_scale: float, reason: str) -> None:
        self.mass_scale = mass_scale
        self.K_scale = K_scale
        self.reason = reason
        super().__init__(
            f"cannot scale the arm's masses by {mass_scale} and K by {K_scale}: {reason}; give "
            "positive scales, and a K scale large enough to keep the passive link's inertia I3 "
            "positive"
        )


class InvalidTimeStepError(PassiveArmError, ValueError):
    """A simulation step, control period or horizon is not a positive number of seconds."""

    def __init__(
        self, what: str, value: float | None, rule: str = "a positive number of seconds"
    ) -> None:
        self.what = what
        self.value = value
        super().__init__(f"{what} must be {rule}, got {shown(value)}")


class InvalidGainsError(PassiveArmError, ValueError):
    """Tracking poles or gains that do not make the error dynamics stable."""


class InitialStateError(PassiveArmError, ValueError):
    """The initial arm or compensator state of a tracking run is not admissible."""


class InvalidGuardError(PassiveArmError, ValueError):
    """A singularity-guard setting (gamma threshold, hold damping) that is not positive."""

    def __init__(self, name: str, value: float) -> None:
        self.name = name
        self.value = value
        super().__init__(f"{name} must be a positive number, got {shown(value)}")


class InvalidMeasurementError(PassiveArmError, ValueError):
    """Measured joint positions or velocities that are not three numbers."""

    def __init__(self, name: str, value: object) -> None:
        self.name = name
        self.value = value
        super().__init__(
            f"measured {name} must be three numbers (q1, q2 actuated, q3 passive), got {value!r}"
        )


class UnknownControllerError(PassiveArmError, ValueError):
    """A controller kind that does not exist."""

    def __init__(self, kind: str, kinds: Sequence[str]) -> None:
        self.kind = kind
        self.kinds = tuple(kinds)
        super().__init__(f"unknown controller kind '{kind}'; kinds are {', '.join(self.kinds)}")


class ControllerStateError(PassiveArmError, RuntimeError):
    """A controller was used out of order (updated before reset)."""


class InvalidModeError(PassiveArmError, ValueError):
    """A controller mode that does not exist."""

    def __init__(self, mode: str) -> None:
        self.mode = mode
        super().__init__(f"unknown mode '{mode}'; modes are 'track' and 'hold'")


class InvalidControllerOptionError(PassiveArmError, TypeError):
    """An option that the chosen controller kind does not take."""

    def __init__(self, kind: str, unknown: Sequence[str], accepted: Sequence[str]) -> None:
        self.kind = kind
        self.unknown = tuple(unknown)
        self.accepted = tuple(accepted)
        super().__init__(
            f"the '{kind}' controller takes no option {', '.join(self.unknown)}; its options are "
            f"{', '.join(self.accepted)}"
        )


class InvalidControllerSettingError(PassiveArmError, ValueError):
    """A controller option of the right name whose value the controller cannot use."""

    def __init__(self, kind: str, name: str, value: object, requirement: str) -> None:
        self.kind = kind
        self.name = name
        self.value = value
        self.requirement = requirement
        super().__init__(
            f"the '{kind}' controller's option {name} must be {requirement}, got {value!r}"
        )


class InvalidWeightsError(PassiveArmError, ValueError):
    """An LQR weight that is not of the right shape, finite, symmetric and (semi-)definite."""

    def __init__(self, name: str, value: object, requirement: str, found: str) -> None:
        self.name = name
        self.value = value
        self.requirement = requirement
        self.found = found
        super().__init__(
            f"the weight {name} must be {requirement}, got {found}; give diagonal weights "
            "(position_weight, velocity_weight >= 0, torque_weight > 0) or Q (6, 6) positive "
            "semi-definite and R (2, 2) positive definite"
        )


class PlanTooShortError(PassiveArmError, ValueError):
    """A plan that lasts fewer control periods than a sampled-data controller needs."""

    def __init__(self, duration: float, period: float, minimum: int) -> None:
        self.duration = duration
        self.period = period
        self.minimum = minimum
        super().__init__(
            f"the plan lasts {duration:g} s, fewer than {minimum} control periods of {period:g} s; "
            f"use a period of at most {duration / minimum:g} s or plan a longer motion"
        )


class InvalidSweepError(PassiveArmError, ValueError):
    """A sweep's setting (a count, an error size, a chunk size) outside its range."""

    def __init__(self, name: str, value: object, expected: str) -> None:
        self.name = name
        self.value = value
        self.expected = expected
        super().__init__(f"{name} must be {expected}, got {value}")


class SchedulerUnreachableError(PassiveArmError, ConnectionError):
    """No Dask scheduler answered at the address within the timeout."""

    def __init__(self, address: str, timeout: float, reason: str) -> None:
        self.address = address
        self.timeout = timeout
        super().__init__(
            f"no Dask scheduler answered at '{address}' within {timeout:g} s ({reason}); start one "
            "with 'dask scheduler' and 'dask worker', or run in-process without --scheduler"
        )


class InvalidControlTimeError(PassiveArmError, ValueError):
    """The time given to a controller's update is not a time since the start of the plan."""

    def __init__(self, value: object) -> None:
        self.value = value
        super().__init__(
            f"the control time t must be a finite number of seconds >= 0 (the time since the "
            f"plan's start, as at reset), got {value!r}"
        )


class ControlClockError(PassiveArmError, ValueError):
    """A controller's updates whose times do not advance, or advance at another rate than the
    controller's period."""

    def __init__(self, previous: float, now: float, period: float, mean: float | None) -> None:
        self.previous, self.now, self.period, self.mean = previous, now, period, mean
        if mean is None:
            problem = (
                f"update at t = {now:g} s follows one at t = {previous:g} s: the control time must "
                "advance"
            )
            remedy = "pass the time since the plan's start, growing by about one period a call"
        else:
            problem = (
                f"updates come every {1e3 * mean:.4g} ms on average ({1.0 / mean:.4g} Hz), but "
                f"the controller's period is {1e3 * period:.4g} ms ({1.0 / period:.4g} Hz)"
            )
            remedy = f"make the controller with period={mean:.4g} (your loop's period)"
        super().__init__(f"{problem}; {remedy}")


class InvalidPlantOptionError(InvalidPlantError):
    """A plant option (the noise pair, the seed) of the right name whose value cannot be used."""

    def __init__(self, name: str, value: object, expected: str) -> None:
        self.name = name
        self.value = value
        self.expected = expected
        super().__init__(f"the plant's {name} must be {expected}, got {shown(value)}")


class InvalidLatencyError(PassiveArmError, ValueError):
    """A latency that is not a whole number of control periods >= 0, or that lasts as long as
    the plan (no torque computed would reach the motors before its end)."""

    def __init__(self, value: object, period: float, duration: float | None = None) -> None:
        self.value = value
        self.period = period
        self.duration = duration
        if duration is None:
            reason = (
                f"latency must be a whole number of control periods >= 0 (the torque returned "
                f"at t_k reaches the motors at t_k+L), got {value!r}; measure it on the bench "
                f"and round it to periods of {period:g} s"
            )
        else:
            lasting = float(value) * period  # type: ignore[arg-type]
            reason = (
                f"a latency of {value!r} periods ({lasting:g} s) is not shorter than the plan "
                f"({duration:g} s): no torque computed would reach the motors before its end; "
                "plan a longer motion or reduce the latency"
            )
        super().__init__(reason)


class MeasurementModeError(PassiveArmError, TypeError):
    """Velocities given to a front end that measures positions only, or missing where it
    measures the whole state."""

    def __init__(self, mode: str) -> None:
        self.mode = mode
        if mode == "positions":
            message = (
                "this controller measures joint positions only (measurements='positions'): pass "
                "q alone, as update(t, q); it estimates the velocities"
            )
        else:
            message = (
                "this controller measures the whole state (measurements='state'): pass q and "
                "qd, as update(t, q, qd), or make it with measurements='positions'"
            )
        super().__init__(message)


class InvalidSafetyLimitError(PassiveArmError, ValueError):
    """A safety limit or brake setting that the safety layer cannot use (not a positive finite
    number, or of the wrong shape)."""

    def __init__(
        self,
        name: str,
        value: object,
        requirement: str = "a positive finite number (None switches a bound's check off)",
    ) -> None:
        self.name = name
        self.value = value
        self.requirement = requirement
        super().__init__(
            f"the safety setting {name} must be {requirement}, got {shown(value)}; "
            "SafetyLimits.for_arm(arm) and Brake.for_arm(arm, torque_limits, speed_limits) give "
            "the defaults"
        )
