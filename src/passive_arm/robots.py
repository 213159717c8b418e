"""The arms bundled with passive-arm: the four cases of the paper (RRR, RPR, PRR, PPR).

The URDF files live in the repository's top-level ``urdf/`` folder and are shipped inside the wheel
as ``passive_arm/urdf``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from passive_arm.exceptions import UnknownRobotError

BUNDLED_ROBOTS: tuple[str, ...] = ("ppr", "prr", "rpr", "rrr")


def urdf_directory() -> Path:
    """Folder holding the bundled URDF files (inside the installed package, or the source tree)."""
    packaged = Path(str(resources.files("passive_arm"))) / "urdf"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2] / "urdf"


def bundled_urdf(name: str) -> Path:
    """Path of the URDF of the bundled arm ``name``, one of :data:`BUNDLED_ROBOTS`."""
    if name not in BUNDLED_ROBOTS:
        raise UnknownRobotError(name, BUNDLED_ROBOTS)
    return urdf_directory() / f"{name}.urdf"
