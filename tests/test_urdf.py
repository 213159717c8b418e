"""Any URDF with a passive last joint: generated planar arms (hypothesis), the UR5 sub-arm, locked
joints, gravity, and a clear error for every kind of bad file or request."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conftest import URDF_FILES
from passive_arm import (
    REST_TO_REST,
    ArmStructureError,
    LinkState,
    PassiveArmError,
    URDFParseError,
    WorkspaceError,
    load_arm,
    plan_motion,
)
from passive_arm.exceptions import InertiaError, UnknownJointError
from passive_arm.ur5 import braking_task, load_ur5_subarm, rest_to_rest_task, ur5_urdf

PASSIVE_TORQUE_BOUND = 1e-8


def _link(name: str, mass: float, com: tuple[float, float, float], radius: float = 0.02) -> str:
    x, y, z = com
    # a solid box around the centre of mass: positive definite inertia
    ixx = iyy = izz = mass * (4 * radius**2 + 0.01) / 12.0
    return f"""
  <link name="{name}">
    <inertial><origin xyz="{x} {y} {z}"/><mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>
    <visual><origin xyz="{x} {y} {z}"/><geometry><sphere radius="{radius}"/></geometry></visual>
  </link>"""


def planar_urdf(
    kinds: tuple[str, str],
    lengths: tuple[float, float],
    masses: tuple[float, float, float],
    com3: tuple[float, float, float],
    vertical: bool,
) -> str:
    """A three-joint planar arm: axes along z (horizontal plane) or y (vertical plane)."""
    axis = "0 1 0" if vertical else "0 0 1"
    joints = []
    for k, kind in enumerate(kinds):
        slide = "1 0 0" if k == 0 else ("0 0 1" if vertical else "0 1 0")
        parent = "base" if k == 0 else f"link{k}"
        offset = 0.0 if k == 0 else lengths[k - 1]
        if kind == "R":
            limit = '<limit lower="-6.3" upper="6.3" effort="100" velocity="10"/>'
            joints.append(
                f'<joint name="j{k + 1}" type="revolute"><parent link="{parent}"/>'
                f'<child link="link{k + 1}"/><origin xyz="{offset} 0 0"/><axis xyz="{axis}"/>'
                f"{limit}</joint>"
            )
        else:
            limit = '<limit lower="-5" upper="5" effort="100" velocity="10"/>'
            joints.append(
                f'<joint name="j{k + 1}" type="prismatic"><parent link="{parent}"/>'
                f'<child link="link{k + 1}"/><origin xyz="{offset} 0 0"/><axis xyz="{slide}"/>'
                f"{limit}</joint>"
            )
    joints.append(
        f'<joint name="j3" type="continuous"><parent link="link2"/><child link="link3"/>'
        f'<origin xyz="{lengths[1]} 0 0"/><axis xyz="{axis}"/>'
        '<limit effort="0" velocity="100"/></joint>'
    )
    links = [
        '<link name="base"/>',
        _link("link1", masses[0], (lengths[0] / 2, 0, 0)),
        _link("link2", masses[1], (lengths[1] / 2, 0, 0)),
        _link("link3", masses[2], com3),
    ]
    return '<?xml version="1.0"?>\n<robot name="generated">' + "".join(links + joints) + "</robot>"


@settings(
    max_examples=30,
    deadline=None,
    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow],
)
@given(
    kinds=st.sampled_from([("R", "R"), ("R", "P"), ("P", "R"), ("P", "P")]),
    lengths=st.tuples(st.floats(0.5, 1.5), st.floats(0.5, 1.5)),
    masses=st.tuples(st.floats(0.5, 10.0), st.floats(0.5, 10.0), st.floats(0.2, 3.0)),
    com=st.tuples(st.floats(0.1, 0.8), st.floats(-0.3, 0.3), st.floats(-0.1, 0.1)),
    vertical=st.booleans(),
    q_start=st.tuples(st.floats(-0.8, 0.8), st.floats(0.3, 1.2)),
    q_goal=st.tuples(st.floats(-0.8, 0.8), st.floats(0.3, 1.2)),
    theta=st.tuples(st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi)),
    xi=st.floats(0.1, 2.0),
)
def test_generated_planar_arms_have_zero_passive_torque(
    tmp_path_factory, kinds, lengths, masses, com, vertical, q_start, q_goal, theta, xi
) -> None:
    """Random lengths, masses and off-axis centres of mass; with gravity in the plane or not."""
    path = tmp_path_factory.mktemp("urdf") / "arm.urdf"
    path.write_text(planar_urdf(kinds, lengths, masses, com, vertical))
    arm = load_arm(path)
    assert arm.kind == "".join(kinds) + "R"
    assert np.linalg.norm(arm.gravity) == pytest.approx(9.81 if vertical else 0.0)
    d3 = math.hypot(com[0], com[2] if vertical else com[1])
    assert arm.d3 == pytest.approx(d3)
    starts = [arm.link_pose(np.array([*q, 0.0]))[0] for q in (q_start, q_goal)]
    start = LinkState(starts[0][0], starts[0][1], theta[0])
    goal = LinkState(starts[1][0], starts[1][1], theta[1])
    sign = -1.0 if xi > 1.0 else 1.0
    try:
        plan = plan_motion(arm, start, goal, 5.0, (sign * xi, sign * xi))
    except PassiveArmError:
        assume(False)
        return
    sample = plan.sample(plan.times(401))
    scale = max(1.0, float(np.abs(sample.tau[:, :2]).max()))
    assert np.max(np.abs(sample.tau[:, 2])) < PASSIVE_TORQUE_BOUND * scale


def test_generic_path_gives_the_bundled_plan(rrr) -> None:
    generic = load_arm(URDF_FILES[-1], actuated=("joint1", "joint2"), passive="joint3")
    a = REST_TO_REST.plan(rrr).sample(np.linspace(0.0, 10.0, 101))
    b = REST_TO_REST.plan(generic).sample(np.linspace(0.0, 10.0, 101))
    assert np.allclose(a.joints.q, b.joints.q) and np.allclose(a.tau, b.tau)


def test_vertical_rrr_with_gravity(tmp_path: Path) -> None:
    """The paper's arm in a vertical plane: the gravity-extended flat maps keep tau3 = 0."""
    text = URDF_FILES[-1].read_text().replace('<axis xyz="0 0 1"/>', '<axis xyz="0 1 0"/>')
    path = tmp_path / "vertical.urdf"
    path.write_text(text)
    arm = load_arm(path)
    assert np.allclose(arm.gravity, [0.0, -9.81])
    plan = plan_motion(arm, LinkState(1.0, 1.0, -1.2), LinkState(1.5, 0.8, -1.8), 3.0, (-9, -9))
    sample = plan.sample(plan.times(1001))
    assert np.max(np.abs(sample.tau[:, 2])) < PASSIVE_TORQUE_BOUND
    flat = load_arm(path, gravity=False)
    assert np.allclose(flat.gravity, 0.0)


@pytest.mark.parametrize(
    ("gravity", "make_task"), [(True, rest_to_rest_task), (False, braking_task)]
)
def test_ur5_subarm(gravity, make_task) -> None:
    arm = load_ur5_subarm(gravity)
    assert arm.joint_names == ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint")
    assert arm.kind == "RRR" and not arm.missing_meshes
    assert np.linalg.norm(arm.gravity) == pytest.approx(9.81 if gravity else 0.0)
    task = make_task(arm)
    plan = task.plan(arm)
    sample = plan.sample(plan.times(1001))
    assert np.max(np.abs(sample.tau[:, 2])) < PASSIVE_TORQUE_BOUND
    link = plan.link([0.0, task.duration])
    assert np.allclose([link.x, link.y], [[task.start.x, task.goal.x], [task.start.y, task.goal.y]])


def test_ur5_locked_joints_take_their_values() -> None:
    joints = {"actuated": ("shoulder_lift_joint", "elbow_joint"), "passive": "wrist_1_joint"}
    straight = load_arm(ur5_urdf(), **joints)
    turned = load_arm(ur5_urdf(), **joints, lock={"wrist_2_joint": 1.0, "shoulder_pan_joint": 0.5})
    assert turned.model.nv == 3
    # the pan turns the vertical plane about the world z axis by 0.5 rad
    normal, turned_normal = straight.plane.rotation[:, 2], turned.plane.rotation[:, 2]
    assert abs(normal @ turned_normal) == pytest.approx(math.cos(0.5))
    task = rest_to_rest_task(turned)
    sample = task.plan(turned).sample(np.linspace(0.0, task.duration, 201))
    assert np.max(np.abs(sample.tau[:, 2])) < PASSIVE_TORQUE_BOUND


# --- bad input ----------------------------------------------------------------------------


def _rrr_text() -> str:
    return URDF_FILES[-1].read_text()


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    return path


def test_unknown_joint_names_list_the_choices() -> None:
    with pytest.raises(UnknownJointError) as info:
        load_arm(ur5_urdf(), passive="wrist_one")
    assert str(info.value) == (
        "unknown passive joint 'wrist_one'; the candidates are shoulder_pan_joint, "
        "shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint"
    )
    with pytest.raises(UnknownJointError, match="unknown actuated joint 'elbow'"):
        load_arm(ur5_urdf(), actuated=("shoulder_lift_joint", "elbow"), passive="wrist_1_joint")
    with pytest.raises(UnknownJointError, match="unknown locked joint 'wrist_1_joint'"):
        load_arm(ur5_urdf(), passive="wrist_1_joint", lock={"wrist_1_joint": 0.0})


def test_passive_joint_before_the_actuated_pair() -> None:
    with pytest.raises(
        ArmStructureError, match="must come after the actuated joint 'wrist_2_joint'"
    ):
        load_arm(ur5_urdf(), actuated=("elbow_joint", "wrist_2_joint"), passive="wrist_1_joint")


def test_prismatic_passive_joint(tmp_path: Path) -> None:
    text = (
        _rrr_text()
        .replace(
            '<joint name="joint3" type="continuous">', '<joint name="joint3" type="prismatic">'
        )
        .replace(
            '<limit effort="0" velocity="100"/>',
            '<limit lower="0" upper="1" effort="0" velocity="1"/>',
        )
    )
    with pytest.raises(ArmStructureError, match="passive joint 'joint3' is prismatic"):
        load_arm(_write(tmp_path, text))


def test_fewer_than_three_movable_joints(tmp_path: Path) -> None:
    text = _rrr_text().replace(
        '<joint name="joint2" type="revolute">', '<joint name="joint2" type="fixed">'
    )
    with pytest.raises(ArmStructureError, match="has 2 movable joints"):
        load_arm(_write(tmp_path, text))


def test_ur5_has_no_joint_marked_passive() -> None:
    with pytest.raises(ArmStructureError, match=r"no joint is marked passive.*--passive NAME"):
        load_arm(ur5_urdf())


LINK3_INERTIAL = '<mass value="1"/>\n      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.08333'


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('<mass value="5"/>', '<mass value="-5"/>', "link 'link2' has mass -5 kg"),
        (
            'izz="0.9375"',
            'izz="-0.9375"',
            "link 'link2' has an inertia matrix that is not positive",
        ),
        (
            '<mass value="5"/>',
            '<mass value="0"/>',
            "link 'link2' has zero mass but a nonzero inertia",
        ),
    ],
)
def test_unphysical_inertials(tmp_path: Path, old: str, new: str, message: str) -> None:
    text = _rrr_text()
    assert old in text
    with pytest.raises(InertiaError, match=message):
        load_arm(_write(tmp_path, text.replace(old, new, 1)))


def test_massless_passive_link(tmp_path: Path) -> None:
    """A massless dummy link is legal URDF (zero mass and inertia), but not as the passive link."""
    text = _rrr_text()
    start = text.index(LINK3_INERTIAL)
    end = text.index("</inertial>", start)
    massless = '<mass value="0"/>\n      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>'
    path = _write(tmp_path, text[:start] + massless + text[end:])
    with pytest.raises(ArmStructureError, match="the passive link of 'joint3' has mass 0"):
        load_arm(path)


def test_parallel_prismatic_pair(tmp_path: Path) -> None:
    path = _write(
        tmp_path, (URDF_FILES[0].read_text()).replace('<axis xyz="0 1 0"/>', '<axis xyz="1 0 0"/>')
    )
    with pytest.raises(ArmStructureError, match="cannot move the passive joint in two directions"):
        load_arm(path)


def test_missing_mesh_still_loads_the_dynamics(tmp_path: Path) -> None:
    text = _rrr_text().replace(
        '<geometry><sphere radius="0.05"/></geometry>',
        '<geometry><mesh filename="package://nowhere/meshes/knob.stl"/></geometry>',
    )
    arm = load_arm(_write(tmp_path, text))
    assert [m.uri for m in arm.missing_meshes] == ["package://nowhere/meshes/knob.stl"]
    assert pytest.approx(2.0 / 3.0) == arm.K


def test_a_broken_robot_is_refused(tmp_path: Path) -> None:
    path = _write(tmp_path, '<robot name="x"><joint name="j" type="revolute"/></robot>')
    with pytest.raises(URDFParseError, match="cannot read URDF"):
        load_arm(path)


def test_passive_joint_with_stops(tmp_path: Path) -> None:
    """A revolute passive joint has limits: the rest-to-rest swing (about -315 deg) breaks them."""
    text = (
        _rrr_text()
        .replace('<joint name="joint3" type="continuous">', '<joint name="joint3" type="revolute">')
        .replace(
            '<limit effort="0" velocity="100"/>',
            '<limit lower="-3.1" upper="3.1" effort="0" velocity="100"/>',
        )
    )
    arm = load_arm(_write(tmp_path, text))
    assert arm.upper_limits[2] == pytest.approx(3.1)
    with pytest.raises(WorkspaceError, match=r"^at t = .*passive joint 'joint3' reaches"):
        REST_TO_REST.plan(arm)
    wide = load_arm(
        _write(tmp_path, text.replace('lower="-3.1" upper="3.1"', 'lower="-8" upper="8"'))
    )
    q3 = REST_TO_REST.plan(wide).joints(np.linspace(0.0, 10.0, 501)).q[:, 2]
    assert np.all((q3 >= -8.0) & (q3 <= 8.0)) and q3.min() < -6.0  # the swing is kept whole
