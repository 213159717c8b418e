"""Checked conversions of user input: real numbers, whole numbers, arrays of a shape, link states
and callbacks, refused with the package's errors instead of a TypeError from deep inside numpy."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from passive_arm.exceptions import (
    InvalidCountError,
    InvalidNumberError,
    InvalidPairError,
    InvalidShapeError,
    InvalidStateError,
    InvalidTypeError,
    NonFiniteInputError,
)
from passive_arm.flat import LinkState
from passive_arm.model import Arm

JOINTS = "one value per joint (q1, q2 actuated, q3 passive)"
"""What an array (3,) of joint values holds, for the messages."""


def real(what: str, value: object, unit: str = "") -> float:
    """``value`` as a float if it is a real number (NaN and inf included: finiteness is checked
    where it matters), else :class:`InvalidNumberError`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iuf":
            return float(value)
        raise InvalidNumberError(what, value, unit)
    return float(value)


def link_state(what: str, value: object) -> LinkState:
    """A :class:`LinkState` from one (its fields checked to be numbers), or from 3 numbers
    (x, y, theta) at rest, or 6 (x, y, theta, xd, yd, thetad)."""
    if isinstance(value, LinkState):
        items: list[object] = [getattr(value, f) for f in _FIELDS]
    elif (isinstance(value, np.ndarray) and value.ndim == 1) or (
        isinstance(value, Sequence) and not isinstance(value, (str, bytes))
    ):
        items = list(value)
    else:
        raise InvalidStateError(what, value)
    if len(items) not in (3, 6):
        raise InvalidStateError(what, value)
    try:
        values = [real(what, v) for v in items]
    except InvalidNumberError:
        raise InvalidStateError(what, value) from None
    return value if isinstance(value, LinkState) else LinkState(*values)


_FIELDS = ("x", "y", "theta", "xd", "yd", "thetad")


def pair(name: str, values: object) -> tuple[float, float]:
    """Two finite numbers (a compensator's values at start and goal), else
    :class:`InvalidPairError` or :class:`NonFiniteInputError`."""
    if isinstance(values, (str, bytes)):
        raise InvalidPairError(name, values)
    try:
        array = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidPairError(name, values) from None
    if array.shape != (2,):
        raise InvalidPairError(name, array.tolist())
    check_finite(name, array)
    return float(array[0]), float(array[1])


def check_finite(what: str, values: NDArray[np.float64]) -> None:
    """Refuse NaN or infinite ``values`` with :class:`NonFiniteInputError` naming ``what``."""
    if not np.all(np.isfinite(values)):
        raise NonFiniteInputError(what, values.tolist())


def whole(value: object, minimum: int) -> int | None:
    """``value`` as an int if it is an integer (numpy's included, a bool not) of at least
    ``minimum``, else None."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        return None
    number = int(value)
    return number if number >= minimum else None


def whole_number(what: str, value: object, minimum: int = 1, maximum: int | None = None) -> int:
    """``value`` as an int if it is a whole number in [minimum, maximum], else
    :class:`InvalidCountError`."""
    number = whole(value, minimum)
    if number is None or (maximum is not None and number > maximum):
        raise InvalidCountError(what, value, minimum, maximum)
    return number


def vector(what: str, value: object, size: int, meaning: str = JOINTS) -> NDArray[np.float64]:
    """``value`` as a float array (size,), else :class:`InvalidShapeError` naming ``what``."""
    array = _floats(what, value, f"({size},)", meaning)
    if array.shape != (size,):
        raise InvalidShapeError(what, value, f"({size},)", array.shape, meaning)
    return array


def sample_rows(
    what: str, value: object, size: int, count: int | None = None, meaning: str = JOINTS
) -> NDArray[np.float64]:
    """``value`` as a float array (N, size), one sample (size,) giving N = 1; ``count`` is the N
    that the positions q fixed (None: any). Else :class:`InvalidShapeError`."""
    if count is None:
        expected = f"(N, {size}) or ({size},)"
    else:
        expected = f"({count}, {size}) (one row per sample of q)"
    given = _floats(what, value, expected, meaning)
    array = given[None] if given.ndim == 1 else given
    if array.ndim != 2 or array.shape[1] != size or (count is not None and len(array) != count):
        raise InvalidShapeError(what, value, expected, given.shape, meaning)
    return array


def _floats(what: str, value: object, expected: str, meaning: str) -> NDArray[np.float64]:
    try:
        array = np.asarray(value)
    except ValueError:  # a ragged nesting
        raise InvalidShapeError(what, value, expected, None, meaning) from None
    if array.dtype.kind not in "iuf":
        raise InvalidShapeError(what, value, expected, None, meaning)
    return array.astype(float, copy=False)


def names(what: str, value: object, example: str) -> tuple[str, ...]:
    """``value`` as a tuple of names, refusing one bare string (whose letters would be taken for
    names) and anything that is not a sequence of strings."""
    if (
        isinstance(value, str)
        or not isinstance(value, (Sequence, set, frozenset))
        or not all(isinstance(v, str) for v in value)
    ):
        remedy = f"pass ({value!r},) for one" if isinstance(value, str) else f"e.g. {example}"
        raise InvalidTypeError(what, value, "a sequence of names", remedy)
    return tuple(value)


FRACTION = "the fraction done (a float from 0 to 1)"
"""What a progress callback of a simulation or a writer is called with, for the messages."""


def callback(what: str, value: object, calls: str) -> None:
    """Refuse a ``value`` that is neither None nor callable (``calls``: what it is called with)."""
    if value is not None and not callable(value):
        raise InvalidTypeError(
            what, value, f"None or a function called with {calls}", "pass a function or None"
        )


def arm_of(value: object) -> Arm:
    """``value`` if it is an :class:`~passive_arm.model.Arm`, else :class:`InvalidTypeError`."""
    if not isinstance(value, Arm):
        remedy = "load one with passive_arm.load_arm('rrr') or the path of a URDF"
        raise InvalidTypeError("arm", value, "an Arm", remedy)
    return value
