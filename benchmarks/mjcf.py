"""An MJCF model equivalent to an arm's Pinocchio model, for MuJoCo's inverse dynamics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from passive_arm.model import Arm


def mjcf(arm: Arm) -> str:
    """MJCF text of the arm's serial chain: same joint frames, axes, masses and inertias."""
    model = arm.model
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    bodies = []
    for j in range(1, model.njoints):
        placement = model.jointPlacements[j]
        quaternion = pin.Quaternion(placement.rotation)
        local = np.asarray(pin.getJointJacobian(model, data, j, pin.LOCAL))[
            :, model.joints[j].idx_v
        ]
        kind = "hinge" if np.linalg.norm(local[3:]) > 1e-9 else "slide"
        axis = local[3:] if kind == "hinge" else local[:3]
        inertia = model.inertias[j]
        rotational = inertia.inertia
        bodies.append(
            f'<body name="{model.names[j]}" pos="{_v(placement.translation)}" '
            f'quat="{quaternion.w} {quaternion.x} {quaternion.y} {quaternion.z}">'
            f'<joint name="{model.names[j]}" type="{kind}" axis="{_v(axis)}"/>'
            f'<inertial pos="{_v(inertia.lever)}" mass="{inertia.mass}" '
            f'fullinertia="{_v(rotational[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]])}"/>'
        )
    gravity = _v(model.gravity.linear)
    return (
        f'<mujoco model="{arm.name}"><option gravity="{gravity}" timestep="0.001"/>'
        "<worldbody>" + "".join(bodies) + "</body>" * len(bodies) + "</worldbody></mujoco>"
    )


def _v(vector: np.ndarray) -> str:
    return " ".join(repr(float(x)) for x in vector)
