"""Errors of planning requests and plans: durations and times, the compensator's singularity, the
workspace, the URDF's limits, optimization and timing."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from passive_arm.exceptions.base import PassiveArmError, shown


class InvalidDurationError(PassiveArmError, ValueError):
    """The motion duration T is not strictly positive, or not longer than a minimum."""

    def __init__(self, duration: float, minimum: float = 0.0, why: str = "") -> None:
        self.duration = duration
        self.minimum = minimum
        if minimum > 0.0:
            message = (
                f"duration T must be longer than {shown(minimum)} s ({why}), got "
                f"{shown(duration)} s; give a longer time in seconds"
            )
        else:
            message = (
                f"duration T must be positive, got {shown(duration)} s; give a time in seconds"
            )
        super().__init__(message)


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


class CompensatorSignError(PassiveArmError, ValueError):
    """The boundary values of gamma are zero or of opposite signs (eq. (8), Section 4).

    gamma = xi - K*thetadot**2 at the start and at the goal must be nonzero and of the same sign,
    otherwise the plan has to cross the singularity gamma = 0.
    """

    def __init__(
        self, gamma_start: float, gamma_goal: float, minimum: float = 0.0, hint: str | None = None
    ) -> None:
        self.gamma_start = gamma_start
        self.gamma_goal = gamma_goal
        self.minimum = minimum
        remedy = hint or (
            "so choose xi_s and xi_g nonzero with one sign (e.g. --xi -0.1 -0.1), or split the "
            "motion in two phases with xi changing sign in between"
        )
        size = f"at least {minimum:g} m/s^2 in size" if minimum > 0.0 else "nonzero"
        super().__init__(
            f"gamma = xi - K*thetadot^2 is {gamma_start:.6g} m/s^2 at the start and "
            f"{gamma_goal:.6g} m/s^2 at the goal; both must be {size} and of the same sign, "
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
