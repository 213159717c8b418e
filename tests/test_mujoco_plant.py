"""MuJoCo's plant against Pinocchio's: one arm, two rigid-body engines, the same accelerations."""

from __future__ import annotations

import dataclasses
import pickle
from collections.abc import Mapping

import numpy as np
import pinocchio as pin
import pytest

from passive_arm import BUNDLED_ROBOTS, Arm, load_arm
from passive_arm.exceptions import InvalidPlantError
from passive_arm.plants import PinocchioPlant, PlantErrors, make_plant
from passive_arm.ur5 import ACTUATED, PASSIVE, load_ur5_subarm, ur5_urdf

mujoco = pytest.importorskip("mujoco")

from passive_arm.plants.mjcf import mjcf  # noqa: E402
from passive_arm.plants.mujoco import MuJoCoPlant  # noqa: E402

OPTIONS: dict[str, dict[str, object]] = {
    "nominal": {},
    "friction": {"passive_damping": 0.3},
    "model-error": {"mass_scale": 1.1, "K_scale": 1.05},
    "model-error+friction": {"mass_scale": 1.1, "K_scale": 1.05, "passive_damping": 0.3},
    "dry-friction+rotors": {"friction": (0.3, 0.2, 0.05), "rotor_inertia": (0.04, 0.02)},
}
TOLERANCE = 1e-9


def _states(seed: int, count: int = 20) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Random states (q [rad or m], qd, the two actuated torques) from a seeded stream."""
    rng = np.random.default_rng(seed)
    return [
        (rng.uniform(-np.pi, np.pi, 3), rng.uniform(-3.0, 3.0, 3), rng.uniform(-20.0, 20.0, 2))
        for _ in range(count)
    ]


def _close(actual: np.ndarray, expected: np.ndarray) -> None:
    np.testing.assert_allclose(actual, expected, rtol=TOLERANCE, atol=TOLERANCE)


@pytest.fixture(scope="module")
def reduced_arms() -> dict[str, Arm]:
    """UR5 sub-arms: reduced Pinocchio models (locked joints merged into the links), rotated joint
    frames and inertias with products of inertia."""
    return {
        "ur5": load_ur5_subarm(),
        "ur5-turned": load_arm(
            ur5_urdf(),
            actuated=ACTUATED,
            passive=PASSIVE,
            lock={"wrist_2_joint": 1.0, "shoulder_pan_joint": 0.5},
        ),
    }


@pytest.mark.parametrize("options", OPTIONS.values(), ids=OPTIONS.keys())
@pytest.mark.parametrize("name", [*BUNDLED_ROBOTS, "ur5", "ur5-turned"])
def test_accelerations_agree_with_pinocchio(
    name: str,
    options: Mapping[str, object],
    arms: dict[str, Arm],
    reduced_arms: dict[str, Arm],
) -> None:
    arm = {**arms, **reduced_arms}[name]
    ours, reference = (
        MuJoCoPlant(arm, PlantErrors(**options)),
        PinocchioPlant(arm, PlantErrors(**options)),
    )
    for q, qd, tau in _states(seed=len(name)):
        _close(np.array(ours.accelerations(q, qd, tau)), reference.accelerations(q, qd, tau))


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_batch_equals_single_calls(name: str, arms: dict[str, Arm]) -> None:
    plant = MuJoCoPlant(arms[name], PlantErrors(**OPTIONS["model-error+friction"]))
    q, qd, tau = (np.array(column) for column in zip(*_states(seed=3), strict=True))
    batch = plant.accelerations_batch(q, qd, tau)
    assert batch.shape == (len(q), 3)
    singles = [plant.accelerations(*row) for row in zip(q, qd, tau, strict=True)]
    np.testing.assert_array_equal(batch, singles)


@pytest.mark.parametrize("friction", [0.0, 0.3])
@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_passive_joint_feels_its_friction_alone(
    name: str, friction: float, arms: dict[str, Arm]
) -> None:
    """Pinocchio's RNEA on MuJoCo's accelerations gives back (tau1, tau2, -b qd3)."""
    plant = MuJoCoPlant(arms[name], PlantErrors(1.1, 1.05, friction))
    model = plant.arm.model
    data = model.createData()
    for q, qd, tau in _states(seed=5):
        qdd = np.array(plant.accelerations(q, qd, tau))
        generalized = pin.rnea(model, data, plant.arm.configuration(q), qd, qdd)
        _close(generalized, [tau[0], tau[1], -friction * qd[2]])


def test_refused_inertia_keeps_its_planar_dynamics(rrr: Arm) -> None:
    """A thin rod with no axial inertia is fine for Pinocchio and refused by MuJoCo as it is: it
    is written with the isotropic inertia of the same moment about the plane normal."""
    model = pin.Model(rrr.model)
    passive = rrr.passive_joint_id
    rod = model.inertias[passive]
    moment = float(rod.inertia[2, 2])
    model.inertias[passive] = pin.Inertia(rod.mass, rod.lever, np.diag([0.0, moment, moment]))
    arm = dataclasses.replace(rrr, model=model)
    text = mjcf(arm)
    assert "planar equivalent" in text
    compiled = mujoco.MjModel.from_xml_string(text)
    np.testing.assert_allclose(compiled.body_inertia[3], [moment] * 3, rtol=1e-15)
    ours, reference = MuJoCoPlant(arm), PinocchioPlant(arm)
    for q, qd, tau in _states(seed=7):
        _close(np.array(ours.accelerations(q, qd, tau)), reference.accelerations(q, qd, tau))


def test_armature_is_carried_over(rrr: Arm) -> None:
    """Pinocchio's ABA adds the armature to M's diagonal, and so does MuJoCo's joint armature."""
    model = pin.Model(rrr.model)
    model.armature[:] = [0.5, 0.2, 0.01]
    arm = dataclasses.replace(rrr, model=model)
    ours, reference = MuJoCoPlant(arm), PinocchioPlant(arm)
    compiled = mujoco.MjModel.from_xml_string(mjcf(arm))
    np.testing.assert_array_equal(compiled.dof_armature, model.armature)
    for q, qd, tau in _states(seed=13):
        _close(np.array(ours.accelerations(q, qd, tau)), reference.accelerations(q, qd, tau))


@pytest.mark.parametrize("name", BUNDLED_ROBOTS)
def test_mjcf_has_no_contacts_limits_or_passive_forces(name: str, arms: dict[str, Arm]) -> None:
    compiled = mujoco.MjModel.from_xml_string(mjcf(arms[name]))
    assert compiled.nv == 3 and compiled.ngeom == 0
    assert compiled.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert compiled.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_LIMIT
    assert not compiled.jnt_limited.any()
    for values in (compiled.dof_damping, compiled.dof_armature, compiled.dof_frictionloss):
        np.testing.assert_array_equal(values, 0.0)
    np.testing.assert_array_equal(compiled.opt.gravity, arms[name].model.gravity.linear)


def test_pickled_plant_computes_the_same(rrr: Arm) -> None:
    plant = MuJoCoPlant(rrr, PlantErrors(**OPTIONS["model-error+friction"]))
    q, qd, tau = _states(seed=11, count=1)[0]
    expected = plant.accelerations(q, qd, tau)
    copy = pickle.loads(pickle.dumps(plant))
    assert copy.accelerations(q, qd, tau) == expected
    assert copy.describe() == plant.describe()


def test_describe_names_the_model_errors(rrr: Arm) -> None:
    assert MuJoCoPlant(rrr).describe() == "MuJoCo"
    plant = MuJoCoPlant(rrr, PlantErrors(1.1, 1.05, 0.3))
    assert plant.describe() == "MuJoCo (mass x1.1, K x1.05, passive damping [N m s/rad] 0.3)"
    assert np.isclose(plant.arm.m3, 1.1 * rrr.m3, rtol=1e-12, atol=0.0)
    assert np.isclose(plant.arm.K, 1.05 * rrr.K, rtol=1e-12, atol=0.0)


def test_make_plant_builds_the_mujoco_engine(rrr: Arm) -> None:
    plant = make_plant(rrr, engine="mujoco", passive_damping=0.3)
    assert isinstance(plant, MuJoCoPlant)
    assert plant.describe() == "MuJoCo (passive damping [N m s/rad] 0.3)"


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"mass_scale": 0.0}, "mass_scale must be positive, got 0"),
        ({"K_scale": float("nan")}, "K_scale must be a finite number"),
        ({"passive_damping": -0.1}, "passive_damping must be zero or positive, got -0.1"),
        ({"mass_scale": np.array([1.0, 1.1])}, "mass_scale must be one number for MuJoCo's plant"),
        ({"K_scale": 0.1}, "would need a passive-link inertia I3"),
    ],
)
def test_bad_options_are_refused(rrr: Arm, options: Mapping[str, float], message: str) -> None:
    with pytest.raises(InvalidPlantError, match=message.replace("[", r"\[").replace("(", r"\(")):
        make_plant(rrr, "mujoco", **options)


def _rebuilt(
    arm: Arm,
    joints: Mapping[int, pin.JointModel] | None = None,
    parents: Mapping[int, int] | None = None,
) -> Arm:
    """``arm`` with its Pinocchio model rebuilt joint by joint, some joints or parents replaced."""
    source, model = arm.model, pin.Model()
    model.gravity = source.gravity
    for joint_id in range(1, source.njoints):
        joint = (joints or {}).get(joint_id, source.joints[joint_id])
        parent = (parents or {}).get(joint_id, joint_id - 1)
        placement = source.jointPlacements[joint_id]
        added = model.addJoint(parent, joint, placement, source.names[joint_id])
        model.appendBodyToJoint(added, source.inertias[joint_id], pin.SE3.Identity())
    return dataclasses.replace(arm, model=model)


def test_model_with_a_fourth_joint_is_refused(rrr: Arm) -> None:
    model = pin.Model(rrr.model)
    model.addJoint(3, pin.JointModelRZ(), pin.SE3.Identity(), "joint4")
    with pytest.raises(
        InvalidPlantError,
        match=r"the model of 'rrr' has 4 joints \(joint1, joint2, joint3, joint4\); MuJoCo's "
        "plant needs exactly the arm's three joints in one chain",
    ):
        mjcf(dataclasses.replace(rrr, model=model))


def test_helical_joint_is_refused(rrr: Arm) -> None:
    """A helical joint has one degree of freedom but is neither a hinge nor a slide."""
    arm = _rebuilt(rrr, joints={2: pin.JointModelHZ(0.1)})
    with pytest.raises(
        InvalidPlantError,
        match="joint 'joint2' of 'rrr' is a JointModelHZ; MuJoCo's plant supports revolute, "
        "continuous and prismatic joints",
    ):
        MuJoCoPlant(arm)


def test_branched_model_is_refused(rrr: Arm) -> None:
    arm = _rebuilt(rrr, parents={3: 1})
    with pytest.raises(
        InvalidPlantError,
        match="joint 'joint3' of 'rrr' hangs from 'joint1', not from 'joint2'; MuJoCo's plant "
        "needs the three joints in one chain",
    ):
        mjcf(arm)


def test_massless_link_is_refused(rrr: Arm) -> None:
    """Pinocchio takes a massless first link (M stays positive definite), MuJoCo does not."""
    model = pin.Model(rrr.model)
    model.inertias[1] = pin.Inertia.Zero()
    with pytest.raises(
        InvalidPlantError,
        match="the link moved by 'joint1' of 'rrr' has mass 0 kg and inertia 0 kg m\\^2 about "
        "the plane normal; MuJoCo needs every moving link's mass and inertia above 1e-15",
    ):
        MuJoCoPlant(dataclasses.replace(rrr, model=model))
