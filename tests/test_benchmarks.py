"""The benchmark runner works (a quick run) and every method it times computes the same torques."""

from __future__ import annotations

import ast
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


def test_the_plan_command_imports_none_of_the_heavy_libraries(tmp_path: Path) -> None:
    """The start-up goal of ``passive-arm plan`` (timed in benchmarks/run.py, never here) rests on
    its imports: the plotting, second-engine, cluster and viewer libraries load only when asked."""
    script = (
        "import sys\n"
        "from passive_arm import cli\n"
        f"cli.main(['plan', '--out', {str(tmp_path / 'plan')!r}])\n"
        "print(sorted({m.split('.')[0] for m in sys.modules}))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=False, timeout=300
    )
    assert result.returncode == 0, result.stderr
    loaded = set(ast.literal_eval(result.stdout.strip().splitlines()[-1]))
    heavy = {"matplotlib", "mujoco", "dask", "distributed", "meshcat", "numba", "rosbags", "scipy"}
    assert not loaded & heavy, sorted(loaded & heavy)
