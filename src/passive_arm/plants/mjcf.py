"""An MJCF model with the rigid-body dynamics of an arm's Pinocchio model, for MuJoCo.

The three joints become three nested bodies, each placed in its parent's frame as Pinocchio's
joint placement, with the joint's axis and the link's (possibly merged, for a reduced model) mass,
centre of mass and inertia in that frame, Pinocchio's armature and gravity. Nothing else: no
geometry, contacts, limits, damping or friction loss, so that MuJoCo's forward dynamics are those
of Pinocchio's ABA on the same model.

MuJoCo accepts only physical inertias (principal moments above mjMINVAL and A + B >= C), Pinocchio
any symmetric one: a thin rod with no axial inertia, or a rod whose moment about the plane normal
was raised by :meth:`~passive_arm.model.Arm.perturbed`, is refused. Every joint of an arm turns
about, or slides across, the plane normal n, so a link's angular velocity stays along n and its
rotational inertia I about the centre of mass enters the joint torques through n^T I n alone. Such
a link is written with the isotropic inertia (n^T I n) times the identity: same planar dynamics.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from passive_arm.exceptions import InvalidPlantError
from passive_arm.model import Arm

_REVOLUTE = frozenset(
    {
        "JointModelRX",
        "JointModelRY",
        "JointModelRZ",
        "JointModelRevoluteUnaligned",
        "JointModelRUBX",
        "JointModelRUBY",
        "JointModelRUBZ",
        "JointModelRevoluteUnboundedUnaligned",
    }
)
_PRISMATIC = frozenset(
    {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
)
_MIN_VALUE = 1e-15
"""MuJoCo's mjMINVAL: the least mass [kg] and principal inertia [kg m^2] of a moving body."""


def mjcf(arm: Arm) -> str:
    """MJCF text of ``arm``'s serial chain: Pinocchio's joint placements, axes, masses, inertias,
    armature and gravity, no contacts or limits (a hinge's qpos is Pinocchio's joint angle).

    Raises :class:`~passive_arm.exceptions.InvalidPlantError` if the model is not three revolute,
    continuous or prismatic joints in one chain, or if a link is too light for MuJoCo.
    """
    model = arm.model
    _check_chain(arm)
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))

    root = ET.Element("mujoco", model=arm.name)
    option = ET.SubElement(root, "option", gravity=_vector(model.gravity.linear))
    ET.SubElement(option, "flag", contact="disable", limit="disable")
    parent = ET.SubElement(root, "worldbody")
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        hinge = joint.shortname() in _REVOLUTE
        motion = np.asarray(pin.getJointJacobian(model, data, joint_id, pin.LOCAL))[:, joint.idx_v]
        placement = model.jointPlacements[joint_id]
        quaternion = pin.Quaternion(placement.rotation).normalized()
        body = ET.SubElement(
            parent,
            "body",
            name=_link_name(model, joint_id),
            pos=_vector(placement.translation),
            quat=_vector([quaternion.w, quaternion.x, quaternion.y, quaternion.z]),
        )
        ET.SubElement(
            body,
            "joint",
            name=model.names[joint_id],
            type="hinge" if hinge else "slide",
            axis=_vector(motion[3:] if hinge else motion[:3]),
            armature=repr(float(model.armature[joint.idx_v])),
        )
        normal = data.oMi[joint_id].rotation.T @ arm.plane.rotation[:, 2]
        _add_inertial(body, arm, joint_id, normal)
        parent = body
    return ET.tostring(root, encoding="unicode")


def _check_chain(arm: Arm) -> None:
    """The model must be exactly the arm's three 1-dof joints, each the child of the one before."""
    model = arm.model
    joints = [model.names[j] for j in range(1, model.njoints)]
    if len(joints) != 3:
        raise InvalidPlantError(
            f"the model of '{arm.name}' has {len(joints)} joints ({', '.join(joints) or 'none'}); "
            "MuJoCo's plant needs exactly the arm's three joints in one chain (lock the others "
            "with load_arm(..., lock=...))"
        )
    for joint_id, name in enumerate(joints, start=1):
        kind = model.joints[joint_id].shortname()
        if kind not in _REVOLUTE | _PRISMATIC:
            raise InvalidPlantError(
                f"joint '{name}' of '{arm.name}' is a {kind}; MuJoCo's plant supports revolute, "
                "continuous and prismatic joints (one degree of freedom each)"
            )
        parent = int(model.parents[joint_id])
        if parent != joint_id - 1:
            raise InvalidPlantError(
                f"joint '{name}' of '{arm.name}' hangs from '{model.names[parent]}', not from "
                f"'{model.names[joint_id - 1]}'; MuJoCo's plant needs the three joints in one chain"
            )
    if tuple(joints) != arm.joint_names:
        raise InvalidPlantError(
            f"the model of '{arm.name}' orders its joints {', '.join(joints)}, the arm "
            f"{', '.join(arm.joint_names)}; they must be the same chain"
        )


def _add_inertial(body: ET.Element, arm: Arm, joint_id: int, normal: NDArray[np.float64]) -> None:
    """The link's mass, centre of mass and inertia in its joint frame, where the plane normal is
    ``normal``: Pinocchio's inertia if MuJoCo accepts it, else its planar equivalent."""
    inertia = arm.model.inertias[joint_id]
    rotational = np.asarray(inertia.inertia)
    moment = float(normal @ rotational @ normal)
    if inertia.mass < _MIN_VALUE or moment < _MIN_VALUE:
        raise InvalidPlantError(
            f"the link moved by '{arm.model.names[joint_id]}' of '{arm.name}' has mass "
            f"{inertia.mass:.3g} kg and inertia {moment:.3g} kg m^2 about the plane normal; "
            f"MuJoCo needs every moving link's mass and inertia above {_MIN_VALUE:g}: give the "
            "link a mass and inertia in the URDF, or use the Pinocchio plant"
        )
    attributes = {"pos": _vector(inertia.lever), "mass": repr(float(inertia.mass))}
    if _accepted(rotational):
        attributes["fullinertia"] = _vector(rotational[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]])
    else:
        body.append(ET.Comment(" planar equivalent of an inertia that MuJoCo refuses "))
        attributes["diaginertia"] = _vector([moment] * 3)
    ET.SubElement(body, "inertial", attributes)


def _accepted(rotational: NDArray[np.float64]) -> bool:
    """Whether MuJoCo takes this inertia as it is: principal moments above mjMINVAL that satisfy
    the triangle inequality A + B >= C (with a margin, as MuJoCo checks its own eigenvalues)."""
    smallest, middle, largest = np.linalg.eigvalsh(rotational)
    return bool(smallest > _MIN_VALUE and smallest + middle >= largest * (1.0 + 1e-9))


def _link_name(model: pin.Model, joint_id: int) -> str:
    """The URDF link that ``joint_id`` moves (its body frame), or the joint's name if none."""
    for frame in model.frames:
        if frame.parentJoint == joint_id and frame.type == pin.FrameType.BODY:
            return str(frame.name)
    return str(model.names[joint_id])


def _vector(values: NDArray[np.float64] | list[float]) -> str:
    return " ".join(repr(float(x)) for x in np.asarray(values).ravel())
