"""Angle helpers: the wrap lands in [-pi, pi) by whole turns, and whole_turns reaches the
reference's turn."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from passive_arm.angles import continuous_angles, preferred_turn, whole_turns, wrap_angle

angles = st.floats(-50.0, 50.0)


@given(angle=angles)
def test_wrap_is_in_the_half_open_interval_and_a_whole_turn_away(angle: float) -> None:
    wrapped = wrap_angle(angle)
    assert isinstance(wrapped, float)
    assert -math.pi <= wrapped < math.pi
    turns = (angle - wrapped) / (2.0 * math.pi)
    assert abs(turns - round(turns)) < 1e-9


def test_wrap_of_arrays_and_of_pi() -> None:
    assert wrap_angle(math.pi) == -math.pi
    values = np.array([-3.0 * math.pi, 0.5, 7.0])
    assert np.allclose(np.exp(1j * wrap_angle(values)), np.exp(1j * values))


@given(angle=angles, reference=angles)
def test_whole_turns_bring_the_angle_nearest_to_the_reference(
    angle: float, reference: float
) -> None:
    turns = whole_turns(angle, reference)
    assert abs(angle + turns - reference) <= math.pi + 1e-9
    assert abs(turns / (2.0 * math.pi) - round(turns / (2.0 * math.pi))) < 1e-12


def test_continuous_angles_and_preferred_turn() -> None:
    raw = wrap_angle(np.linspace(0.0, 10.0, 200))
    assert np.allclose(
        continuous_angles(raw, 2.0 * math.pi), np.linspace(0.0, 10.0, 200) + 2 * math.pi
    )
    assert preferred_turn(-0.5, 0.0, 2.0 * math.pi) == 2.0 * math.pi - 0.5
    assert preferred_turn(7.0, -math.inf, math.inf) == 7.0 - 2.0 * math.pi
