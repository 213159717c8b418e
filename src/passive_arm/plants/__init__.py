"""Plants: the simulated arm a controller drives (see :mod:`passive_arm.plants.base`).

:class:`PinocchioPlant` is the default; :class:`~passive_arm.plants.mujoco.MuJoCoPlant` (the
``mujoco`` extra) is a second engine built from the same Pinocchio model. :func:`make_plant` puts
an engine and the wrappers together from plain options.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

from passive_arm._numbers import arm_of
from passive_arm.exceptions import InvalidPlantError
from passive_arm.model import Arm
from passive_arm.plants.base import Plant, PlantWrapper
from passive_arm.plants.pinocchio import PinocchioPlant
from passive_arm.plants.wrappers import MeasurementNoise, TorqueLimits, check_seed, noise_pair

if TYPE_CHECKING:
    from passive_arm.plants.mujoco import MuJoCoPlant

Engine = Literal["pinocchio", "mujoco"]
ENGINES: tuple[str, ...] = ("pinocchio", "mujoco")


def make_plant(
    arm: Arm,
    engine: Engine = "pinocchio",
    mass_scale: float = 1.0,
    K_scale: float = 1.0,
    passive_friction: float = 0.0,
    noise: tuple[float, float] | None = None,
    torque_limits: Sequence[float] | None = None,
    seed: int = 0,
    urdf_friction: bool = True,
) -> Plant:
    """A plant for ``arm``: the ``engine`` with the model errors and the URDF's joint damping and
    friction (unless ``urdf_friction`` is False), then the optional torque limits (2,) [N m or N]
    and measurement noise (std on positions, on velocities) with its ``seed``."""
    plant: Plant
    arm, noise, seed = arm_of(arm), noise_pair(noise), check_seed(seed)
    if engine == "pinocchio":
        plant = PinocchioPlant(
            arm, mass_scale, K_scale, passive_friction, urdf_friction=urdf_friction
        )
    elif engine == "mujoco":
        from passive_arm.plants.mujoco import MuJoCoPlant

        plant = MuJoCoPlant(arm, mass_scale, K_scale, passive_friction, urdf_friction)
    else:
        raise InvalidPlantError(f"unknown engine '{engine}'; engines are {', '.join(ENGINES)}")
    if torque_limits is not None:
        plant = TorqueLimits(plant, torque_limits)
    if noise is not None and any(noise):
        plant = MeasurementNoise(plant, noise[0], noise[1], seed)
    return plant


def __getattr__(name: str) -> object:
    if name == "MuJoCoPlant":  # imported on first use: mujoco is an optional extra
        from passive_arm.plants.mujoco import MuJoCoPlant

        return MuJoCoPlant
    raise AttributeError(f"module 'passive_arm.plants' has no attribute '{name}'")


__all__ = [
    "ENGINES",
    "Engine",
    "MeasurementNoise",
    "MuJoCoPlant",
    "PinocchioPlant",
    "Plant",
    "PlantWrapper",
    "TorqueLimits",
    "make_plant",
]
