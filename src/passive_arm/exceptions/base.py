"""The root error, and the errors for bad values of any kind: numbers, states, shapes, counts,
choices, paths."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path


class PassiveArmError(Exception):
    """Root of every error raised by passive-arm."""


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


class InvalidPairError(PassiveArmError, ValueError):
    """Boundary values that should come as a (start, goal) pair but do not."""

    def __init__(self, name: str, values: object) -> None:
        self.name = name
        self.values = values
        super().__init__(
            f"{name} must be a pair (start, goal), got {shown(values)}; give two numbers"
        )


class OutputPathError(PassiveArmError, OSError):
    """An output file or folder cannot be written."""

    def __init__(self, path: Path, reason: str, remedy: str = "choose a writable location") -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot write '{path}': {reason}; {remedy}")


class IgnoredOptionError(PassiveArmError, ValueError):
    """A command-line option that would have no effect with the others given."""

    def __init__(self, option: str, reason: str) -> None:
        self.option = option
        self.reason = reason
        super().__init__(f"{option} {reason}; drop it or add what it needs")


class ViewerUnavailableError(PassiveArmError, ImportError):
    """meshcat (or its viewer server) cannot be used here."""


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


class UnsupportedFormatError(PassiveArmError, ValueError):
    """A figure file whose suffix names a format matplotlib cannot write."""

    def __init__(self, path: Path, formats: Sequence[str]) -> None:
        self.path = path
        self.formats = tuple(formats)
        super().__init__(
            f"cannot write a figure to '{path}': matplotlib writes no '{path.suffix}' files; "
            f"end the name with one of {', '.join('.' + f for f in self.formats)}"
        )
