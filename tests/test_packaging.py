"""The wheel ships the bundled URDFs inside the package, and the package finds them."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

from passive_arm import BUNDLED_ROBOTS
from passive_arm.robots import bundled_urdf

REPO = Path(__file__).resolve().parents[1]


def test_bundled_urdfs_resolve() -> None:
    for name in BUNDLED_ROBOTS:
        assert bundled_urdf(name).is_file()


def test_wheel_contains_the_urdfs_and_type_marker(tmp_path: Path) -> None:
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(REPO),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    (wheel,) = tmp_path.glob("passive_arm-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for name in BUNDLED_ROBOTS:
        assert f"passive_arm/urdf/{name}.urdf" in names
    assert "passive_arm/py.typed" in names
