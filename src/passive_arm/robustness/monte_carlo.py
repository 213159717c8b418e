"""The Monte Carlo study of one controller: a thin call of the tracking sweep
(:mod:`passive_arm.sweeps.tracking`) from one start, summarized."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from passive_arm._numbers import FRACTION, callback
from passive_arm.controllers import Controller
from passive_arm.flat import LinkState
from passive_arm.sweeps.summary import Summary, summarize_robustness
from passive_arm.sweeps.tracking import check_tolerance, robustness_cases, run_robustness_sweep
from passive_arm.trajectory import Plan


def monte_carlo(
    plan: Plan,
    initial: LinkState,
    controller: str | Controller = "flat",
    runs: int = 100,
    seed: int = 0,
    *,
    mass_spread: float = 0.1,
    K_spread: float = 0.05,
    damping_max: float = 0.01,
    noise: tuple[float, float] | None = (1e-5, 1e-4),
    tolerance: float = 0.01,
    control_period: float = 1e-3,
    dt: float = 1e-3,
    progress: Callable[[float], None] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    client: Any = None,
) -> Summary:
    """Track ``plan`` from ``initial`` with ``controller`` (a kind, or one made for the plan) on
    ``runs`` random
    plants (:func:`~passive_arm.sweeps.tracking.random_plant_errors`: masses x U(1 +- spread),
    K x U(1 +- spread), passive damping U(0, max) [N m s/rad]) with measurement ``noise``, sampled
    at ``control_period`` [s]; a run succeeds when it ends within ``tolerance`` [m] of the goal CP
    at T without a stop. ``workers``, ``scheduler``, ``client``: where the runs go, as for the
    sweep (default: in-process)."""
    callback("progress", progress, FRACTION)
    tolerance = check_tolerance(tolerance)
    kind = controller.kind if isinstance(controller, Controller) else controller
    cases = robustness_cases(
        runs, seed, mass_spread=mass_spread, K_spread=K_spread, damping_max=damping_max,
        controllers=(kind,),
    )  # fmt: skip
    table = run_robustness_sweep(
        plan, cases, start=initial, noise=noise, control_period=control_period, dt=dt,
        progress=None if progress is None else (lambda done, total: progress(done / total)),
        controllers=[controller] if isinstance(controller, Controller) else [],
        workers=workers, scheduler=scheduler, client=client,
    )  # fmt: skip
    return summarize_robustness(table, tolerance)[0]
