"""URDFs: every number finite, axes nonzero, locks within limits, declared dynamics reported."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from conftest import URDF_FILES
from passive_arm import load_arm
from passive_arm.cli import main
from passive_arm.exceptions import (
    LockBreaksPlaneError,
    LockValueError,
    NotPlanarError,
    URDFDynamicsWarning,
    URDFValueError,
)
from passive_arm.ur5 import ur5_urdf

RRR = URDF_FILES[-1]

# (text in rrr.urdf, replacement, element named in the message, value)
BAD_NUMBERS = [
    ('<mass value="5"/>', '<mass value="nan"/>', "<mass value> of link 'link2'", "nan"),
    ('izz="0.9375"', 'izz="inf"', "<inertia izz> of link 'link2'", "inf"),
    ('<origin xyz="1.5 0 0"/>', '<origin xyz="1.5 NaN 0"/>',
     "<origin xyz> of joint 'joint2'", "1.5 NaN 0"),
    ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 -inf"/>', "<axis xyz> of joint 'joint1'", "0 0 -inf"),
    ('effort="300" velocity="10"', 'effort="300" velocity="nan"',
     "<limit velocity> of joint 'joint2'", "nan"),
    ('<mass value="5"/>', '<mass value="five"/>', "<mass value> of link 'link2'", "five"),
]  # fmt: skip


def _write(tmp_path: Path, old: str, new: str) -> Path:
    text = RRR.read_text()
    assert old in text
    path = tmp_path / "arm.urdf"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(("old", "new", "element", "value"), BAD_NUMBERS)
def test_a_bad_number_anywhere_is_refused_with_file_element_and_value(
    tmp_path: Path, old: str, new: str, element: str, value: str
) -> None:
    path = _write(tmp_path, old, new)
    with pytest.raises(URDFValueError) as caught:
        load_arm(path)
    assert caught.value.element == element and caught.value.value == value
    assert str(path) in str(caught.value) and f"{element} is '{value}'" in str(caught.value)


@pytest.mark.parametrize(("old", "new", "element", "value"), BAD_NUMBERS[:3])
def test_the_cli_refuses_them_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], old: str, new: str, element: str, value: str
) -> None:
    assert main(["plan", "--urdf", str(_write(tmp_path, old, new))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{element} is '{value}'" in err


def test_a_zero_axis_is_refused(tmp_path: Path) -> None:
    path = _write(tmp_path, '<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>')
    with pytest.raises(URDFValueError, match=r"<axis xyz> of joint 'joint1' is '0 0 0', a zero"):
        load_arm(path)


def test_a_lock_outside_the_joints_limits_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    joints = {"actuated": ("shoulder_lift_joint", "elbow_joint"), "passive": "wrist_1_joint"}
    with pytest.raises(LockValueError) as caught:
        load_arm(ur5_urdf(), **joints, lock={"shoulder_pan_joint": 7.0})
    assert caught.value.joint == "shoulder_pan_joint" and caught.value.value == 7.0
    assert re.search(
        r"'shoulder_pan_joint' is 7 rad, outside its URDF limits \[-6.28", str(caught.value)
    )
    argv = ["plan", "--urdf", str(ur5_urdf()), "--actuated", "shoulder_lift_joint", "elbow_joint"]
    argv += ["--passive", "wrist_1_joint", "--lock", "shoulder_pan_joint=7"]
    assert main(argv) == 2
    assert "outside its URDF limits" in capsys.readouterr().err


@pytest.mark.filterwarnings("ignore::passive_arm.exceptions.URDFDynamicsWarning")
def test_a_lock_that_breaks_the_plane_is_named(capsys: pytest.CaptureFixture[str]) -> None:
    """The Panda is planar with panda_joint3 at 0; at 0.5 rad it tilts panda_joint2's axis: the
    error names the lock and its value, not only the joint whose axis it tilted. A lock that keeps
    the plane (panda_joint1, before the chain) loads."""
    with pytest.raises(LockBreaksPlaneError) as caught:
        load_arm("panda", lock={"panda_joint3": 0.5, "panda_joint1": 0.3})
    assert caught.value.locks == {"panda_joint3": 0.5}
    assert caught.value.joint == "panda_joint2"
    assert str(caught.value).startswith(
        "locking 'panda_joint3' at 0.5 rad takes the joints out of one plane (the axis of "
        "revolute joint 'panda_joint2' is not parallel to the passive joint's axis"
    )
    assert "while with it at 0 the arm is planar" in str(caught.value)
    assert load_arm("panda", lock={"panda_joint1": 0.3}).joint_names[2] == "panda_joint6"
    assert main(["plan", "--robot", "panda", "--lock", "panda_joint5=0.4"]) == 2
    assert "locking 'panda_joint5' at 0.4 rad takes the joints out" in capsys.readouterr().err


def test_a_plane_broken_by_the_file_itself_blames_no_lock(tmp_path: Path) -> None:
    path = tmp_path / "tilted.urdf"
    path.write_text(RRR.read_text().replace('<axis xyz="0 0 1"/>', '<axis xyz="0 1 0"/>', 1))
    with pytest.raises(NotPlanarError) as caught:
        load_arm(path)
    assert not isinstance(caught.value, LockBreaksPlaneError)
    assert caught.value.joint == "joint1"


def test_declared_damping_is_a_warning_with_the_values(tmp_path: Path) -> None:
    text = RRR.read_text()
    passive = text.index('<joint name="joint3"')
    end = text.index("</joint>", passive)
    path = tmp_path / "damped.urdf"
    path.write_text(text[:end] + '  <dynamics damping="0.1" friction="0.02"/>\n  ' + text[end:])
    with pytest.warns(
        URDFDynamicsWarning, match=r"the passive joint 'joint3' .* damping 0.1 and friction 0.02"
    ):
        load_arm(path)
