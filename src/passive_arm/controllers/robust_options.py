"""The robust controller's options checked: each value it cannot use refused by name."""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from passive_arm.controllers.replanning import COMPENSATOR_CHOICES, Boundary
from passive_arm.exceptions import InvalidControllerSettingError

_OPTIONAL = ("observer_bandwidth", "replan_period", "torque_limits")
"""Options that may also be None."""


def check_options(kind: str, period: float, duration: float, options: dict[str, object]) -> None:
    """Refuse the option values (by name) a robust controller stepped every ``period`` [s] on a
    plan of ``duration`` [s] cannot use, naming the option
    (:class:`~passive_arm.exceptions.InvalidControllerSettingError`)."""

    def bad(name: str, requirement: str) -> InvalidControllerSettingError:
        suffix = " or None" if name in _OPTIONAL else ""
        return InvalidControllerSettingError(kind, name, options[name], requirement + suffix)

    def number(value: object) -> bool:
        return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
            value, (bool, np.bool_)
        )

    def positive(value: object) -> bool:
        return number(value) and math.isfinite(float(value)) and float(value) > 0.0  # type: ignore[arg-type]

    given = options["compensator"]
    if not (isinstance(given, Boundary) or given in COMPENSATOR_CHOICES):
        choices = ", ".join(map(repr, COMPENSATOR_CHOICES))
        raise bad("compensator", f"one of {choices}, or a Boundary (a controller's .boundary)")
    for name in ("estimate_link", "estimate_mass"):
        if not isinstance(options[name], (bool, np.bool_)):
            raise bad(name, "True or False")
    for name in ("margin", "replan_stop", "estimation_window", "rescue_margin", *_OPTIONAL):
        value = options[name]
        if name == "torque_limits" and value is not None:
            values = np.asarray(value, dtype=object).reshape(-1)
            if values.shape != (2,) or not all(positive(v) for v in values):
                raise bad(name, "two positive numbers (|tau1|, |tau2|) [N m or N]")
        elif not (positive(value) or (name in _OPTIONAL and value is None)):
            raise bad(name, "a positive number")
    _check_deferral(period, options, bad)
    for name in ("forgetting", "mass_forgetting"):
        value = options[name]
        if not (number(value) and 0.0 < value <= 1.0):  # type: ignore[operator]
            raise bad(name, "a number in (0, 1]")
    if not float(options["rescue_margin"]) < float(options["margin"]):  # type: ignore[arg-type]
        raise bad("rescue_margin", f"smaller than margin = {options['margin']}")
    window = float(options["estimation_window"])  # type: ignore[arg-type]
    if round(window / period) * period > duration * (1.0 + 1e-9):
        # the estimators need one full window of measurements before the plan ends
        raise bad("estimation_window", f"at most the plan's duration, {duration:g} s")


def _check_deferral(period: float, options: dict[str, object], bad: Any) -> None:
    """``replan_delay`` a whole number of periods shorter than the re-planning period, and
    ``replan_worker`` only with a delay (the worker needs the periods to plan in)."""
    delay, worker = options["replan_delay"], options["replan_worker"]
    every = options["replan_period"]
    periods = None if every is None else max(1, round(float(every) / period))  # type: ignore[arg-type]
    real = isinstance(delay, numbers.Real) and not isinstance(delay, (bool, np.bool_))
    whole = real and float(delay).is_integer()  # type: ignore[arg-type]  # real: checked
    if periods is None and not (whole and float(delay) == 0.0):  # type: ignore[arg-type]
        raise bad(
            "replan_delay",
            "0 with replan_period=None (the only re-plan is then the first, made before the "
            "first period)",
        )
    if periods is not None and not (whole and 0 <= float(delay) < periods):  # type: ignore[arg-type]
        raise bad(
            "replan_delay",
            f"a whole number of periods from 0 to {periods - 1} (fewer than the {periods} "
            f"periods between two re-plans, replan_period = {every} s)",
        )
    if not isinstance(worker, (bool, np.bool_)):
        raise bad("replan_worker", "True or False")
    if worker and not delay:
        raise bad(
            "replan_worker",
            "False with replan_delay = 0 (give replan_delay >= 1: the worker's plan is "
            "adopted that many periods after its request; 10 at 1 kHz)",
        )
