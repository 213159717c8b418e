"""Reading and validating a URDF file before Pinocchio loads it.

The file is read with the standard library's XML parser: joint types, names, limits and
dynamics, link inertials and the mesh files the visuals need. Every number is checked to be
finite and every joint axis to be nonzero; problems are reported with the file, the element and
the value, instead of a parser traceback or a silently dropped value.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from passive_arm.exceptions import InertiaError, URDFNotFoundError, URDFParseError, URDFValueError


@dataclass(frozen=True)
class JointInfo:
    """A URDF joint: ``type`` as in the file ("revolute", "continuous", "prismatic", "fixed", ...);
    ``effort`` [N m or N] is None where the file gives no limit; ``damping`` [N m s/rad or N s/m]
    and ``friction`` [N m or N] as in its ``<dynamics>`` (0 where absent)."""

    name: str
    type: str
    parent: str
    child: str
    effort: float | None
    damping: float = 0.0
    friction: float = 0.0


@dataclass(frozen=True)
class MeshFile:
    """A mesh a visual refers to: the URI as written and the file it resolves to (None: missing)."""

    link: str
    uri: str
    path: Path | None


@dataclass(frozen=True)
class Description:
    """What passive-arm needs from a URDF besides Pinocchio's model."""

    path: Path
    name: str
    joints: tuple[JointInfo, ...]
    meshes: tuple[MeshFile, ...]

    def joint(self, name: str) -> JointInfo:
        """The joint called ``name``."""
        return next(j for j in self.joints if j.name == name)

    @property
    def missing_meshes(self) -> tuple[MeshFile, ...]:
        """Meshes that cannot be found: the dynamics load, the viewer cannot draw them."""
        return tuple(m for m in self.meshes if m.path is None)


NUMERIC_ATTRIBUTES: dict[str, tuple[str, ...]] = {
    "origin": ("xyz", "rpy"),
    "axis": ("xyz",),
    "mass": ("value",),
    "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
    "limit": ("lower", "upper", "effort", "velocity"),
    "dynamics": ("damping", "friction"),
    "mimic": ("multiplier", "offset"),
    "safety_controller": ("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"),
    "calibration": ("rising", "falling"),
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "sphere": ("radius",),
    "mesh": ("scale",),
}
"""The URDF attributes that hold numbers, by element: each must be finite."""


def read_description(path: Path) -> Description:
    """Parse and validate ``path``: a clear error for a missing, malformed or unphysical file."""
    try:
        is_file = path.is_file()
    except OSError:
        is_file = False
    if not is_file:
        raise URDFNotFoundError(path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as error:
        raise URDFParseError(path, f"malformed XML ({error})") from None
    except OSError as error:
        raise URDFParseError(path, error.strerror or str(error)) from None
    if root.tag != "robot":
        raise URDFParseError(path, f"the root element is <{root.tag}>, not <robot>")
    check_numbers(path, root)
    links = root.findall("link")
    for link in links:
        _check_inertial(_name(path, link), link)
    joints = tuple(_joint(path, j) for j in root.findall("joint"))
    names = {_name(path, link) for link in links}
    for joint in joints:
        for end in (joint.parent, joint.child):
            if end not in names:
                raise URDFParseError(path, f"joint '{joint.name}' refers to no link '{end}'")
    meshes = tuple(
        MeshFile(link.get("name", ""), uri, _resolve(path, uri))
        for link in links
        for mesh in link.findall("visual/geometry/mesh")
        for uri in [mesh.get("filename", "")]
    )
    return Description(path=path, name=root.get("name", ""), joints=joints, meshes=meshes)


def check_numbers(path: Path, root: ET.Element) -> None:
    """Every number of a link or joint is finite and every joint axis nonzero, or
    :class:`URDFValueError` names the element and the value."""
    for owner in root:
        label = f"{owner.tag} '{owner.get('name', '?')}'"
        for element in owner.iter():
            for attribute in NUMERIC_ATTRIBUTES.get(element.tag, ()):
                text = element.get(attribute)
                if text is None:
                    continue
                where = f"<{element.tag} {attribute}> of {label}"
                try:
                    values = [float(v) for v in text.split()]
                except ValueError:
                    raise URDFValueError(path, where, text, "not a number") from None
                if not all(math.isfinite(v) for v in values):
                    raise URDFValueError(path, where, text, "not a finite number")
                if element.tag == "axis" and owner.tag == "joint" and not any(values):
                    raise URDFValueError(path, where, text, "a zero vector; give the axis")


def _name(path: Path, element: ET.Element) -> str:
    name = element.get("name")
    if not name:
        raise URDFParseError(path, f"a <{element.tag}> has no name")
    return name


def _joint(path: Path, element: ET.Element) -> JointInfo:
    name = _name(path, element)
    kind = element.get("type")
    ends = [element.find(end) for end in ("parent", "child")]
    if kind is None or any(e is None or not e.get("link") for e in ends):
        raise URDFParseError(
            path, f"joint '{name}' needs a type, a <parent link=...> and a <child link=...>"
        )
    limit, dynamics = element.find("limit"), element.find("dynamics")
    effort = None if limit is None or limit.get("effort") is None else float(limit.get("effort", 0))
    damping = float(dynamics.get("damping", 0.0)) if dynamics is not None else 0.0
    friction = float(dynamics.get("friction", 0.0)) if dynamics is not None else 0.0
    parent, child = (str(e.get("link")) for e in ends if e is not None)
    return JointInfo(name, kind, parent, child, effort, damping, friction)


def _check_inertial(name: str, link: ET.Element) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        return
    mass_element = inertial.find("mass")
    mass = float(mass_element.get("value", 0.0)) if mass_element is not None else 0.0
    element = inertial.find("inertia")
    inertia: NDArray[np.float64] = np.zeros((3, 3))
    if element is not None:
        ixx, ixy, ixz, iyy, iyz, izz = (
            float(element.get(k, 0.0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        )
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if mass < 0.0:
        raise InertiaError(name, f"has mass {mass:g} kg; masses must be positive")
    if mass == 0.0:
        if np.any(inertia != 0.0):
            raise InertiaError(name, "has zero mass but a nonzero inertia")
        return
    eigenvalues = np.linalg.eigvalsh(inertia)
    if eigenvalues.min() <= 0.0:
        raise InertiaError(
            name,
            f"has an inertia matrix that is not positive definite (eigenvalues "
            f"{np.round(eigenvalues, 9).tolist()} kg m^2); give ixx, iyy, izz > 0 that satisfy "
            "the triangle inequality",
        )


def _resolve(urdf_path: Path, uri: str) -> Path | None:
    """The file behind a mesh URI: package://PKG/REST, file://PATH or relative to the URDF."""
    if uri.startswith("file://"):
        candidate = Path(uri[len("file://") :])
        return candidate if candidate.is_file() else None
    if uri.startswith("package://"):
        package, _, rest = uri[len("package://") :].partition("/")
        for folder in urdf_path.resolve().parents:
            if folder.name == package and (folder / rest).is_file():
                return folder / rest
            if (folder / package / rest).is_file():
                return folder / package / rest
        return None
    candidate = (urdf_path.parent / uri).resolve()
    return candidate if candidate.is_file() else None
