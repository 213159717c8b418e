"""Reading and validating a URDF file before Pinocchio loads it.

yourdfpy gives what Pinocchio does not expose well: joint types, names and effort limits, link
inertials, and the mesh files the visuals need. Problems are reported with the link or joint they
concern and what to change, instead of a parser traceback.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yourdfpy
from numpy.typing import NDArray

from passive_arm.exceptions import InertiaError, URDFNotFoundError, URDFParseError


@dataclass(frozen=True)
class JointInfo:
    """A URDF joint: ``type`` as in the file ("revolute", "continuous", "prismatic", "fixed", ...);
    ``effort`` [N m or N] is None where the file gives no limit."""

    name: str
    type: str
    parent: str
    child: str
    effort: float | None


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
    try:
        urdf = yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        )
    except Exception as error:  # yourdfpy raises many kinds; all mean the file is not usable
        raise URDFParseError(path, f"{type(error).__name__}: {error}") from None
    robot = urdf.robot
    for link in robot.links:
        _check_inertial(link)
    joints = tuple(
        JointInfo(
            name=j.name,
            type=j.type,
            parent=j.parent,
            child=j.child,
            effort=None if j.limit is None or j.limit.effort is None else float(j.limit.effort),
        )
        for j in robot.joints
    )
    meshes = tuple(
        MeshFile(link.name, uri, _resolve(path, uri))
        for link in robot.links
        for visual in link.visuals
        if visual.geometry is not None and visual.geometry.mesh is not None
        for uri in [visual.geometry.mesh.filename]
    )
    return Description(path=path, name=robot.name, joints=joints, meshes=meshes)


def _check_inertial(link: yourdfpy.Link) -> None:
    inertial = link.inertial
    if inertial is None:
        return
    mass = float(inertial.mass or 0.0)
    inertia: NDArray[np.float64] = np.asarray(
        inertial.inertia if inertial.inertia is not None else np.zeros((3, 3)), dtype=float
    )
    if mass < 0.0:
        raise InertiaError(link.name, f"has mass {mass:g} kg; masses must be positive")
    if mass == 0.0:
        if np.any(inertia != 0.0):
            raise InertiaError(link.name, "has zero mass but a nonzero inertia")
        return
    eigenvalues = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    if eigenvalues.min() <= 0.0:
        raise InertiaError(
            link.name,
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
