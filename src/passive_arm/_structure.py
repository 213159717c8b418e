"""Reading an arm off a URDF's Pinocchio model, for :func:`passive_arm.model.load_arm`: which
joints make it (the passive one, the actuated pair before it, the others locked), their planar
twists, the passive link's inertia, and the checks that they form a planar arm."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from passive_arm.exceptions import (
    ArmStructureError,
    LockValueError,
    NonFiniteInputError,
    NotPlanarError,
    UnknownJointError,
    shown,
)
from passive_arm.plane import Plane, Twist2
from passive_arm.urdf import Description

JointType = Literal["R", "P"]

AXIS_TOLERANCE = 1e-9
"""Below this norm [1 or m] a Jacobian column's angular or linear part counts as zero."""

_REVOLUTE = ("revolute", "continuous")
_ONE_DOF = ("revolute", "continuous", "prismatic")


def select_joints(
    model: pin.Model,
    description: Description,
    actuated: Sequence[str] | None,
    passive: str | None,
    lock: Mapping[str, float] | None,
) -> tuple[tuple[str, str, str], list[int], NDArray[np.float64]]:
    """The (actuated, actuated, passive) names, the joints to lock and their configuration."""
    movable = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv > 0]
    if len(movable) < 3:
        raise ArmStructureError(
            f"'{description.path}' has {len(movable)} movable joints "
            f"({', '.join(movable) or 'none'}); passive-arm needs three: two actuated joints, "
            "then the passive one"
        )
    passive = _passive_joint(description, movable, passive)
    pair = _actuated_pair(model, description, movable, passive, actuated)
    chosen = (pair[0], pair[1], passive)
    lockable = [n for n in movable if n not in chosen]
    reference = _locked_configuration(model, lockable, dict(lock or {}))
    locked = [int(model.getJointId(n)) for n in lockable]
    return chosen, locked, reference


def _passive_joint(description: Description, movable: list[str], passive: str | None) -> str:
    """The named passive joint, or the one marked with effort="0", checked to be rotational."""
    if passive is None:
        marked = [j.name for j in description.joints if j.name in movable and j.effort == 0.0]
        if len(marked) != 1:
            raise ArmStructureError(
                f"{'no joint is' if not marked else 'several joints are'} marked passive with "
                f'effort="0" ({", ".join(marked) or "none"}); mark exactly one, or name it '
                f"(--passive NAME); movable joints: {', '.join(movable)}"
            )
        passive = marked[0]
    if passive not in movable:
        raise UnknownJointError(passive, "passive", tuple(movable))
    if description.joint(passive).type not in _REVOLUTE:
        raise ArmStructureError(
            f"the passive joint '{passive}' is {description.joint(passive).type}; "
            "it must be revolute or continuous"
        )
    return passive


def _actuated_pair(
    model: pin.Model,
    description: Description,
    movable: list[str],
    passive: str,
    actuated: Sequence[str] | None,
) -> list[str]:
    """The two actuated joints (default: the two movable ones before the passive joint), in
    chain order."""
    passive_id = int(model.getJointId(passive))
    ancestors = [model.names[j] for j in model.supports[passive_id] if 0 < j < passive_id]
    ancestors = [n for n in ancestors if n in movable]
    if actuated is None:
        if len(ancestors) < 2:
            raise ArmStructureError(
                f"the passive joint '{passive}' has {len(ancestors)} movable joints before it "
                f"({', '.join(ancestors) or 'none'}); it needs two actuated joints before it"
            )
        actuated = ancestors[-2:]
    pair = list(actuated)
    if len(pair) != 2 or pair[0] == pair[1]:
        raise ArmStructureError(f"give two different actuated joints, got {shown(pair)}")
    for name in pair:
        if name not in movable:
            raise UnknownJointError(name, "actuated", tuple(n for n in movable if n != passive))
        if name not in ancestors:
            raise ArmStructureError(
                f"the passive joint '{passive}' must come after the actuated joint '{name}' in "
                f"the chain; joints before it: {', '.join(ancestors) or 'none'}"
            )
        if description.joint(name).type not in _ONE_DOF:
            raise ArmStructureError(
                f"actuated joint '{name}' is {description.joint(name).type}; "
                "use revolute, continuous or prismatic joints"
            )
    pair.sort(key=lambda n: int(model.getJointId(n)))
    return pair


def _locked_configuration(
    model: pin.Model, lockable: list[str], values: dict[str, float]
) -> NDArray[np.float64]:
    """The full model's configuration with each locked joint at ``values`` (default: neutral)."""
    for name in values:
        if name not in lockable:
            raise UnknownJointError(name, "locked", tuple(lockable))
    reference = np.asarray(pin.neutral(model), dtype=float).copy()
    for name, value in values.items():
        joint = model.joints[model.getJointId(name)]
        if not np.isfinite(value):
            raise NonFiniteInputError(f"lock value of '{name}'", value)
        if joint.nq == 1:
            lower = float(model.lowerPositionLimit[joint.idx_q])
            upper = float(model.upperPositionLimit[joint.idx_q])
            if not lower <= value <= upper:
                unit = joint_unit(model, name)
                raise LockValueError(name, float(value), lower, upper, unit)
        if joint.nq == 2:
            reference[joint.idx_q : joint.idx_q + 2] = [np.cos(value), np.sin(value)]
        else:
            reference[joint.idx_q] = value
    return reference


def joint_unit(model: pin.Model, name: str) -> str:
    """The unit of the joint ``name``'s coordinate: "m" for a prismatic joint, else "rad"."""
    kind = model.joints[model.getJointId(name)].shortname().removeprefix("JointModel")
    return "m" if kind.startswith("P") else "rad"


def zero_configuration(
    model: pin.Model, data: pin.Data, passive_id: int, passive: str
) -> tuple[NDArray[np.float64], NDArray[np.float64], pin.SE3]:
    """At the zero configuration: the world Jacobian (6, 3) and local Jacobian (6, 3) of the
    passive joint's frame and its placement, refused if the passive joint is prismatic."""
    pin.computeJointJacobians(model, data, pin.neutral(model))
    pin.updateFramePlacements(model, data)
    spatial = np.asarray(pin.getJointJacobian(model, data, passive_id, pin.WORLD))
    local = np.asarray(pin.getJointJacobian(model, data, passive_id, pin.LOCAL))
    if np.linalg.norm(local[:3, 2]) > AXIS_TOLERANCE:
        raise ArmStructureError(
            f"the passive joint '{passive}' is prismatic; it must be revolute or continuous"
        )
    return spatial, local, data.oMi[passive_id].copy()


def twists(
    names: list[str], spatial: NDArray[np.float64], plane: Plane
) -> tuple[tuple[JointType, JointType, JointType], tuple[Twist2, Twist2, Twist2]]:
    """Each joint's type and planar twist from the world Jacobian's columns at the zero
    configuration, refused unless every joint acts in the plane."""
    normal = plane.rotation[:, 2]
    types: list[JointType] = []
    twists = []
    for k in range(3):
        v, w = spatial[:3, k], spatial[3:, k]
        if np.linalg.norm(w) > AXIS_TOLERANCE:
            if np.linalg.norm(np.cross(w, normal)) > 1e-6:
                raise NotPlanarError(names[k], "revolute", normal.tolist())
            types.append("R")
            omega = float(normal @ w)
            twists.append(
                Twist2(plane.vector_to_plane(v + np.cross(w, plane.origin)), round(omega))
            )
        else:
            if abs(normal @ v) > 1e-6:
                raise NotPlanarError(names[k], "prismatic", normal.tolist())
            types.append("P")
            twists.append(Twist2(plane.vector_to_plane(v), 0.0))
    return (types[0], types[1], types[2]), (twists[0], twists[1], twists[2])


def passive_inertia(
    model: pin.Model, passive_id: int, local: NDArray[np.float64]
) -> tuple[float, float, float, NDArray[np.float64]]:
    """m3 [kg], d3 [m], I3 [kg m^2] of the passive link and its centre of mass's lever
    perpendicular to the joint axis (3,) [m], in the joint frame."""
    inertia = model.inertias[passive_id]
    axis_local = local[3:, 2] / np.linalg.norm(local[3:, 2])
    lever = np.asarray(inertia.lever)
    lever_perp = lever - (lever @ axis_local) * axis_local
    I3 = float(axis_local @ np.asarray(inertia.inertia) @ axis_local)
    return float(inertia.mass), float(np.linalg.norm(lever_perp)), I3, lever_perp


def check_mass_matrix(model: pin.Model, data: pin.Data, path: Path, names: list[str]) -> None:
    """Every link moved by the three joints must carry mass: M(q) positive definite."""
    M = pin.crba(model, data, pin.neutral(model))
    if np.linalg.eigvalsh(np.triu(M) + np.triu(M, 1).T).min() <= 1e-12:
        raise ArmStructureError(
            f"the joint-space inertia matrix of '{path}' is singular: a link moved by "
            f"{', '.join(names)} has no mass or inertia; give its <inertial> a mass"
        )


def check_actuation(name: str, model: pin.Model, passive_id: int, plane: Plane) -> None:
    """The actuated pair must move the passive joint in two independent directions somewhere."""
    data = model.createData()
    rng = np.random.default_rng(0)
    for v in rng.uniform(-np.pi, np.pi, (8, model.nv)):
        pin.computeJointJacobians(model, data, pin.integrate(model, pin.neutral(model), v))
        J = pin.getJointJacobian(model, data, passive_id, pin.LOCAL_WORLD_ALIGNED)[:3, :2]
        if abs(np.linalg.det(plane.vector_to_plane(np.asarray(J).T))) > 1e-9:
            return
    raise ArmStructureError(
        f"the actuated joints of '{name}' cannot move the passive joint in two directions "
        "(e.g. two parallel prismatic axes); choose joints that span the plane"
    )


def joint_limit(
    model: pin.Model, joint_id: int, limits: NDArray[np.float64], unbounded: float
) -> float:
    """A one-coordinate joint's limit from Pinocchio's ``limits``, else ``unbounded``."""
    joint = model.joints[joint_id]
    if joint.nq != 1:
        return unbounded
    return float(limits[joint.idx_q])
