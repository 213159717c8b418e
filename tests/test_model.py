"""Every URDF in urdf/ is found, loaded and exercised; Pinocchio's dynamics obey their laws."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import URDF_FILES
from passive_arm import (
    BUNDLED_ROBOTS,
    ArmStructureError,
    UnknownRobotError,
    URDFNotFoundError,
    URDFParseError,
    load_arm,
)
from passive_arm.exceptions import InvalidPlantError
from passive_arm.plants import perturbed

coordinates = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)


def test_every_bundled_robot_has_a_urdf_file() -> None:
    assert sorted(p.stem for p in URDF_FILES) == sorted(BUNDLED_ROBOTS)


@pytest.mark.parametrize("path", URDF_FILES, ids=lambda p: p.stem)
def test_urdf_loads_as_planar_arm_with_passive_rod(path: Path) -> None:
    arm = load_arm(path)
    assert arm.kind == path.stem.upper()
    assert arm.effort_limits[2] == 0.0 and np.all(arm.effort_limits[:2] > 0.0)
    # the passive link is a uniform thin rod of 1 m: d3 = l/2, I3 = m l^2 / 12, K = 2 l / 3
    assert arm.m3 == pytest.approx(1.0)
    assert arm.d3 == pytest.approx(0.5)
    assert pytest.approx(1.0 / 12.0) == arm.I3
    assert pytest.approx(2.0 / 3.0, rel=1e-12) == arm.K
    assert np.allclose(arm.gravity, 0.0), "bundled arms move in a horizontal plane"


@pytest.mark.parametrize("path", URDF_FILES, ids=lambda p: p.stem)
def test_urdf_has_visual_geometry_for_every_link(path: Path) -> None:
    model = pin.buildModelFromUrdf(str(path))
    visual = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.VISUAL)
    drawn = {model.frames[g.parentFrame].name for g in visual.geometryObjects}
    links = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    assert len(links) == 4
    assert links <= drawn


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
@settings(max_examples=25, deadline=None)
@given(q=coordinates, qd=coordinates, qdd=coordinates)
def test_mass_matrix_and_rnea_laws(arms, name, q, qd, qdd) -> None:
    arm = arms[name]
    M = arm.mass_matrix(q)
    assert np.allclose(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0.0
    config = arm.configuration(q)
    tau = pin.rnea(arm.model, arm.model.createData(), config, qd, qdd)
    assert np.allclose(tau, M @ qdd + arm.nonlinear_effects(q, qd), atol=1e-10)


def test_configuration_round_trip(rrr) -> None:
    q = np.array([[0.3, -2.0, 3.0], [1.0, 2.0, -3.1]])
    assert rrr.configuration(q).shape == (2, rrr.model.nq)
    assert np.allclose(rrr.joint_coordinates(rrr.configuration(q)), q)


def test_unknown_robot_lists_the_names() -> None:
    with pytest.raises(UnknownRobotError) as info:
        load_arm("rrp")
    assert str(info.value) == (
        "unknown robot 'rrp'; robots are ppr, prr, rpr, rrr, panda, ur3, ur5, ur10 "
        "(or pass the path of your own URDF)"
    )


def test_missing_urdf(tmp_path: Path) -> None:
    with pytest.raises(URDFNotFoundError, match="does not exist or is not a file"):
        load_arm(tmp_path / "nothing.urdf")


def test_malformed_xml(tmp_path: Path) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="x"><link name="a"></robot>')
    with pytest.raises(URDFParseError, match="malformed XML"):
        load_arm(path)


def test_not_a_robot(tmp_path: Path) -> None:
    path = tmp_path / "scene.urdf"
    path.write_text("<scene/>")
    with pytest.raises(URDFParseError, match=r"root element is <scene>, not <robot>"):
        load_arm(path)


def test_unreadable_urdf(tmp_path: Path) -> None:
    path = tmp_path / "folder.urdf"
    path.mkdir()
    with pytest.raises(URDFNotFoundError):
        load_arm(path)


def _edit(tmp_path: Path, old: str, new: str) -> Path:
    text = (URDF_FILES[-1]).read_text()
    assert old in text
    path = tmp_path / "edited.urdf"
    path.write_text(text.replace(old, new))
    return path


def test_no_passive_joint_marked(tmp_path: Path) -> None:
    path = _edit(tmp_path, '<limit effort="0" velocity="100"/>', '<limit effort="5" velocity="1"/>')
    with pytest.raises(ArmStructureError, match=r"marked passive with effort=\"0\""):
        load_arm(path)


def test_passive_link_centre_of_mass_on_axis(tmp_path: Path) -> None:
    path = _edit(tmp_path, '<origin xyz="0.5 0 0"/>\n      <mass value="1"/>', '<mass value="1"/>')
    with pytest.raises(ArmStructureError, match=r"K = .* is then undefined"):
        load_arm(path)


def test_axes_not_parallel(tmp_path: Path) -> None:
    text = URDF_FILES[-1].read_text()
    path = tmp_path / "tilted.urdf"
    path.write_text(text.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 1 0"/>', 1))
    with pytest.raises(ArmStructureError, match="not parallel to the passive joint's axis"):
        load_arm(path)


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_one_state_configuration_equals_the_vectorized_one(arms, name) -> None:
    arm = arms[name]
    q = np.random.default_rng(1).uniform(-3.0, 3.0, (4, 3))
    rows = arm.configuration(q)
    for k in range(len(q)):
        assert np.array_equal(arm.configuration(q[k]), rows[k])
        assert np.array_equal(arm.configuration(q[k].tolist()), rows[k])
        assert np.array_equal(arm.configuration_of(*q[k].tolist()), rows[k])


def test_perturbed_arm_scales_masses_and_K(rrr) -> None:
    heavy = perturbed(rrr, mass_scale=1.1, K_scale=1.05)
    assert heavy.name == "rrr-perturbed" and rrr.name == "rrr"
    assert heavy.m3 == pytest.approx(1.1 * rrr.m3) and heavy.d3 == pytest.approx(rrr.d3)
    assert pytest.approx(1.05 * rrr.K) == heavy.K
    q = np.array([0.3, 1.0, -0.5])
    assert heavy.mass_matrix(q)[0, 0] > 1.05 * rrr.mass_matrix(q)[0, 0]
    assert perturbed(rrr) is rrr


def test_perturbed_arm_keeps_the_locked_joints() -> None:
    from passive_arm.ur5 import ur5_urdf

    arm = load_arm(
        ur5_urdf(),
        actuated=("shoulder_lift_joint", "elbow_joint"),
        passive="wrist_1_joint",
        lock={"wrist_2_joint": 1.0},
    )
    assert arm.locked is not None
    heavy = perturbed(arm, mass_scale=1.2)
    assert heavy.locked is arm.locked and heavy.missing_meshes == arm.missing_meshes


@pytest.mark.parametrize(
    ("scales", "message"),
    [
        ((0.0, 1.0), "scales must be positive"),
        ((1.0, -1.0), "scales must be positive"),
        ((1.0, 0.01), "K would need a passive-link inertia I3"),
    ],
)
def test_perturbed_arm_refuses_unphysical_scales(rrr, scales, message) -> None:
    with pytest.raises(InvalidPlantError, match=message) as info:
        perturbed(rrr, *scales)
    assert (info.value.mass_scale, info.value.K_scale) == scales
    assert isinstance(info.value, ValueError)


def test_model_pools_are_per_thread(rrr) -> None:
    """A batched call writes into its pool's Data: two threads never share one."""
    mine = rrr.model_pool(2)
    assert rrr.model_pool(2) is mine
    theirs: list[pin.ModelPool] = []
    worker = threading.Thread(target=lambda: theirs.append(rrr.model_pool(2)))
    worker.start()
    worker.join()
    assert theirs[0] is not mine


def test_dynamics_from_several_threads_at_once(rrr) -> None:
    from passive_arm.dynamics import inverse_dynamics

    rng = np.random.default_rng(3)
    q, qd, qdd = rng.normal(size=(3, 6000, 3))
    expected = inverse_dynamics(rrr, q, qd, qdd, threads=2)
    M = rrr.mass_matrix(q[0])
    results: list[bool] = []

    def work() -> None:
        for _ in range(5):
            same = np.array_equal(inverse_dynamics(rrr, q, qd, qdd, threads=2), expected)
            results.append(same and np.array_equal(rrr.mass_matrix(q[0]), M))

    workers = [threading.Thread(target=work) for _ in range(4)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    assert results == [True] * 20
