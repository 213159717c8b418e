"""The time grid of a closed-loop run: integration step, horizon and control period, checked."""

from __future__ import annotations

import numpy as np

from passive_arm.exceptions import InvalidTimeStepError


def check_steps(dt: float, t_end: float, control_period: float | None = None) -> None:
    """Refuse a step, horizon or control period that is not a positive number of seconds, a step
    longer than the run or that does not end it at t_end, or a control period shorter than the
    step."""
    for what, value in (("dt", dt), ("t_end", t_end), ("control period", control_period)):
        if value is not None and not (np.isfinite(value) and value > 0.0):
            raise InvalidTimeStepError(what, value)
    if dt > t_end * (1 + 1e-9):
        raise InvalidTimeStepError("dt", dt, f"at most the run's t_end = {t_end:g} s")
    steps = round(t_end / dt)
    if abs(steps * dt - t_end) > 1e-9 * t_end:
        raise InvalidTimeStepError(
            "dt",
            dt,
            f"a whole fraction of t_end = {t_end:g} s, which would otherwise end at "
            f"{steps * dt:g} s (e.g. dt = {t_end / max(steps, 1):.6g} s)",
        )
    if control_period is not None and control_period < dt * (1 - 1e-9):
        raise InvalidTimeStepError(
            f"control period (at least dt = {dt} s, a multiple of it)", control_period
        )


def samples_per_period(dt: float, t_end: float, period: float) -> int:
    """Integration steps per control period, which must be a whole number of steps (checked with
    the rest of the grid by :func:`check_steps`)."""
    check_steps(dt, t_end, period)
    per_sample = max(1, round(period / dt))
    if abs(per_sample * dt - period) > 1e-9 * period:
        raise InvalidTimeStepError(
            "control period",
            period,
            f"a whole multiple of dt = {dt:g} s (e.g. {per_sample * dt:g} s)",
        )
    return per_sample
