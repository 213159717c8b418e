"""Monte Carlo over random plants: reproducible per run, a success rate with a valid confidence
interval, and the exact plant always succeeds."""

from __future__ import annotations

import math

import pytest

from passive_arm import REST_TO_REST, TRACKING_START, InvalidCountError
from passive_arm.robustness import monte_carlo, random_plant_errors, wilson_interval


def test_wilson_interval_contains_the_rate_and_shrinks() -> None:
    for successes, trials in ((0, 10), (3, 10), (10, 10), (950, 1000)):
        low, high = wilson_interval(successes, trials)
        assert 0.0 <= low <= successes / trials <= high <= 1.0
    assert wilson_interval(0, 10)[1] == pytest.approx(0.2775, abs=1e-4)  # the textbook value
    narrow = wilson_interval(500, 1000)
    wide = wilson_interval(5, 10)
    # the width shrinks like 1 / sqrt(n): 100 times the runs, about a tenth of the width
    ratio = (wide[1] - wide[0]) / (narrow[1] - narrow[0])
    assert 0.5 * math.sqrt(100) < ratio < 2 * math.sqrt(100)
    with pytest.raises(
        InvalidCountError, match=r"the number of trials must be a whole number >= 1, got 0 \(int\)"
    ):
        wilson_interval(0, 0)
    with pytest.raises(
        InvalidCountError,
        match=r"the number of successes must be a whole number in \[0, 10\], got 11",
    ):
        wilson_interval(11, 10)
    with pytest.raises(InvalidCountError, match=r"the number of successes .* got 2.5 \(float\)"):
        wilson_interval(2.5, 10)


def test_each_run_draws_its_own_plant() -> None:
    few, many = random_plant_errors(7, 3), random_plant_errors(7, 50)
    assert few == many[:3]  # run i does not depend on the number of runs
    for mass, k, friction, _ in many:
        assert 0.9 <= mass <= 1.1 and 0.95 <= k <= 1.05 and 0.0 <= friction <= 0.01
    assert len({row[3] for row in many}) == 50


def test_the_exact_plant_always_succeeds(rrr) -> None:
    plan = REST_TO_REST.plan(rrr)
    result = monte_carlo(
        plan, TRACKING_START, "flat", runs=2, mass_spread=0.0, K_spread=0.0, damping_max=0.0,
        noise=None,
    )  # fmt: skip
    assert result.successes == 2 and result.rate == 1.0
    assert all(not r.stopped and r.final_error < 2e-3 for r in result.rows)
    assert "2/2 runs within 1 cm" in result.lines()[0]
    with pytest.raises(
        InvalidCountError, match=r"the number of runs must be a whole number >= 1, got 0"
    ) as caught:
        monte_carlo(plan, TRACKING_START, runs=0)
    assert isinstance(caught.value, ValueError) and caught.value.value == 0
    with pytest.raises(InvalidCountError, match=r"the number of runs .* got True \(bool\)"):
        monte_carlo(plan, TRACKING_START, runs=True)


def test_robust_beats_flat_on_every_perturbed_scenario(rrr) -> None:
    """On each model error of the table, and all of them at once, the robust controller ends
    nearer the goal than the paper's controller, and never stops; flat stops on the model errors
    (its singularity guard) and is beaten even where it does not."""
    from passive_arm.robustness import run_robustness

    plan = REST_TO_REST.plan(rrr)
    rows = run_robustness(plan, TRACKING_START, controllers=("flat", "robust"))
    by = {(r.scenario.name, r.controller): r for r in rows}
    perturbed = sorted({name for name, _ in by} - {"exact"})
    assert len(perturbed) == 8
    for name in perturbed:
        flat, robust = by[(name, "flat")], by[(name, "robust")]
        assert not robust.stopped, name
        assert robust.final_error < flat.final_error, name
        assert robust.final_error < 0.01, name
    assert all(by[(name, "flat")].stopped for name in ("mass x1.1", "K x1.05", "combination"))
