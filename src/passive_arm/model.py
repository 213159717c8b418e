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
import threading
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm._structure import (
    JointType,
    check_actuation,
    check_mass_matrix,
    joint_limit,
    joint_unit,
    passive_inertia,
    select_joints,
    twists,
    zero_configuration,
)
from passive_arm.exceptions import (
    ArmStructureError,
    InvalidTypeError,
    LockBreaksPlaneError,
    NotPlanarError,
    UnknownRobotError,
    URDFDynamicsWarning,
    URDFParseError,
    URDFSourceError,
)
from passive_arm.plane import Plane, Twist2, plane_frame
from passive_arm.presets import PRESETS, ROBOT_NAMES
from passive_arm.robots import BUNDLED_ROBOTS, bundled_urdf
from passive_arm.urdf import Description, MeshFile, read_description

__all__ = ["Arm", "ArmParameters", "JointFriction", "JointType", "Plane", "Twist2", "load_arm"]


class JointFriction(NamedTuple):
    """The URDF's ``<dynamics>`` of the arm's three joints (q1, q2, q3): viscous ``damping``
    [N m s/rad or N s/m] and dry ``friction`` [N m or N], 0 where the file declares none. The
    plan assumes neither; the plants apply both (docs/derivations.md, D12)."""

    damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    friction: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def any(self) -> bool:
        """Whether any joint declares damping or friction."""
        return any(self.damping) or any(self.friction)


NO_FRICTION = JointFriction()


class ArmParameters(NamedTuple):
    """The dynamic parameters of an arm's three moving bodies (q1, q2, q3): each body's
    ``inertias`` as a Pinocchio inertia in its joint frame (mass, centre of mass, rotational
    inertia about it), and the joints' ``joint_friction``."""

    inertias: tuple[pin.Inertia, pin.Inertia, pin.Inertia]
    joint_friction: JointFriction = NO_FRICTION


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
    joint_friction: JointFriction = field(repr=False)
    _pools: threading.local = field(
        default_factory=threading.local, init=False, repr=False, compare=False
    )

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without the per-thread pools (a sweep sends arms to other processes)."""
        state = dict(self.__dict__)
        state.pop("_pools", None)
        state.pop("passive_joint_id", None)  # cached properties are made anew
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        object.__setattr__(self, "_pools", threading.local())

    def model_pool(self, threads: int) -> pin.ModelPool:
        """Pinocchio's pool of model copies for batched calls with ``threads`` threads.

        A call writes into the pool's Data, so each calling thread gets its own pool, kept for
        its next calls (creating one costs about as much as RNEA on 40 samples).
        """
        pools: dict[int, pin.ModelPool] | None = getattr(self._pools, "by_threads", None)
        if pools is None:
            pools = self._pools.by_threads = {}
        if threads not in pools:
            pools[threads] = pin.ModelPool(self.model, threads)
        return pools[threads]

    @property
    def parameters(self) -> ArmParameters:
        """The three moving bodies' inertias (in their joint frames, as Pinocchio holds them)
        and the joints' friction: what :meth:`with_parameters` replaces."""
        a, b, c = (pin.Inertia(self.model.inertias[j]) for j in range(1, 4))
        return ArmParameters((a, b, c), self.joint_friction)

    def with_parameters(self, parameters: ArmParameters, name: str | None = None) -> Arm:
        """A copy with the bodies' inertias and the joints' friction of ``parameters`` (for
        instance identified ones, ``passive_arm.identify(arm, run).parameters``), everything else
        kept; checked like a loaded arm (:class:`ArmStructureError` if not physical)."""
        if not isinstance(parameters, ArmParameters):
            raise InvalidTypeError(
                "parameters", parameters, "an ArmParameters", "take arm.parameters and change it"
            )
        model = pin.Model(self.model)
        for joint_id, inertia in zip(range(1, 4), parameters.inertias, strict=True):
            model.inertias[joint_id] = pin.Inertia(inertia)
        efforts = tuple(float(e) for e in self.effort_limits)
        return _build_arm(
            name or self.name, self.urdf_path, model, self.joint_names, efforts,
            self.missing_meshes, self.locked, parameters.joint_friction,
        )  # fmt: skip

    @property
    def passive_joint(self) -> str:
        """Name of the passive (unactuated, unbraked) rotational joint."""
        return self.joint_names[2]

    @property
    def kind(self) -> str:
        """The arm's joint sequence as the paper names it: 'RRR', 'RPR', 'PRR' or 'PPR'."""
        return "".join(self.joint_types)

    @property
    def velocity_limits(self) -> NDArray[np.float64]:
        """The URDF's ``velocity`` limit (3,) [rad/s or m/s] of each joint (q1, q2, q3), as
        Pinocchio stores it (``model.velocityLimit``, read at each joint's velocity index)."""
        limits = self.model.velocityLimit
        return np.array([float(limits[self.model.joints[j].idx_v]) for j in self._joint_ids()])

    @cached_property
    def passive_joint_id(self) -> int:
        """Pinocchio joint index of the passive joint."""
        return int(self.model.getJointId(self.passive_joint))

    @cached_property
    def passive_local_jacobian(self) -> NDArray[np.float64]:
        """The passive joint's Jacobian (6, 3) in its own frame at the zero configuration (its
        column 2 holds the joint axis): kinematics only, the same on every model of the arm's
        joints whatever their inertias."""
        model = self.model
        data = model.createData()
        return zero_configuration(model, data, self.passive_joint_id, self.joint_names[2])[1]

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
        data = self.model.createData()
        pin.forwardKinematics(self.model, data, self.configuration(q))
        return self.pose_in(data)

    def link_velocity(self, q: ArrayLike, qd: ArrayLike) -> tuple[NDArray[np.float64], float]:
        """Link-3 base velocity (xd, yd) [m/s] and angular rate thetad [rad/s], by Pinocchio."""
        data = self.model.createData()
        pin.forwardKinematics(self.model, data, self.configuration(q), np.asarray(qd, float))
        return self.velocity_in(data)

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
        M = pin.crba(self.model, self.model.createData(), self.configuration(q))
        return np.asarray(np.triu(M) + np.triu(M, 1).T)

    def nonlinear_effects(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """Coriolis, centrifugal and gravity terms h(q, qd) (3,) [N, N m] by Pinocchio."""
        return np.asarray(
            pin.nonLinearEffects(
                self.model,
                self.model.createData(),
                self.configuration(q),
                np.asarray(qd, dtype=float),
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
    """Load a bundled arm or a preset by name (one of ``ROBOT_NAMES``) or any URDF by path.

    ``passive`` names the passive rotational joint (default: the joint whose URDF effort limit is
    zero); ``actuated`` the two joints that drive it (default: the two movable joints before it in
    the chain); every other movable joint is locked at ``lock[name]`` [rad or m] (default: 0),
    with Pinocchio's reduced models. ``gravity=False`` models a horizontally mounted arm.
    The three joints must act in one plane, which :class:`Arm` finds from the model. A preset
    (:data:`~passive_arm.presets.PRESETS`) gives the joints unless they are given here.
    """
    if not isinstance(robot, (str, Path)) or (isinstance(robot, str) and "<" in robot):
        raise URDFSourceError(robot)
    if isinstance(robot, str) and robot in BUNDLED_ROBOTS:
        name, path = robot, bundled_urdf(robot)
    elif isinstance(robot, str) and robot in PRESETS:
        preset = PRESETS[robot]
        name, path = robot, preset.urdf_path()
        actuated = preset.actuated if actuated is None else actuated
        passive = preset.passive if passive is None else passive
    else:
        path = Path(robot)
        if isinstance(robot, str) and path.suffix == "" and not path.exists():
            raise UnknownRobotError(robot, ROBOT_NAMES)
        name = path.stem
    description = read_description(path)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (ValueError, RuntimeError) as error:
        raise URDFParseError(path, str(error)) from None
    joints, locked, reference = select_joints(model, description, actuated, passive, lock)
    _warn_dynamics(description, joints)
    j1, j2, j3 = (description.joint(n) for n in joints)
    friction = JointFriction(
        (j1.damping, j2.damping, j3.damping), (j1.friction, j2.friction, j3.friction)
    )

    def build(config: NDArray[np.float64]) -> Arm:
        """The arm with the locked joints at ``config`` (the full model's configuration)."""
        reduced = pin.buildReducedModel(model, locked, config) if locked else model
        if not gravity:
            reduced.gravity = pin.Motion.Zero()
        return _build_arm(
            name, path, reduced, joints, (j1.effort, j2.effort, j3.effort),
            description.missing_meshes, (tuple(locked), config) if locked else None, friction,
        )  # fmt: skip

    def relocked(values: Mapping[str, float]) -> Arm:
        """The arm with the locks ``values`` instead of the ones given."""
        return build(select_joints(model, description, joints[:2], joints[2], values)[2])

    try:
        return build(reference)
    except NotPlanarError as error:
        raise _blame_locks(model, dict(lock or {}), error, relocked) from None


def _blame_locks(
    model: pin.Model,
    lock: dict[str, float],
    error: NotPlanarError,
    build: Callable[[Mapping[str, float]], Arm],
) -> NotPlanarError:
    """The error to report when the joints are not in one plane: a :class:`LockBreaksPlaneError`
    naming the locks whose values cause it (the arm is planar with them at 0), else ``error``."""
    moved = {name: value for name, value in lock.items() if value != 0.0}
    candidates = [{name: moved[name]} for name in moved]
    if len(moved) > 1:
        candidates.append(moved)  # no single lock to blame: perhaps all of them together
    for culprits in candidates:
        try:
            build({name: v for name, v in lock.items() if name not in culprits})
        except NotPlanarError:
            continue
        units = {name: joint_unit(model, name) for name in culprits}
        return LockBreaksPlaneError(culprits, units, error)
    return error


def _warn_dynamics(description: Description, joints: tuple[str, str, str]) -> None:
    """A warning for each of the arm's joints whose URDF declares damping or friction."""
    for k, name in enumerate(joints):
        joint = description.joint(name)
        if joint.damping or joint.friction:
            role = "the passive joint" if k == 2 else "actuated joint"
            warnings.warn(
                URDFDynamicsWarning(
                    f"{role} '{name}' of '{description.path}' declares damping "
                    f"{joint.damping:g} and friction {joint.friction:g}: the plan assumes none "
                    "(its passive torque is zero only without them); the plants apply them "
                    "(urdf_friction=False, --plant-urdf-friction off, leaves them out)"
                ),
                stacklevel=3,
            )


def rebuilt(arm: Arm, model: pin.Model) -> Arm:
    """``arm`` on another Pinocchio model of the same joints, whose inertias or armature differ
    (:func:`passive_arm.plants.errors.perturbed`); its URDF, limits, locks and friction kept.

    Only the inertial parameters are read again (m3, d3, I3 and K, as :func:`_build_arm` reads
    them, and the mass matrix checked): the joints, plane and twists are the arm's. A third of a
    millisecond where building the arm anew took 4 to 7 (measured): the robust controller
    adopts its K estimate this way inside the control loop."""
    names = list(arm.joint_names)
    m3, d3, I3, _ = passive_inertia(model, arm.passive_joint_id, arm.passive_local_jacobian)
    check_mass_matrix(model, model.createData(), arm.urdf_path, names)
    name = arm.name if arm.name.endswith("-perturbed") else f"{arm.name}-perturbed"
    return dataclasses.replace(
        arm, name=name, model=model, m3=m3, d3=d3, I3=I3, K=(I3 + m3 * d3**2) / (m3 * d3)
    )


def _build_arm(
    name: str,
    path: Path,
    model: pin.Model,
    joint_names: tuple[str, str, str],
    efforts: tuple[float | None, ...],
    missing_meshes: tuple[MeshFile, ...] = (),
    locked: tuple[tuple[int, ...], NDArray[np.float64]] | None = None,
    friction: JointFriction = NO_FRICTION,
) -> Arm:
    """The :class:`Arm` of a model whose movable joints are ``joint_names`` (actuated, actuated,
    passive), checked to be one planar serial chain with a physical passive link."""
    movable = [int(model.getJointId(n)) for n in joint_names]
    names = list(joint_names)
    if [model.parents[j] for j in movable[1:]] != movable[:2] or any(
        model.joints[j].nv == 0 for j in range(1, model.njoints) if j not in movable
    ):
        raise ArmStructureError(f"the joints {names} of '{path}' are not one serial chain")
    data = model.createData()
    passive_id = movable[2]
    spatial, local, placement = zero_configuration(model, data, passive_id, names[2])
    normal = spatial[3:, 2] / np.linalg.norm(spatial[3:, 2])
    plane = plane_frame(normal, placement.translation, np.asarray(model.gravity.linear))
    types, joint_twists = twists(names, spatial, plane)
    m3, d3, I3, lever_perp = passive_inertia(model, passive_id, local)
    if m3 <= 0.0:
        raise ArmStructureError(
            f"the passive link of '{names[2]}' has mass {m3} kg; it must be > 0"
        )
    check_actuation(name, model, passive_id, plane)
    check_mass_matrix(model, data, path, names)
    if d3 < 1e-9:
        raise ArmStructureError(
            f"the passive link's centre of mass lies on the axis of '{names[2]}' "
            f"(d3 = {d3:.3g} m); K = (I3 + m3 d3^2)/(m3 d3) is then undefined: the link's centre "
            "of mass must be off its joint axis"
        )
    com_dir = plane.vector_to_plane(placement.rotation @ lever_perp)
    # the one place an Arm is made: a keyword per field (64 lines in all, 22 of them this call)
    return Arm(
        name=name,
        urdf_path=path,
        model=model,
        joint_names=(names[0], names[1], names[2]),
        joint_types=types,
        plane=plane,
        twists=joint_twists,
        base_position_zero=plane.to_plane(placement.translation),
        theta_zero=float(np.arctan2(com_dir[1], com_dir[0])),
        m3=m3,
        d3=d3,
        I3=I3,
        K=(I3 + m3 * d3**2) / (m3 * d3),
        gravity=plane.vector_to_plane(np.asarray(model.gravity.linear)),
        lower_limits=np.array(
            [joint_limit(model, j, model.lowerPositionLimit, -np.inf) for j in movable]
        ),
        upper_limits=np.array(
            [joint_limit(model, j, model.upperPositionLimit, np.inf) for j in movable]
        ),
        effort_limits=np.array([e if e is not None else np.inf for e in efforts[:2]] + [0.0]),
        missing_meshes=missing_meshes,
        locked=locked,
        joint_friction=friction,
    )
