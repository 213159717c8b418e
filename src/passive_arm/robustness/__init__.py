"""How tracking survives a real arm: the scenario table (one model error at a time, then all
together; :mod:`~passive_arm.robustness.scenarios`) and the Monte Carlo study of one controller
over random plants (:mod:`~passive_arm.robustness.monte_carlo`, a thin call of the tracking
sweep)."""

from __future__ import annotations

from passive_arm.robustness.monte_carlo import monte_carlo
from passive_arm.robustness.scenarios import (
    MARKDOWN_HEADER,
    Scenario,
    ScenarioResult,
    robustness_scenarios,
    run_robustness,
)
from passive_arm.sweeps.summary import Summary
from passive_arm.sweeps.tracking import random_plant_errors, wilson_interval

__all__ = [
    "MARKDOWN_HEADER",
    "Scenario",
    "ScenarioResult",
    "Summary",
    "monte_carlo",
    "random_plant_errors",
    "robustness_scenarios",
    "run_robustness",
    "wilson_interval",
]
