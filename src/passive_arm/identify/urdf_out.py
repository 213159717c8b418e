"""Write the URDF of an identified arm: the original file with the three moving links'
``<inertial>`` and the three joints' ``<dynamics>`` replaced, every other byte as it was.

Pinocchio's body of a joint is the joint's child link merged with whatever hangs from it by fixed
(or, for a reduced model, locked) joints, in the child link's frame. The identified body minus
the nominal body is therefore added to the child link's own inertial (10 parameters are linear
in the body: D15), and the other merged links keep theirs. The new inertial keeps the old one's
``rpy`` (its inertia tensor written in those axes) and has its origin at the new centre of mass.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin

from passive_arm.exceptions import InconsistentParametersError, URDFParseError
from passive_arm.export import atomic_write
from passive_arm.identify.physical import is_rigid_body, shift_rows, symmetric
from passive_arm.model import Arm, ArmParameters
from passive_arm.urdf import read_description


def write_identified_urdf(nominal: Arm, parameters: ArmParameters, path: str | Path) -> Path:
    """Write ``nominal``'s URDF with ``parameters`` (the three bodies and the joints' friction)
    to ``path``, atomically; see the module docstring."""
    text = nominal.urdf_path.read_text(encoding="utf-8")
    description = read_description(nominal.urdf_path)
    for k, name in enumerate(nominal.joint_names):
        link = description.joint(name).child
        now = nominal.model.inertias[k + 1].toDynamicParameters()
        wanted = parameters.inertias[k].toDynamicParameters()
        text = _replace_inertial(text, link, wanted - now, str(nominal.urdf_path))
        friction = parameters.joint_friction
        text = _replace_dynamics(
            text, name, friction.damping[k], friction.friction[k], str(nominal.urdf_path)
        )
    with atomic_write(path) as handle:
        handle.write(text)
    return Path(path)


def _masked(text: str) -> str:
    """``text`` with its comments blanked out (same length), so that a search skips them."""
    return re.sub(r"<!--.*?-->", lambda m: " " * len(m.group(0)), text, flags=re.S)


def _element(text: str, tag: str, name: str, source: str) -> tuple[int, int]:
    """The span of the element ``<tag name="name" ...>...</tag>`` (or self-closed)."""
    masked = _masked(text)
    start = re.search(rf"<{tag}\s[^>]*\bname\s*=\s*([\"']){re.escape(name)}\1[^>]*>", masked)
    if start is None:
        raise URDFParseError(Path(source), f'no <{tag} name="{name}"> to write back into')
    if start.group(0).endswith("/>"):
        return start.start(), start.end()
    end = masked.find(f"</{tag}>", start.end())
    return start.start(), end + len(f"</{tag}>")


def _indent(text: str, position: int) -> str:
    line = text[text.rfind("\n", 0, position) + 1 : position]
    return line[: len(line) - len(line.lstrip())]


def _number(value: float) -> str:
    return repr(float(value) + 0.0)


def _replace_inertial(text: str, link: str, change: np.ndarray, source: str) -> str:
    """``text`` with link ``link``'s inertial plus the 10-parameter ``change``."""
    start, end = _element(text, "link", link, source)
    element = text[start:end]
    masked = _masked(element)
    found = re.search(r"<inertial\b.*?</inertial>", masked, flags=re.S)
    rpy = np.zeros(3)
    old = np.zeros(10)
    comments: list[str] = []
    if found is not None:
        old, rpy = _inertial_parameters(element[found.start() : found.end()])
        comments = re.findall(r"<!--.*?-->", element[found.start() : found.end()], flags=re.S)
    new = old + change
    mass = float(new[0])
    centre = new[1:4] / mass
    rotation = pin.rpy.rpyToMatrix(*rpy)
    about_centre = symmetric(shift_rows(centre) @ new)
    if not (mass > 0.0 and is_rigid_body(about_centre)):
        raise InconsistentParametersError(
            [f"link '{link}' would get mass {mass:.4g} kg and an inertia no rigid body has"]
        )
    local = rotation.T @ about_centre @ rotation
    inner = _indent(text, start) + "  "
    kept = "".join(f"{inner}  {comment}\n" for comment in comments)
    block = (
        f'<inertial>\n{kept}{inner}  <origin xyz="{" ".join(map(_number, centre))}" '
        f'rpy="{" ".join(map(_number, rpy))}"/>\n{inner}  <mass value="{_number(mass)}"/>\n'
        f'{inner}  <inertia ixx="{_number(local[0, 0])}" ixy="{_number(local[0, 1])}" '
        f'ixz="{_number(local[0, 2])}" iyy="{_number(local[1, 1])}" '
        f'iyz="{_number(local[1, 2])}" izz="{_number(local[2, 2])}"/>\n{inner}</inertial>'
    )
    if found is not None:
        element = element[: found.start()] + block + element[found.end() :]
    elif element.endswith("/>"):
        element = f"{element[:-2].rstrip()}>\n{inner}{block}\n{_indent(text, start)}</link>"
    else:
        opening = masked.index(">") + 1
        element = f"{element[:opening]}\n{inner}{block}{element[opening:]}"
    return text[:start] + element + text[end:]


def _inertial_parameters(inertial: str) -> tuple[np.ndarray, np.ndarray]:
    """The 10 parameters (in the link frame) and the rpy of an ``<inertial>`` element."""

    def values(tag: str, attribute: str, default: str) -> list[float]:
        found = re.search(rf"<{tag}\b[^>]*\b{attribute}\s*=\s*([\"'])(.*?)\1", inertial)
        return [float(v) for v in (found.group(2) if found else default).split()]

    xyz, rpy = (
        np.array(values("origin", "xyz", "0 0 0")),
        np.array(values("origin", "rpy", "0 0 0")),
    )
    mass = values("mass", "value", "0")[0]
    entries = {a: values("inertia", a, "0")[0] for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    local = np.array(
        [
            [entries["ixx"], entries["ixy"], entries["ixz"]],
            [entries["ixy"], entries["iyy"], entries["iyz"]],
            [entries["ixz"], entries["iyz"], entries["izz"]],
        ]
    )
    rotation = pin.rpy.rpyToMatrix(*rpy)
    inertia = pin.Inertia(mass, xyz, rotation @ local @ rotation.T)
    return np.asarray(inertia.toDynamicParameters()), rpy


def _replace_dynamics(text: str, joint: str, damping: float, friction: float, source: str) -> str:
    """``text`` with joint ``joint``'s ``<dynamics>`` set to ``damping`` and ``friction``."""
    start, end = _element(text, "joint", joint, source)
    element = text[start:end]
    tag = f'<dynamics damping="{_number(damping)}" friction="{_number(friction)}"/>'
    found = re.search(r"<dynamics\b[^>]*?(/>|>.*?</dynamics>)", _masked(element), flags=re.S)
    if found is not None:
        element = element[: found.start()] + tag + element[found.end() :]
    else:
        closing = element.rindex("</joint>")
        inner = _indent(text, start) + "  "
        before = element[:closing].rstrip()
        element = f"{before}\n{inner}{tag}\n{_indent(text, start)}</joint>"
    return text[:start] + element + text[end:]
