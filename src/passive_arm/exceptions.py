"""Errors raised by passive-arm.

Every error derives from :class:`PassiveArmError` and from the matching built-in, carries the data
that explains it, and says what to do next in its message.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path


class PassiveArmError(Exception):
    """Root of every error raised by passive-arm."""


class UnknownRobotError(PassiveArmError, ValueError):
    """An arm was asked for by a name that is neither bundled nor a preset."""

    def __init__(self, name: str, names: Sequence[str]) -> None:
        self.name = name
        self.names = tuple(names)
        super().__init__(
            f"unknown robot '{name}'; robots are {', '.join(self.names)} "
            "(or pass the path of your own URDF)"
        )


class URDFNotFoundError(PassiveArmError, FileNotFoundError):
    """The URDF path does not point to a readable file."""

    def __init__(self, path: Path) -> None:
        self.path = path
        super().__init__(f"URDF file '{path}' does not exist or is not a file; check the path")


class URDFParseError(PassiveArmError, ValueError):
    """The URDF file exists but cannot be read as a robot description."""

    def __init__(self, path: Path, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(
            f"cannot read URDF '{path}': {reason}; check that it is a valid URDF (XML) file"
        )


class URDFValueError(URDFParseError):
    """A number in a URDF that is not finite, a zero joint axis, or another unusable value."""

    def __init__(self, path: Path, element: str, value: str, rule: str) -> None:
        self.element = element
        self.value = value
        super().__init__(path, f"{element} is '{value}', {rule}")


class LockValueError(PassiveArmError, ValueError):
    """A locked joint's value lies outside the joint's URDF limits."""

    def __init__(self, joint: str, value: float, lower: float, upper: float, unit: str) -> None:
        self.joint = joint
        self.value = value
        self.lower = lower
        self.upper = upper
        super().__init__(
            f"lock value of '{joint}' is {value:g} {unit}, outside its URDF limits "
            f"[{lower:g}, {upper:g}] {unit}; give a value within them"
        )


class URDFDynamicsWarning(UserWarning):
    """A joint of the arm declares damping or friction, which the plan does not model."""


class ArmStructureError(PassiveArmError, ValueError):
    """The model is not a planar three-joint arm with a passive rotational last joint."""


class NotPlanarError(ArmStructureError):
    """A chosen joint does not act in the plane of the passive joint."""

    def __init__(self, joint: str, kind: str, normal: Sequence[float]) -> None:
        self.joint = joint
        self.normal = tuple(float(v) for v in normal)
        relation = "parallel" if kind == "revolute" else "perpendicular"
        axis = [round(v, 6) for v in self.normal]
        self.detail = f"the axis of {kind} joint '{joint}' is not {relation} to the passive "
        self.detail += f"joint's axis {axis}"
        super().__init__(f"{self.detail}; the joints must act in one plane")


class LockBreaksPlaneError(NotPlanarError):
    """The arm is planar with its locked joints at zero but not at the values given."""

    def __init__(
        self, locks: Mapping[str, float], units: Mapping[str, str], cause: NotPlanarError
    ) -> None:
        self.locks = dict(locks)
        self.joint, self.normal, self.detail = cause.joint, cause.normal, cause.detail
        shown_locks = " and ".join(
            f"'{name}' at {value:g} {units[name]}" for name, value in self.locks.items()
        )
        one = len(self.locks) == 1
        ArmStructureError.__init__(
            self,
            f"locking {shown_locks} takes the joints out of one plane ({self.detail}), while "
            f"with {'it' if one else 'them'} at 0 the arm is planar; lock "
            f"{'it at a value that keeps' if one else 'them at values that keep'} the three "
            "joints in one plane, such as 0",
        )


class NonFiniteInputError(PassiveArmError, ValueError):
    """A number given by the user is NaN or infinite."""

    def __init__(self, what: str, value: object) -> None:
        self.what = what
        self.value = value
        super().__init__(f"{what} must be finite numbers, got {shown(value)}")


def shown(value: object) -> str:
    """``value`` for a message: numpy scalars as plain numbers, arrays as lists, text quoted."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    text = repr(value)
    return text if len(text) <= 80 else f"{text[:60]}... ({type(value).__name__})"


class InvalidNumberError(PassiveArmError, TypeError):
    """A value given where a real number is expected is not one."""

    def __init__(self, what: str, value: object, unit: str = "") -> None:
        self.what = what
        self.value = value
        unit_text = f" [{unit}]" if unit else ""
        super().__init__(
            f"{what} must be a real number{unit_text}, got {shown(value)} "
            f"({type(value).__name__}); pass a float"
        )


class InvalidStateError(PassiveArmError, ValueError):
    """A value given where a :class:`~passive_arm.flat.LinkState` is expected is not one."""

    def __init__(self, what: str, value: object) -> None:
        self.what = what
        self.value = value
        super().__init__(
            f"{what} must be a LinkState, or 3 numbers (x [m], y [m], theta [rad]) at rest, or 6 "
            f"(x, y, theta, xd, yd, thetad), got {shown(value)}"
        )


class URDFSourceError(PassiveArmError, TypeError):
    """``load_arm`` was given something other than a bundled name or the path of a URDF file."""

    def __init__(self, value: object) -> None:
        self.value = value
        if isinstance(value, str) and value.lstrip().startswith("<"):
            got = "URDF text; write it to a file and pass its path"
        else:
            got = f"{shown(value)} ({type(value).__name__}); pass a str or a pathlib.Path"
        super().__init__(f"expected a bundled robot name or the path of a URDF file, got {got}")


class InvalidDurationError(PassiveArmError, ValueError):
    """The motion duration T is not strictly positive."""

    def __init__(self, duration: float) -> None:
        self.duration = duration
        super().__init__(
            f"duration T must be positive, got {shown(duration)} s; give a time in seconds"
        )


class InvalidSamplesError(PassiveArmError, ValueError):
    """Too few or too many samples were asked for to describe a trajectory."""

    def __init__(self, samples: object, maximum: int | None = None) -> None:
        self.samples = samples
        self.maximum = maximum
        if not isinstance(samples, int):
            rule = "be an integer"
        elif maximum is not None and samples > maximum:
            rule = f"be at most {maximum} (a CSV of about {maximum // 2_500_000} GB)"
        else:
            rule = "be at least 2 (start and goal)"
        super().__init__(f"samples must {rule}, got {samples!r}")


class InvalidTimesError(PassiveArmError, ValueError):
    """Times at which a plan is evaluated that are not finite or fall outside [0, T]."""

    def __init__(self, duration: float, low: float, high: float) -> None:
        self.duration = duration
        self.low = low
        self.high = high
        if math.isfinite(low) and math.isfinite(high):
            rule = f"lie in [0, T] = [0, {duration:g}] s"
        else:
            rule = "be finite numbers"
        super().__init__(
            f"times must {rule}, got [{low:g}, {high:g}]; evaluate the plan at times within its "
            "duration (plan.times(samples) gives equally spaced ones)"
        )


class InvalidBranchError(PassiveArmError, ValueError):
    """A branch of the actuated pair's inverse kinematics that is not +1, -1 or None."""

    def __init__(self, branch: object) -> None:
        self.branch = branch
        super().__init__(f"branch must be +1, -1 or None (automatic), got {shown(branch)}")


class InvalidPairError(PassiveArmError, ValueError):
    """Boundary values that should come as a (start, goal) pair but do not."""

    def __init__(self, name: str, values: object) -> None:
        self.name = name
        self.values = values
        super().__init__(
            f"{name} must be a pair (start, goal), got {shown(values)}; give two numbers"
        )


class CompensatorSignError(PassiveArmError, ValueError):
    """The boundary values of gamma are zero or of opposite signs (eq. (8), Section 4).

    gamma = xi - K*thetadot**2 at the start and at the goal must be nonzero and of the same sign,
    otherwise the plan has to cross the singularity gamma = 0.
    """

    def __init__(self, gamma_start: float, gamma_goal: float, hint: str | None = None) -> None:
        self.gamma_start = gamma_start
        self.gamma_goal = gamma_goal
        remedy = hint or (
            "so choose xi_s and xi_g nonzero with one sign (e.g. --xi -0.1 -0.1), or split the "
            "motion in two phases with xi changing sign in between"
        )
        super().__init__(
            f"gamma = xi - K*thetadot^2 is {gamma_start:.6g} m/s^2 at the start and "
            f"{gamma_goal:.6g} m/s^2 at the goal; both must be nonzero and of the same sign, "
            f"{remedy}"
        )


class SingularityError(PassiveArmError, ValueError):
    """The planned motion reaches the singularity gamma = 0 of the dynamic compensator."""

    def __init__(self, time: float, gamma: float, threshold: float) -> None:
        self.time = time
        self.gamma = gamma
        self.threshold = threshold
        super().__init__(
            f"the plan reaches the singularity gamma = 0 at t = {time:.4g} s "
            f"(|gamma| = {gamma:.3g} m/s^2, below {threshold:.3g}); change xi_s, xi_g, eta_s, "
            "eta_g or the duration (--optimize margin), or split the motion in two phases with "
            "a reset of xi (passive_arm.phases; pure_translation for a move along the link)"
        )


class WorkspaceError(PassiveArmError, ValueError):
    """A position of the passive joint cannot be reached by the actuated pair."""

    def __init__(
        self, where: str, point: Iterable[float], reason: str, passive: str | None = None
    ) -> None:
        self.where = where
        self.point = tuple(float(p) for p in point)
        self.reason = reason
        self.passive = passive
        x, y = self.point
        super().__init__(
            f"{where}: {_base(passive, x, y)} is outside the workspace ({reason}); "
            "move the start or goal, or change the duration or compensator values"
        )


def _base(passive: str | None, x: float, y: float) -> str:
    """The point of the planner's coordinates, named for any arm."""
    if passive is None:
        return f"link-3 base ({x:.4g}, {y:.4g}) m"
    return f"the passive joint '{passive}' at ({x:.4g}, {y:.4g}) m in the plane frame (arm.plane)"


class InvalidPlantError(PassiveArmError, ValueError):
    """A plant option (model error, friction, noise, torque limits, engine) is out of range."""


class PlantInputError(PassiveArmError, ValueError):
    """A plant was asked for accelerations at joint values of the wrong shape."""

    def __init__(self, q: object, qd: object, tau: object, batch: bool = False) -> None:
        self.q, self.qd, self.tau = q, qd, tau
        shapes = ", ".join(
            f"{name} {_shape(v)}" for name, v in (("q", q), ("qd", qd), ("tau", tau))
        )
        expected = (
            "q and qd (B, 3) and tau (B, 2) for B runs"
            if batch
            else "q and qd (3 numbers each) and tau (2, the actuated joints)"
        )
        super().__init__(
            f"a plant's accelerations take {expected} [rad or m, rad/s or m/s, N m or N]; got "
            f"{shapes}"
        )


class NonFiniteStateError(PlantInputError):
    """A plant's accelerations at one state are NaN or infinite, from non-finite or absurd joint
    values or torques (a simulation reports this as a ``diverged`` event)."""

    def __init__(self, q: object, qd: object, tau: object) -> None:
        self.q, self.qd, self.tau = q, qd, tau
        ValueError.__init__(
            self,
            f"a plant's accelerations are not finite at q = {shown(q)}, qd = {shown(qd)}, "
            f"tau = {shown(tau)}; pass finite joint values and torques of a physical size",
        )


def _shape(value: object) -> str:
    """The shape of ``value`` for a message: an array's shape, (n,) or (n, m) for sequences, else
    its type."""
    shape = getattr(value, "shape", None)
    if shape is not None:
        return str(tuple(shape))
    if isinstance(value, (list, tuple)):
        rows = {len(v) for v in value if isinstance(v, (list, tuple))}
        return f"({len(value)}, {rows.pop()})" if len(rows) == 1 else f"({len(value)},)"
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


class ArmSingularityError(PassiveArmError, ValueError):
    """The actuated pair's Jacobian becomes (nearly) rank-deficient along the motion."""

    def __init__(
        self, where: str, point: Iterable[float], measure: float, passive: str | None = None
    ) -> None:
        self.where = where
        self.point = tuple(float(p) for p in point)
        self.measure = measure
        self.passive = passive
        x, y = self.point
        super().__init__(
            f"{where}: the arm is at a kinematic singularity with {_base(passive, x, y)} "
            f"(actuated Jacobian conditioning {measure:.2g}); keep the "
            "motion away from a stretched or folded arm, or choose the other branch"
        )


class OutputPathError(PassiveArmError, OSError):
    """An output file or folder cannot be written."""

    def __init__(self, path: Path, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot write '{path}': {reason}; choose a writable location")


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


class InertiaError(PassiveArmError, ValueError):
    """A link's mass or inertia is not physical."""

    def __init__(self, link: str, problem: str) -> None:
        self.link = link
        self.problem = problem
        super().__init__(f"link '{link}' {problem}; fix its <inertial> in the URDF")


class UnknownJointError(PassiveArmError, ValueError):
    """A joint was named that the model does not have (or that cannot play that role)."""

    def __init__(self, name: str, role: str, choices: tuple[str, ...]) -> None:
        self.name = name
        self.role = role
        self.choices = choices
        super().__init__(
            f"unknown {role} joint '{name}'; the candidates are {', '.join(choices) or 'none'}"
        )


class InvalidMarginError(PassiveArmError, ValueError):
    """A singularity margin that is not a positive acceleration."""

    def __init__(self, margin: float) -> None:
        self.margin = margin
        super().__init__(
            f"the margin on |gamma| must be a positive number of m/s^2, got {shown(margin)}"
        )


class OptimizationError(PassiveArmError, ValueError):
    """The compensator optimizer found no usable plan."""


class UnknownObjectiveError(PassiveArmError, ValueError):
    """An optimization objective that does not exist."""

    def __init__(self, objective: str, choices: Sequence[str]) -> None:
        self.objective = objective
        self.choices = tuple(choices)
        super().__init__(
            f"unknown objective '{objective}'; choose "
            + " or ".join(f"'{choice}'" for choice in self.choices)
        )


class BaselineTaskError(PassiveArmError, ValueError):
    """A task that a baseline planner is not built for (it says which and why)."""

    def __init__(self, baseline: str, reason: str) -> None:
        self.baseline = baseline
        self.reason = reason
        super().__init__(f"{baseline}: {reason}")


class NotATranslationError(PassiveArmError, ValueError):
    """A start and goal that a pure translation of the passive link along its axis cannot join."""

    def __init__(self, start: Iterable[float], goal: Iterable[float]) -> None:
        self.start = tuple(float(v) for v in start)
        self.goal = tuple(float(v) for v in goal)
        super().__init__(
            "a pure translation keeps theta and moves the link along its own axis; the goal must "
            "have the start's angle and lie on the line of the link"
        )


class IgnoredOptionError(PassiveArmError, ValueError):
    """A command-line option that would have no effect with the others given."""

    def __init__(self, option: str, reason: str) -> None:
        self.option = option
        self.reason = reason
        super().__init__(f"{option} {reason}; drop it or add what it needs")


class OverLimitError(PassiveArmError, ValueError):
    """A plan exceeds the URDF's effort or velocity limits; ``violations`` says where first."""

    def __init__(self, violations: Sequence[object]) -> None:
        self.violations = tuple(violations)
        super().__init__(
            f"the plan exceeds the URDF's limits: {describe_violations(self.violations)}; choose "
            "a longer duration, or pass allow_over_limits=True (--allow-over-limits) to keep it"
        )


def describe_violations(violations: Sequence[object]) -> str:
    """The first of ``violations`` and how many more there are."""
    more = len(violations) - 1
    return f"{violations[0]}" + (f" (and {more} more limit{'s' * (more > 1)})" if more else "")


class OverLimitWarning(UserWarning):
    """A plan kept with ``allow_over_limits=True`` although it exceeds the URDF's limits."""


class UntrustedPlanError(PassiveArmError, ArithmeticError):
    """The closed-form plan lost its precision: its own invariants do not hold on its check grid
    (boundary conditions, zero passive torque), typically for an extreme duration."""

    def __init__(self, duration: float, reason: str) -> None:
        self.duration = duration
        self.reason = reason
        super().__init__(
            f"the plan for T = {duration:g} s cannot be trusted: {reason}; the planner's "
            "arithmetic holds for durations of the order of the motion's own time scale "
            "(seconds for a metre-sized arm): choose such a duration"
        )


class TimingOptionsError(PassiveArmError, ValueError):
    """Limits that are missing, not positive, or asked for with options they do not combine with."""


class InfeasibleTimingError(PassiveArmError, ValueError):
    """No duration up to the longest tried meets the limits."""

    def __init__(self, longest: float, reason: str) -> None:
        self.longest = longest
        self.reason = reason
        super().__init__(
            f"no duration up to {longest:g} s meets the limits ({reason}); loosen the limits, "
            "allow a longer duration, or change xi and eta (--optimize torque)"
        )


class ViewerUnavailableError(PassiveArmError, ImportError):
    """meshcat (or its viewer server) cannot be used here."""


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


class UnknownChoiceError(PassiveArmError, ValueError):
    """An option given by name (an integrator, an objective, ...) that does not exist."""

    def __init__(self, what: str, value: object, choices: Sequence[str]) -> None:
        self.what = what
        self.value = value
        self.choices = tuple(choices)
        super().__init__(f"unknown {what} '{value}'; choose {' or '.join(map(repr, self.choices))}")


class MissingExtraError(PassiveArmError, ImportError):
    """An optional part of passive-arm whose package is not installed."""

    def __init__(self, feature: str, package: str, extra: str) -> None:
        self.feature = feature
        self.package = package
        self.extra = extra
        super().__init__(
            f'{feature} needs {package}, which is not installed: pip install "passive-arm[{extra}]"'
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


class InvalidTypeError(PassiveArmError, TypeError):
    """An argument that is not the kind of object the function works with (an arm, a plant, a
    progress callback)."""

    def __init__(self, name: str, value: object, expected: str, remedy: str) -> None:
        self.name = name
        self.value = value
        self.expected = expected
        kind = type(value).__name__
        got = f"{shown(value)} ({kind})" if len(repr(value)) <= 60 else f"an object of type {kind}"
        super().__init__(f"{name} must be {expected}, got {got}; {remedy}")


class InvalidShapeError(PassiveArmError, ValueError):
    """An array argument (joint positions, velocities, torques, an acceleration) that is not
    numbers of the expected shape; ``shape`` is the one received (None if not numbers)."""

    def __init__(
        self, name: str, value: object, expected: str, shape: tuple[int, ...] | None, meaning: str
    ) -> None:
        self.name = name
        self.value = value
        self.expected = expected
        self.shape = shape
        got = (
            f"{shown(value)} ({type(value).__name__}), not numbers"
            if shape is None
            else f"shape {shape}"
        )
        super().__init__(f"{name} must be an array of shape {expected}, got {got}; give {meaning}")


class InvalidCountError(PassiveArmError, ValueError):
    """A count (of runs, of trials, of successes) or a seed that is not a whole number in its
    range."""

    def __init__(self, name: str, value: object, minimum: int, maximum: int | None = None) -> None:
        self.name = name
        self.value = value
        self.minimum = minimum
        self.maximum = maximum
        bounds = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        super().__init__(
            f"{name} must be a whole number {bounds}, got {shown(value)} ({type(value).__name__})"
        )


class InvalidPlantOptionError(InvalidPlantError):
    """A plant option (noise, torque limits, seed) of the right name whose value cannot be used."""

    def __init__(self, name: str, value: object, expected: str) -> None:
        self.name = name
        self.value = value
        self.expected = expected
        super().__init__(f"the plant's {name} must be {expected}, got {shown(value)}")


class UnsupportedFormatError(PassiveArmError, ValueError):
    """A figure file whose suffix names a format matplotlib cannot write."""

    def __init__(self, path: Path, formats: Sequence[str]) -> None:
        self.path = path
        self.formats = tuple(formats)
        super().__init__(
            f"cannot write a figure to '{path}': matplotlib writes no '{path.suffix}' files; "
            f"end the name with one of {', '.join('.' + f for f in self.formats)}"
        )
