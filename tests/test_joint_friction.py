"""The URDF's joint damping and friction reach the plants (docs/derivations.md, D12): the rigid-body
equations balance with exactly those torques, friction only takes energy, both engines agree,
and the option to leave them out restores the ideal arm."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from passive_arm import InvalidPlantError, PinocchioPlant, load_arm, make_plant
from passive_arm.cli import main
from passive_arm.exceptions import URDFDynamicsWarning
from passive_arm.model import Arm
from passive_arm.plants import PlantErrors, perturbed
from passive_arm.plants.base import COULOMB_SPEED
from passive_arm.robots import bundled_urdf

DAMPING = (0.2, 0.1, 0.05)
FRICTION = (0.3, 0.0, 0.02)


def _damped_urdf(folder: Path) -> Path:
    """The bundled rrr arm with a <dynamics> element on each of its three joints."""
    text = bundled_urdf("rrr").read_text()
    for k in range(3):
        start = text.index(f'<joint name="joint{k + 1}"')
        end = text.index("</joint>", start)
        element = f'<dynamics damping="{DAMPING[k]}" friction="{FRICTION[k]}"/>\n  '
        text = text[:end] + element + text[end:]
    path = folder / "damped.urdf"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def damped(tmp_path_factory: pytest.TempPathFactory) -> Arm:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", URDFDynamicsWarning)
        return load_arm(_damped_urdf(tmp_path_factory.mktemp("damped")), gravity=False)


def _friction_torques(qd: np.ndarray, extra: float = 0.0) -> np.ndarray:
    """-b qd - f sign(qd), the sign smoothed over COULOMB_SPEED, written here independently."""
    damping = np.array(DAMPING) + np.array([0.0, 0.0, extra])
    dry = [f * math.tanh(v / COULOMB_SPEED) for f, v in zip(FRICTION, qd, strict=True)]
    return np.asarray(-damping * qd - np.array(dry))


def test_the_arm_carries_the_declared_values(damped: Arm) -> None:
    assert damped.joint_friction.damping == DAMPING
    assert damped.joint_friction.friction == FRICTION
    assert perturbed(damped, 1.1, 1.02).joint_friction == damped.joint_friction
    assert not load_arm("rrr").joint_friction.any


def test_the_plant_balances_the_equations_with_the_declared_friction(damped: Arm) -> None:
    """RNEA of the plant's accelerations gives the actuated torques plus the friction torques on
    every joint, and only the friction on the passive one; without them, the ideal arm."""
    rng = np.random.default_rng(4)
    data = damped.model.createData()
    plants = {
        "urdf": PinocchioPlant(damped),
        "urdf+extra": PinocchioPlant(damped, PlantErrors(passive_damping=0.07)),
        "ideal": PinocchioPlant(damped, urdf_friction=False),
    }
    for _ in range(8):
        q, qd, tau = rng.uniform(-1, 1, 3), rng.uniform(-0.05, 0.05, 3), rng.normal(size=2)
        applied = np.r_[tau, 0.0]
        expected = {
            "urdf": applied + _friction_torques(qd),
            "urdf+extra": applied + _friction_torques(qd, 0.07),
            "ideal": applied,
        }
        for name, plant in plants.items():
            qdd = plant.accelerations(q.tolist(), qd.tolist(), tau.tolist())
            balance = pin.rnea(damped.model, data, damped.configuration(q), qd, np.array(qdd))
            assert np.allclose(balance, expected[name], atol=1e-10), name


def test_friction_only_takes_energy(damped: Arm) -> None:
    """With no torques and no gravity, the kinetic energy falls at the friction's power,
    dE/dt = qd . tau_friction < 0 (integrated over 0.2 s, RK4 at 0.1 ms)."""
    plant = PinocchioPlant(damped)
    data = damped.model.createData()

    def energy(q: np.ndarray, qd: np.ndarray) -> float:
        return float(pin.computeKineticEnergy(damped.model, data, damped.configuration(q), qd))

    def rates(x: np.ndarray) -> np.ndarray:
        qdd = plant.accelerations(x[:3].tolist(), x[3:6].tolist(), [0.0, 0.0])
        power = float(x[3:6] @ _friction_torques(x[3:6]))
        return np.r_[x[3:6], qdd, power]

    x = np.r_[0.3, 1.0, -0.5, 0.8, -0.6, 1.5, 0.0]  # the last entry integrates the power
    e0, h = energy(x[:3], x[3:6]), 1e-4
    for _ in range(2000):
        k1 = rates(x)
        k2 = rates(x + 0.5 * h * k1)
        k3 = rates(x + 0.5 * h * k2)
        k4 = rates(x + h * k3)
        x = x + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
    lost = e0 - energy(x[:3], x[3:6])
    assert lost > 0.01 * e0
    assert lost == pytest.approx(-x[6], rel=1e-6)


def test_per_run_friction_adds_to_the_declared_one_in_a_batch(damped: Arm) -> None:
    rng = np.random.default_rng(5)
    q, qd, tau = rng.uniform(-1, 1, (5, 3)), rng.normal(size=(5, 3)), rng.normal(size=(5, 2))
    extra, mass = rng.uniform(0.0, 0.05, 5), rng.uniform(0.9, 1.1, 5)
    k_scale = rng.uniform(0.95, 1.05, 5)  # the Sherman-Morrison path (D8) with friction
    batch = PinocchioPlant(damped, PlantErrors(mass, k_scale, extra)).accelerations_batch(
        q, qd, tau
    )
    for k in range(5):
        one = PinocchioPlant(
            damped, PlantErrors(float(mass[k]), float(k_scale[k]), float(extra[k]))
        )
        single = one.accelerations(q[k].tolist(), qd[k].tolist(), tau[k].tolist())
        assert np.allclose(batch[k], single, rtol=1e-10, atol=1e-10)


def test_mujoco_applies_the_same_friction(damped: Arm) -> None:
    pytest.importorskip("mujoco")
    rng = np.random.default_rng(6)
    engines = [
        make_plant(damped, engine, passive_damping=0.03) for engine in ("pinocchio", "mujoco")
    ]
    for _ in range(8):
        q, qd, tau = rng.uniform(-1, 1, 3), rng.uniform(-0.05, 0.05, 3), rng.normal(size=2)
        a, b = (p.accelerations(q.tolist(), qd.tolist(), tau.tolist()) for p in engines)
        assert np.allclose(a, b, atol=1e-9)
    assert "URDF damping [0.2, 0.1, 0.05]" in engines[1].describe()


@pytest.mark.parametrize("value", ["off", 0, None])
def test_the_switch_takes_only_true_or_false(damped: Arm, value: object) -> None:
    with pytest.raises(InvalidPlantError, match="urdf_friction must be True or False, got"):
        PinocchioPlant(damped, urdf_friction=value)


def test_track_names_the_friction_it_applies(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["track", "--urdf", str(_damped_urdf(tmp_path)), "--t-end", "1"]
    with pytest.warns(URDFDynamicsWarning, match="the plants apply them"):
        assert main(argv) == 0
    assert "URDF damping [0.2, 0.1, 0.05] and friction [0.3, 0.0, 0.02]" in capsys.readouterr().out
    with pytest.warns(URDFDynamicsWarning):
        assert main([*argv, "--plant-urdf-friction", "off"]) == 0
    assert "URDF damping" not in capsys.readouterr().out
