"""Checked conversions of user input: real numbers and link states, refused with the package's
errors instead of a TypeError from deep inside numpy."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np

from passive_arm.exceptions import InvalidNumberError, InvalidStateError
from passive_arm.flat import LinkState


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


def _is_vector(value: object) -> bool:
    if isinstance(value, np.ndarray):
        return value.ndim == 1
    return isinstance(value, Sequence) and not isinstance(value, (str, bytes))
