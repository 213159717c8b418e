"""The toolkit's own URDF reader (:mod:`passive_arm.urdf`, standard library only, so that loading an
arm does not import trimesh) against yourdfpy's independent parser: on every bundled arm and every
preset's file both read the same joints, limits, dynamics and visual meshes."""

from __future__ import annotations

from pathlib import Path

import pytest
import yourdfpy

from conftest import URDF_FILES
from passive_arm.presets import PRESETS
from passive_arm.urdf import read_description

FILES = [*URDF_FILES, *(preset.urdf_path() for preset in PRESETS.values())]


def _number(value: object) -> float:
    return 0.0 if value is None else float(value)  # yourdfpy keeps some attributes as text


@pytest.mark.parametrize("path", FILES, ids=lambda p: Path(p).stem)
def test_the_reader_agrees_with_yourdfpy(path: Path) -> None:
    ours = read_description(Path(path))
    theirs = yourdfpy.URDF.load(
        str(path), build_scene_graph=False, load_meshes=False,
        build_collision_scene_graph=False, load_collision_meshes=False,
    ).robot  # fmt: skip
    assert ours.name == theirs.name
    expected = [
        (
            j.name, j.type, j.parent, j.child,
            None if j.limit is None or j.limit.effort is None else float(j.limit.effort),
            _number(j.dynamics.damping) if j.dynamics else 0.0,
            _number(j.dynamics.friction) if j.dynamics else 0.0,
        )
        for j in theirs.joints
    ]  # fmt: skip
    got = [
        (j.name, j.type, j.parent, j.child, j.effort, j.damping, j.friction) for j in ours.joints
    ]
    assert got == expected
    meshes = [
        (link.name, visual.geometry.mesh.filename)
        for link in theirs.links
        for visual in link.visuals
        if visual.geometry is not None and visual.geometry.mesh is not None
    ]
    assert [(m.link, m.uri) for m in ours.meshes] == meshes
