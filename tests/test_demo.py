"""`passive-arm demo`: the paper's examples end to end, files that a reader can open."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from passive_arm import PLAN_COLUMNS
from passive_arm.demo import run_demo

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_demo_writes_csvs_figures_and_summaries(tmp_path: Path) -> None:
    lines: list[str] = []
    result = run_demo(tmp_path / "out", progress=lines.append)
    names = sorted(p.name for p in result.figure_files)
    numbers = [int(n[3:5]) for n in names]
    assert numbers == list(range(1, 14))  # the paper's twelve figures and the CP error
    for path in result.figure_files:
        data = path.read_bytes()
        assert data.startswith(PNG_SIGNATURE) and len(data) > 20_000
    for path in result.csv_files[:2]:
        table = np.loadtxt(path, delimiter=",", skiprows=1)
        assert np.max(np.abs(table[:, PLAN_COLUMNS.index("tau3")])) < 1e-8
    # Section 5: from 7.6 cm off the plan, the continuous controller leaves < 1e-5 m at T
    tracking = result.tracking
    assert tracking.error_at(0.0) > 0.05
    assert tracking.error_at(10.0) < 1e-5
    assert [e.kind for e in tracking.events] == ["end_of_plan"]
    (name, summary), _ = result.summaries
    assert name == "rest_to_rest" and 5.5 < summary.time_min_gamma < 6.5
    assert any("min |gamma|" in line for line in lines)
    assert any(line.startswith("wrote ") for line in lines)
