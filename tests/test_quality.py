"""Lint, format and type checks run as part of the test command."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _run(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(argv, cwd=REPO, capture_output=True, text=True, check=False)


@pytest.mark.parametrize(
    "argv",
    [
        ("ruff", "check", "src", "tests"),
        ("ruff", "format", "--check", "src", "tests"),
        ("mypy",),
    ],
    ids=["ruff-check", "ruff-format", "mypy"],
)
def test_tool_passes(argv: tuple[str, ...]) -> None:
    tool = shutil.which(argv[0]) or str(Path(sys.executable).parent / argv[0])
    result = _run(tool, *argv[1:])
    assert result.returncode == 0, result.stdout + result.stderr
