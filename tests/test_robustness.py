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


def test_robust_beats_flat_on_passive_damping_and_the_combination(rrr) -> None:
    """On the table's passive damping and on all of its model errors at once, the robust
    controller ends nearer the goal than the paper's controller, and never stops; flat stops on
    the combination (its singularity guard) and is beaten even where it does not. The whole table
    is the README's (``passive-arm robustness``); its mass and K rows are tests/test_robust.py's
    (flat stops, robust reaches the goal), two rows here keep the suite within its time."""
    from passive_arm.robustness import run_robustness

    plan = REST_TO_REST.plan(rrr)
    perturbed = ("passive damping", "combination")
    rows = run_robustness(plan, TRACKING_START, controllers=("flat", "robust"), scenarios=perturbed)
    by = {(r.scenario.name, r.controller): r for r in rows}
    assert {name for name, _ in by} == set(perturbed)
    for name in perturbed:
        flat, robust = by[(name, "flat")], by[(name, "robust")]
        assert not robust.stopped, name
        assert robust.final_error < flat.final_error, name
        assert robust.final_error < 0.01, name
    assert by[("combination", "flat")].stopped


def test_a_small_benchmark_has_its_table_and_the_exact_steps_succeed() -> None:
    """Three levels of each of the twelve axes on the Panda's demo task shortened to 1 s: one
    row per level, a score per axis in [0, 1], and every level that is the nominal plant (the
    middle of the scales, the first of the axes that start from none) succeeds."""
    import dataclasses

    from passive_arm import load_arm
    from passive_arm.robustness import benchmark, benchmark_axes
    from passive_arm.tasks import preset_task

    arm = load_arm("panda")
    plan = dataclasses.replace(preset_task(arm), duration=1.0).plan(arm)
    result = benchmark(plan, "flat", steps=3)
    axes = benchmark_axes(plan, 3)
    assert len(axes) == 12 and len(result.rows) == 36
    assert [r.case.index for r in result.rows] == list(range(36))
    assert all(0.0 <= score <= 1.0 for score in result.scores.values())
    assert result.overall == pytest.approx(sum(result.scores.values()) / 12)
    nominal = {"mass_scale": 1.0, "K_scale": 1.0, "actuator_response": 1.05}
    for axis in axes:
        values, success = result.curve(axis.name)
        assert values.tolist() == pytest.approx(list(axis.values))
        exact = nominal.get(axis.kind, 0.0)
        if exact in axis.values and axis.kind != "actuator_response":
            assert success[list(axis.values).index(exact)] == 1.0, axis.name


def test_the_benchmark_command_writes_every_run(tmp_path) -> None:
    """--out holds the benchmark's rows (twelve axes, two levels each), then the combined Monte
    Carlo's and the hostile sweep's, each naming its study, with the commanded torques against
    their limits; no run commands beyond them."""
    import csv

    from passive_arm.cli import main

    out = tmp_path / "benchmark.csv"
    argv = ["robustness", "--benchmark", "--robot", "panda", "--controllers", "flat", "--steps",
            "2", "--combined", "1", "--hostile", "1", "--dt", "0.01", "--control-period", "0.01",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    rows = list(csv.DictReader(out.open()))
    studies = [r["axis"] for r in rows]
    assert len(rows) == 12 * 2 + 2 and studies[-2:] == ["combined", "hostile"]
    assert all(float(r["peak_command"]) <= 1.0 + 1e-12 for r in rows if not r["error"])


@pytest.mark.parametrize("severity", ["moderate", "hostile"])
def test_every_combined_plant_can_be_built(rrr, severity) -> None:
    """The hostile draw reaches K x0.6, below the 3R arm's d3 / K = 0.75 where I3 would be
    negative: every drawn plant is a physical one, and the draws keep the severity's spread."""
    import numpy as np

    from passive_arm import make_plant
    from passive_arm.robustness import benchmark_axes
    from passive_arm.robustness.axes import combined_conditions

    plan = REST_TO_REST.plan(rrr)
    axes = benchmark_axes(plan, 3)
    rng = np.random.default_rng(0)
    scales = []
    for seed in range(200):
        conditions = combined_conditions(axes, rng, plan, 1e-3, seed, severity)
        make_plant(rrr, **conditions.plant)
        scales.append(conditions.plant["K_scale"])
    spread = {"moderate": 0.1, "hostile": 0.4}[severity]
    low = max(1.0 - spread, 1.05 * rrr.d3 / rrr.K)
    assert low <= min(scales) < low + 0.05 and max(scales) > 1.0 + 0.8 * spread
