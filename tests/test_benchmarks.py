"""The benchmark runner works (a quick run) and every method it times computes the same torques."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))

import run  # noqa: E402


def test_every_method_agrees_with_pinocchio() -> None:
    rows, checks = run.torque_table(200, repeats=1)
    names = {row["method"] for row in rows}
    assert "closed form, numba (the limit)" in names
    assert "MuJoCo mj_inverse, Python loop" in names
    assert all(error < 1e-9 for error in checks.values()), checks


def test_quick_run_prints_the_tables() -> None:
    result = subprocess.run(
        [sys.executable, str(BENCHMARKS / "run.py"), "--quick"],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    headings = ("### Torques along", "### The control step", "### Closed-loop simulation")
    for heading in (*headings, "### Sweeps"):
        assert heading in result.stdout
    assert "### Start-up of the plan command" in result.stdout


def test_the_plan_command_starts_within_its_goal() -> None:
    rows = run.startup_table(repeats=3)
    plan, pinocchio = (
        r["wall_s"] for r in sorted(rows, key=lambda r: r["command"] != "passive-arm plan")
    )
    assert plan < run.STARTUP_GOAL * pinocchio, rows
