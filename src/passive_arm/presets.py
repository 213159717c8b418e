"""Real arms by name: planar passive-wrist sub-arms of the robots of ``example-robot-data``.

Each preset names a URDF shipped by the ``example-robot-data`` package (its files only, read
through :mod:`importlib.metadata`; no loader package, no network), the two actuated joints and
the passive one of a sub-chain of three parallel joints; every other joint is locked at 0. Its
demo task is a rest-to-rest motion of the hanging passive link between two actuated poses.
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass
from pathlib import Path

from passive_arm.exceptions import URDFNotFoundError
from passive_arm.robots import BUNDLED_ROBOTS

_ROBOTS_FOLDER = "example-robot-data/robots"


@dataclass(frozen=True)
class Preset:
    """A planar sub-arm of an ``example-robot-data`` robot, and its demo task.

    ``urdf`` is the file's path under the package's ``robots/`` folder; ``demo_start`` and
    ``demo_goal`` are the actuated joints' positions (q1, q2) [rad] at the demo's ends (with the
    passive joint at 0 they place the link-3 base; the link then hangs), ``demo_duration`` its
    T [s]."""

    name: str
    description: str
    urdf: str
    actuated: tuple[str, str]
    passive: str
    demo_start: tuple[float, float]
    demo_goal: tuple[float, float]
    demo_duration: float

    def urdf_path(self) -> Path:
        """Path of the preset's URDF inside the installed ``example-robot-data`` package."""
        return example_robot_data_file(self.urdf)


_UR_ACTUATED = ("shoulder_lift_joint", "elbow_joint")

PRESETS: dict[str, Preset] = {
    preset.name: preset
    for preset in (
        Preset(
            "panda",
            "Franka Panda: panda_joint2, panda_joint4 actuated, panda_joint6 passive",
            "panda_description/urdf/panda.urdf",
            ("panda_joint2", "panda_joint4"),
            "panda_joint6",
            (0.3, -1.5),
            (0.6, -1.2),
            4.0,
        ),
        Preset(
            "ur3",
            "UR3: shoulder_lift, elbow actuated, wrist_1 passive",
            "ur_description/urdf/ur3_robot.urdf",
            _UR_ACTUATED,
            "wrist_1_joint",
            (-1.0, 1.2),
            (-1.4, 1.5),
            4.0,
        ),
        Preset(
            "ur5",
            "UR5: shoulder_lift, elbow actuated, wrist_1 passive",
            "ur_description/urdf/ur5_robot.urdf",
            _UR_ACTUATED,
            "wrist_1_joint",
            (-1.0, 1.2),
            (-1.4, 1.5),
            4.0,
        ),
        Preset(
            "ur10",
            "UR10: shoulder_lift, elbow actuated, wrist_1 passive",
            "ur_description/urdf/ur10_robot.urdf",
            _UR_ACTUATED,
            "wrist_1_joint",
            (-1.0, 1.2),
            (-1.4, 1.5),
            4.0,
        ),
    )
}

ROBOT_NAMES: tuple[str, ...] = (*BUNDLED_ROBOTS, *PRESETS)
"""Every arm :func:`~passive_arm.model.load_arm` knows by name: the bundled ones, then presets."""


def example_robot_data_file(relative: str) -> Path:
    """Path of ``relative`` (e.g. ``ur_description/urdf/ur5_robot.urdf``) among the files of the
    installed ``example-robot-data`` package."""
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    suffix = f"{_ROBOTS_FOLDER}/{relative}"
    for file in files:
        if str(file).endswith(suffix):
            return Path(str(file.locate()))
    raise URDFNotFoundError(Path(f"{suffix} (pip install example-robot-data)"))
