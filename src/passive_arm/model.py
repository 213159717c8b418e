"""A planar three-joint arm with a passive rotational last joint, loaded into Pinocchio.

Data flow: URDF -> :func:`load_arm` -> :class:`Arm`, which holds the Pinocchio model, names the
actuated pair and the passive joint, finds the plane of motion and reads the passive link's
parameters (m3, d3, I3 and K of Section 2) from the inertia Pinocchio holds.

Joint coordinates ``q`` used throughout passive-arm have one entry per degree of freedom, in chain
order (q1, q2 actuated, q3 passive): an angle [rad] for a revolute joint, a displacement [m] for a
prismatic one. :meth:`Arm.configuration` turns them into Pinocchio's configuration vector, which
stores a continuous joint as (cos, sin).
"""

from __future__ import annotations

import dataclasses
import math
import operator
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm.exceptions import (
    ArmStructureError,
    NonFiniteInputError,
    UnknownJointError,
    URDFParseError,
)
from passive_arm.robots import BUNDLED_ROBOTS, bundled_urdf
from passive_arm.urdf import Description, MeshFile, read_description

JointType = Literal["R", "P"]

_AXIS_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Plane:
    """Frame of the plane of motion, in world coordinates.

    ``rotation`` has columns (e_x, e_y, n): n is the passive joint's axis, and angles are counted
    positive about it. Plane coordinates of a world point p: ``(p - origin) @ rotation[:, :2]``.
    """

    origin: NDArray[np.float64]
    rotation: NDArray[np.float64]

    def to_plane(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Plane coordinates (..., 2) [m] of world points (..., 3) [m]."""
        return np.asarray((points - self.origin) @ self.rotation[:, :2])

    def vector_to_plane(self, vectors: NDArray[np.float64]) -> NDArray[np.float64]:
        """In-plane components (..., 2) of world vectors (..., 3)."""
        return np.asarray(vectors @ self.rotation[:, :2])

    @cached_property
    def frame(self) -> pin.SE3:
        """The plane's frame as a placement in the world: ``frame.actInv`` maps world to plane."""
        return pin.SE3(self.rotation, self.origin)

    @cached_property
    def axes(self) -> pin.SE3:
        """The plane's axes alone (no origin shift): ``axes.actInv`` re-expresses a world-aligned
        spatial acceleration in plane components, in one Pinocchio call (the controller's hot
        path; ``vector_to_plane`` on its linear part costs twice as much)."""
        return pin.SE3(self.rotation, np.zeros(3))

    @cached_property
    def motion_to_plane(self) -> NDArray[np.float64]:
        """(6, 6) diag(R^T, R^T): world-aligned spatial motions or Jacobians to plane axes."""
        out = np.zeros((6, 6))
        out[:3, :3] = out[3:, 3:] = self.rotation.T
        return out


@dataclass(frozen=True)
class Twist2:
    """A planar joint twist at the zero configuration: velocity field u(p) = v + omega * J p.

    For a revolute joint omega = +-1 (its axis along +-n); for a prismatic one omega = 0 and v is
    the unit direction of motion. J is the rotation by +90 deg.
    """

    v: NDArray[np.float64]
    omega: float


@dataclass(frozen=True)
class Arm:
    """A planar arm: actuated pair, passive rotational third joint, and their Pinocchio model.

    Attributes tie to Section 2 of the paper: ``m3`` [kg], ``d3`` [m] (distance of the passive
    link's centre of mass from its joint), ``I3`` [kg m^2] (its barycentric inertia about the joint
    axis) and ``K = (I3 + m3 d3^2) / (m3 d3)`` [m], the distance of the centre of percussion from
    the passive joint.
    """

    name: str
    urdf_path: Path
    model: pin.Model = field(repr=False, compare=False)
    joint_names: tuple[str, str, str]
    joint_types: tuple[JointType, JointType, JointType]
    plane: Plane = field(repr=False)
    twists: tuple[Twist2, Twist2, Twist2] = field(repr=False)
    base_position_zero: NDArray[np.float64] = field(repr=False)
    theta_zero: float
    m3: float
    d3: float
    I3: float
    K: float
    gravity: NDArray[np.float64] = field(repr=False)
    lower_limits: NDArray[np.float64] = field(repr=False)
    upper_limits: NDArray[np.float64] = field(repr=False)
    effort_limits: NDArray[np.float64] = field(repr=False)
    missing_meshes: tuple[MeshFile, ...] = field(repr=False)
    locked: tuple[tuple[int, ...], NDArray[np.float64]] | None = field(repr=False)
    """Joints of the URDF's full model locked to make this one, and their configuration."""
    _data: pin.Data = field(repr=False, compare=False)
    _pools: dict[int, pin.ModelPool] = field(default_factory=dict, repr=False, compare=False)

    def perturbed(self, mass_scale: float = 1.0, K_scale: float = 1.0) -> Arm:
        """This arm with every mass and inertia times ``mass_scale`` and K times ``K_scale``."""
        if mass_scale == 1.0 and K_scale == 1.0:
            return self
        from passive_arm.robustness import perturbed_arm

        return perturbed_arm(self, mass_scale, K_scale)

    def model_pool(self, threads: int) -> pin.ModelPool:
        """Pinocchio's pool of model copies for batched calls with ``threads`` threads (cached)."""
        if threads not in self._pools:
            self._pools[threads] = pin.ModelPool(self.model, threads)
        return self._pools[threads]

    @property
    def actuated_joints(self) -> tuple[str, str]:
        """Names of the two actuated joints, in chain order."""
        return self.joint_names[0], self.joint_names[1]

    @property
    def passive_joint(self) -> str:
        """Name of the passive (unactuated, unbraked) rotational joint."""
        return self.joint_names[2]

    @property
    def kind(self) -> str:
        """The arm's joint sequence as the paper names it: 'RRR', 'RPR', 'PRR' or 'PPR'."""
        return "".join(self.joint_types)

    @cached_property
    def passive_joint_id(self) -> int:
        """Pinocchio joint index of the passive joint."""
        return int(self.model.getJointId(self.passive_joint))

    @cached_property
    def _configuration_index(self) -> tuple[int, ...]:
        """Where Pinocchio's configuration entries sit in (q1, cos q1, sin q1, q2, ..., sin q3):
        a continuous joint is stored as (cos, sin), any other as its coordinate."""
        index: list[int] = []
        for k, joint_id in enumerate(self._joint_ids()):
            index += [3 * k + 1, 3 * k + 2] if self.model.joints[joint_id].nq == 2 else [3 * k]
        return tuple(index)

    @cached_property
    def _pick_configuration(self) -> Callable[[tuple[float, ...]], tuple[float, ...]]:
        return operator.itemgetter(*self._configuration_index)

    def configuration(self, q: ArrayLike) -> NDArray[np.float64]:
        """Pinocchio configuration vectors (..., nq) of joint coordinates (..., 3)."""
        if isinstance(q, np.ndarray) and q.shape == (3,):
            return self.configuration_of(*q.tolist())
        if isinstance(q, list) and len(q) == 3:
            return self.configuration_of(*q)
        q = np.asarray(q, dtype=float)
        index = self._configuration_index
        out = np.empty((*q.shape[:-1], len(index)))
        functions = (lambda x: x, np.cos, np.sin)
        for column, entry in enumerate(index):
            out[..., column] = functions[entry % 3](q[..., entry // 3])
        return out

    def configuration_of(self, q1: float, q2: float, q3: float) -> NDArray[np.float64]:
        """Pinocchio configuration vector (nq,) of one state given as floats: the fast path that
        the controller and every integrator stage take."""
        cos, sin = math.cos, math.sin
        trig = (q1, cos(q1), sin(q1), q2, cos(q2), sin(q2), q3, cos(q3), sin(q3))
        return np.array(self._pick_configuration(trig), dtype=float)

    def joint_coordinates(self, configuration: ArrayLike) -> NDArray[np.float64]:
        """Joint coordinates (..., 3) of Pinocchio configuration vectors (..., nq)."""
        config = np.asarray(configuration, dtype=float)
        columns = []
        for joint_id in self._joint_ids():
            joint = self.model.joints[joint_id]
            if joint.nq == 2:
                columns.append(np.arctan2(config[..., joint.idx_q + 1], config[..., joint.idx_q]))
            else:
                columns.append(config[..., joint.idx_q])
        return np.stack(columns, axis=-1)

    def link_pose(self, q: ArrayLike) -> tuple[NDArray[np.float64], float]:
        """Link-3 base position (x, y) [m] in the plane and angle theta [rad] by frame kinematics.

        theta is the angle of the line from the passive joint to the passive link's centre of mass,
        in (-pi, pi].
        """
        pin.forwardKinematics(self.model, self._data, self.configuration(q))
        return self.pose_in(self._data)

    def link_velocity(self, q: ArrayLike, qd: ArrayLike) -> tuple[NDArray[np.float64], float]:
        """Link-3 base velocity (xd, yd) [m/s] and angular rate thetad [rad/s], by Pinocchio."""
        pin.forwardKinematics(self.model, self._data, self.configuration(q), np.asarray(qd, float))
        return self.velocity_in(self._data)

    def pose_in(self, data: pin.Data) -> tuple[NDArray[np.float64], float]:
        """Link-3 base position and theta from ``data`` after Pinocchio's forward kinematics."""
        placement = data.oMi[self.passive_joint_id]
        base = self.plane.to_plane(placement.translation)
        com = self.plane.vector_to_plane(placement.rotation @ self.com_lever)
        return base, float(np.arctan2(com[1], com[0]))

    @cached_property
    def com_lever(self) -> NDArray[np.float64]:
        """The passive link's centre of mass in its joint frame (3,) [m]; theta points at it."""
        return np.array(self.model.inertias[self.passive_joint_id].lever)

    def velocity_in(self, data: pin.Data) -> tuple[NDArray[np.float64], float]:
        """Link-3 base velocity and thetad from ``data`` after forward kinematics with qd."""
        twist = pin.getVelocity(self.model, data, self.passive_joint_id, pin.LOCAL_WORLD_ALIGNED)
        normal = self.plane.rotation[:, 2]
        return self.plane.vector_to_plane(twist.linear), float(normal @ twist.angular)

    def mass_matrix(self, q: ArrayLike) -> NDArray[np.float64]:
        """Joint-space inertia matrix M(q) (3, 3) [kg, kg m, kg m^2] by Pinocchio's CRBA."""
        M = pin.crba(self.model, self._data, self.configuration(q))
        return np.asarray(np.triu(M) + np.triu(M, 1).T)

    def nonlinear_effects(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """Coriolis, centrifugal and gravity terms h(q, qd) (3,) [N, N m] by Pinocchio."""
        return np.asarray(
            pin.nonLinearEffects(
                self.model, self._data, self.configuration(q), np.asarray(qd, dtype=float)
            )
        ).copy()

    def _joint_ids(self) -> list[int]:
        return [int(self.model.getJointId(name)) for name in self.joint_names]


def load_arm(
    robot: str | Path,
    actuated: Sequence[str] | None = None,
    passive: str | None = None,
    lock: Mapping[str, float] | None = None,
    gravity: bool = True,
) -> Arm:
    """Load a bundled arm by name (one of ``BUNDLED_ROBOTS``) or any URDF file by path.

    ``passive`` names the passive rotational joint (default: the joint whose URDF effort limit is
    zero); ``actuated`` the two joints that drive it (default: the two movable joints before it in
    the chain); every other movable joint is locked at ``lock[name]`` [rad or m] (default: 0),
    with Pinocchio's reduced models. ``gravity=False`` models a horizontally mounted arm.
    The three joints must act in one plane, which :class:`Arm` finds from the model.
    """
    if isinstance(robot, str) and robot in BUNDLED_ROBOTS:
        name, path = robot, bundled_urdf(robot)
    else:
        path = Path(robot)
        if isinstance(robot, str) and path.suffix == "" and not path.exists():
            bundled_urdf(robot)  # raises UnknownRobotError listing the names
        name = path.stem
    description = read_description(path)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (ValueError, RuntimeError) as error:
        raise URDFParseError(path, str(error)) from None
    joints, locked, reference = _select_joints(model, description, actuated, passive, lock)
    if locked:
        model = pin.buildReducedModel(model, locked, reference)
    if not gravity:
        model.gravity = pin.Motion.Zero()
    efforts = tuple(description.joint(n).effort for n in joints)
    arm = _build_arm(name, path, model, joints, efforts, description.missing_meshes)
    return dataclasses.replace(arm, locked=(tuple(locked), reference) if locked else None)


_REVOLUTE = ("revolute", "continuous")
_ONE_DOF = ("revolute", "continuous", "prismatic")


def _select_joints(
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
    actuated = list(actuated)
    if len(actuated) != 2 or actuated[0] == actuated[1]:
        raise ArmStructureError(f"give two different actuated joints, got {actuated}")
    for name in actuated:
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
    actuated.sort(key=lambda n: int(model.getJointId(n)))
    chosen = (actuated[0], actuated[1], passive)
    lockable = [n for n in movable if n not in chosen]
    values = dict(lock or {})
    for name in values:
        if name not in lockable:
            raise UnknownJointError(name, "locked", tuple(lockable))
    reference = np.asarray(pin.neutral(model), dtype=float).copy()
    for name, value in values.items():
        joint = model.joints[model.getJointId(name)]
        if not np.isfinite(value):
            raise NonFiniteInputError(f"lock value of '{name}'", value)
        if joint.nq == 2:
            reference[joint.idx_q : joint.idx_q + 2] = [np.cos(value), np.sin(value)]
        else:
            reference[joint.idx_q] = value
    locked = [int(model.getJointId(n)) for n in lockable]
    return chosen, locked, reference


def _build_arm(
    name: str,
    path: Path,
    model: pin.Model,
    joint_names: tuple[str, str, str],
    efforts: tuple[float | None, ...],
    missing_meshes: tuple[MeshFile, ...] = (),
) -> Arm:
    movable = [int(model.getJointId(n)) for n in joint_names]
    names = list(joint_names)
    if [model.parents[j] for j in movable[1:]] != movable[:2] or any(
        model.joints[j].nv == 0 for j in range(1, model.njoints) if j not in movable
    ):
        raise ArmStructureError(f"the joints {names} of '{path}' are not one serial chain")
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    pin.updateFramePlacements(model, data)
    passive_id = movable[2]
    spatial = np.asarray(pin.getJointJacobian(model, data, passive_id, pin.WORLD))
    local = np.asarray(pin.getJointJacobian(model, data, passive_id, pin.LOCAL))
    if np.linalg.norm(local[:3, 2]) > _AXIS_TOLERANCE:
        raise ArmStructureError(
            f"the passive joint '{names[2]}' is prismatic; it must be revolute or continuous"
        )
    normal = spatial[3:, 2] / np.linalg.norm(spatial[3:, 2])
    placement = data.oMi[passive_id].copy()
    plane = _plane_frame(normal, placement.translation, np.asarray(model.gravity.linear))
    normal = plane.rotation[:, 2]

    types: list[JointType] = []
    twists = []
    for k in range(3):
        v, w = spatial[:3, k], spatial[3:, k]
        if np.linalg.norm(w) > _AXIS_TOLERANCE:
            if np.linalg.norm(np.cross(w, normal)) > 1e-6:
                raise ArmStructureError(
                    f"the axis of revolute joint '{names[k]}' is not parallel to the passive "
                    f"joint's axis {np.round(normal, 6).tolist()}; the joints must act in one plane"
                )
            types.append("R")
            omega = float(normal @ w)
            twists.append(
                Twist2(plane.vector_to_plane(v + np.cross(w, plane.origin)), round(omega))
            )
        else:
            if abs(normal @ v) > 1e-6:
                raise ArmStructureError(
                    f"the axis of prismatic joint '{names[k]}' is not perpendicular to the passive "
                    f"joint's axis {np.round(normal, 6).tolist()}; the joints must act in one plane"
                )
            types.append("P")
            twists.append(Twist2(plane.vector_to_plane(v), 0.0))

    inertia = model.inertias[passive_id]
    m3 = float(inertia.mass)
    axis_local = local[3:, 2] / np.linalg.norm(local[3:, 2])
    lever = np.asarray(inertia.lever)
    lever_perp = lever - (lever @ axis_local) * axis_local
    d3 = float(np.linalg.norm(lever_perp))
    if m3 <= 0.0:
        raise ArmStructureError(
            f"the passive link of '{names[2]}' has mass {m3} kg; it must be > 0"
        )
    _check_actuation(name, model, passive_id, plane)
    M = pin.crba(model, data, pin.neutral(model))
    if np.linalg.eigvalsh(np.triu(M) + np.triu(M, 1).T).min() <= 1e-12:
        raise ArmStructureError(
            f"the joint-space inertia matrix of '{path}' is singular: a link moved by "
            f"{', '.join(names)} has no mass or inertia; give its <inertial> a mass"
        )
    if d3 < 1e-9:
        raise ArmStructureError(
            f"the passive link's centre of mass lies on the axis of '{names[2]}' "
            f"(d3 = {d3:.3g} m); K = (I3 + m3 d3^2)/(m3 d3) is then undefined: the link's centre "
            "of mass must be off its joint axis"
        )
    I3 = float(axis_local @ np.asarray(inertia.inertia) @ axis_local)
    K = (I3 + m3 * d3**2) / (m3 * d3)
    com_dir = plane.vector_to_plane(placement.rotation @ lever_perp)

    lower = np.array([_limit(model, j, model.lowerPositionLimit, -np.inf) for j in movable])
    upper = np.array([_limit(model, j, model.upperPositionLimit, np.inf) for j in movable])
    return Arm(
        name=name,
        urdf_path=path,
        model=model,
        joint_names=(names[0], names[1], names[2]),
        joint_types=(types[0], types[1], types[2]),
        plane=plane,
        twists=(twists[0], twists[1], twists[2]),
        base_position_zero=plane.to_plane(placement.translation),
        theta_zero=float(np.arctan2(com_dir[1], com_dir[0])),
        m3=m3,
        d3=d3,
        I3=I3,
        K=K,
        gravity=plane.vector_to_plane(np.asarray(model.gravity.linear)),
        lower_limits=lower,
        upper_limits=upper,
        effort_limits=np.array([e if e is not None else np.inf for e in efforts[:2]] + [0.0]),
        missing_meshes=missing_meshes,
        locked=None,
        _data=data,
    )


def _check_actuation(name: str, model: pin.Model, passive_id: int, plane: Plane) -> None:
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


def _limit(model: pin.Model, joint_id: int, limits: NDArray[np.float64], unbounded: float) -> float:
    joint = model.joints[joint_id]
    if joint.nq != 1:
        return unbounded
    return float(limits[joint.idx_q])


def _plane_frame(
    axis: NDArray[np.float64], point: NDArray[np.float64], gravity: NDArray[np.float64]
) -> Plane:
    """Plane through ``point`` normal to the passive joint's ``axis``.

    With gravity in the plane, e_y points up (against gravity) and e_x along the world x axis as
    far as it can, the normal n = e_x x e_y being +-axis; otherwise n = axis and e_x is the world
    x axis (or y) projected on the plane.
    """
    in_plane = gravity - (gravity @ axis) * axis
    if np.linalg.norm(in_plane) > 1e-9:
        e_y = -in_plane / np.linalg.norm(in_plane)
        for candidate in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
            e_x = candidate - (candidate @ axis) * axis - (candidate @ e_y) * e_y
            if np.linalg.norm(e_x) > 0.1:
                break
        e_x /= np.linalg.norm(e_x)
        normal = np.cross(e_x, e_y)
    else:
        normal = axis
        for candidate in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
            e_x = candidate - (candidate @ normal) * normal
            if np.linalg.norm(e_x) > 0.1:
                break
        e_x /= np.linalg.norm(e_x)
        e_y = np.cross(normal, e_x)
    origin = (normal @ point) * normal
    return Plane(origin=origin, rotation=np.column_stack([e_x, e_y, normal]))
