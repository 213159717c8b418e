"""What a tracking sweep says: each controller's success rate with its Wilson interval and worst
runs, and the success rate against the size of the model error."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from passive_arm._numbers import whole_number
from passive_arm.sweeps.table import SweepTable
from passive_arm.sweeps.tracking import RobustnessRow, check_tolerance, wilson_interval


@dataclass(frozen=True)
class Summary:
    """One controller's runs of a sweep and their success within ``tolerance`` [m] at T."""

    controller: str
    tolerance: float
    rows: tuple[RobustnessRow, ...]

    @property
    def runs(self) -> int:
        return len(self.rows)

    @property
    def successes(self) -> int:
        return sum(row.succeeded(self.tolerance) for row in self.rows)

    @property
    def rate(self) -> float:
        return self.successes / self.runs

    @property
    def interval(self) -> tuple[float, float]:
        """Wilson score interval of the success rate at 95 % confidence."""
        return wilson_interval(self.successes, self.runs)

    def worst(self, count: int = 3) -> tuple[RobustnessRow, ...]:
        """The ``count`` rows farthest from the goal at T (errors and divergences first)."""
        return tuple(sorted(self.rows, key=_badness, reverse=True)[:count])

    def lines(self, worst: int = 3) -> list[str]:
        """The summary sentence, then a line per worst run."""
        low, high = self.interval
        out = [
            f"{self.controller}: {self.successes}/{self.runs} runs within "
            f"{100 * self.tolerance:g} cm of the goal CP at T without a stop "
            f"({100 * self.rate:.1f} %, 95 % interval {100 * low:.1f} to {100 * high:.1f} %)"
        ]
        for row in self.worst(worst):
            case = row.case
            what = f"{row.error}: {row.message}" if row.error else (
                f"CP error at T {row.final_error:.3g} m, first event {row.first_event}"
                + (" (stopped)" if row.stopped else "")
            )  # fmt: skip
            out.append(
                f"  worst: run {case.run} (mass x{case.mass_scale:.3f}, K x{case.K_scale:.3f}, "
                f"passive damping {case.passive_damping:.3g}): {what}"
            )
        return out


def summarize_robustness(
    table: SweepTable[RobustnessRow], tolerance: float = 0.01
) -> tuple[Summary, ...]:
    """One :class:`Summary` per controller of ``table``, in order of appearance."""
    tolerance = check_tolerance(tolerance)
    kinds = list(dict.fromkeys(row.case.controller for row in table.rows))
    return tuple(
        Summary(kind, tolerance, tuple(r for r in table.rows if r.case.controller == kind))
        for kind in kinds
    )


def _badness(row: RobustnessRow) -> float:
    return math.inf if row.error or not math.isfinite(row.final_error) else row.final_error


SuccessCurve = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def success_by_error_size(
    table: SweepTable[RobustnessRow], controller: str, bins: int = 5, tolerance: float = 0.01
) -> SuccessCurve:
    """The success rate of ``controller`` against the size of the model error
    (:attr:`~passive_arm.sweeps.tracking.RobustnessCase.error_size`) in ``bins`` equal bins:
    (centres, rates, low, high) with the Wilson 95 % interval; empty bins are left out."""
    tolerance = check_tolerance(tolerance)
    bins = whole_number("the number of bins", bins)
    rows = [row for row in table.rows if row.case.controller == controller]
    sizes = np.array([row.case.error_size for row in rows])
    edges = np.linspace(0.0, max(float(sizes.max(initial=0.0)), 1e-12), bins + 1)
    which = np.clip(np.searchsorted(edges, sizes, side="right") - 1, 0, bins - 1)
    centres, rates, lows, highs = [], [], [], []
    for k in range(bins):
        members = [row for row, b in zip(rows, which, strict=True) if b == k]
        if not members:
            continue
        successes = sum(row.succeeded(tolerance) for row in members)
        low, high = wilson_interval(successes, len(members))
        centres.append(0.5 * (edges[k] + edges[k + 1]))
        rates.append(successes / len(members))
        lows.append(low)
        highs.append(high)
    return np.array(centres), np.array(rates), np.array(lows), np.array(highs)
