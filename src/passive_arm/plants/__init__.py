"""Plants: the simulated arm a controller drives (see :mod:`passive_arm.plants.base`).

Engines are registered by name in :data:`ENGINES` (``"pinocchio"``, the default; ``"mujoco"``, the
``mujoco`` extra, imported on first use): adding one is one entry there. :func:`make_plant` puts an
engine, its :class:`~passive_arm.plants.errors.PlantErrors` and the wrappers of
:mod:`~passive_arm.plants.actuators` and :mod:`~passive_arm.plants.wrappers` together from plain
options.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Literal

from passive_arm._numbers import arm_of
from passive_arm.exceptions import InvalidPlantError
from passive_arm.model import Arm
from passive_arm.plants.actuators import (
    ActuationDelay,
    ActuatorLag,
    Push,
    Pushes,
    TorqueLimits,
    TorqueNoise,
)
from passive_arm.plants.base import EnginePlant, Plant, PlantWrapper
from passive_arm.plants.errors import NO_ERRORS, PlantErrors, perturbed
from passive_arm.plants.pinocchio import PinocchioPlant
from passive_arm.plants.wrappers import Encoder, MeasurementNoise, check_seed, noise_pair

if TYPE_CHECKING:
    from passive_arm.plants.mujoco import MuJoCoPlant

Engine = Literal["pinocchio", "mujoco"]
ENGINES: dict[str, str] = {
    "pinocchio": "passive_arm.plants.pinocchio:PinocchioPlant",
    "mujoco": "passive_arm.plants.mujoco:MuJoCoPlant",
}
"""The engines by name, each as ``module:class`` of an :class:`EnginePlant` (imported when used:
an engine's library may be an optional extra)."""


def engine_class(engine: str) -> type[EnginePlant]:
    """The :class:`EnginePlant` class registered as ``engine``."""
    if engine not in ENGINES:
        raise InvalidPlantError(f"unknown engine {engine!r}; engines are {', '.join(ENGINES)}")
    module, name = ENGINES[engine].split(":")
    cls: type[EnginePlant] = getattr(importlib.import_module(module), name)
    return cls


def make_plant(
    arm: Arm,
    engine: Engine = "pinocchio",
    errors: PlantErrors | None = None,
    *,
    noise: tuple[float, float] | None = None,
    torque_limits: Sequence[float] | None = None,
    seed: int = 0,
    urdf_friction: bool = True,
    delay: int = 0,
    actuator_response: float = 1.0,
    torque_noise: float = 0.0,
    encoder_counts: int | None = None,
    pushes: Sequence[Push] = (),
    **error_options: Any,
) -> Plant:
    """A plant for ``arm``: the ``engine`` with model ``errors`` (a
    :class:`~passive_arm.plants.errors.PlantErrors`, or its fields as keywords: ``mass_scale``,
    ``K_scale``, ``passive_damping`` [N m s/rad], ``friction`` (dry, per joint [N m or N]),
    ``rotor_inertia`` [kg m^2]) and the URDF's joint damping and friction (unless
    ``urdf_friction`` is False); then the actuators, in the order a drive chain applies them:
    ``delay`` whole control periods of latency, a first-order ``actuator_response`` (1: ideal),
    ``torque_noise`` [N m], ``torque_limits`` (2,) [N m or N], external ``pushes``; and the
    sensors: Gaussian ``noise`` (std on positions, on velocities) and encoders of
    ``encoder_counts`` per revolution. The noises draw from generators seeded with ``seed``."""
    arm, noise, seed = arm_of(arm), noise_pair(noise), check_seed(seed)
    if errors is not None and error_options:
        raise InvalidPlantError(
            f"give errors=PlantErrors(...) or the keywords {sorted(error_options)}, not both"
        )
    if errors is None:
        unknown = sorted(set(error_options) - set(PlantErrors.__dataclass_fields__))
        if unknown:
            raise InvalidPlantError(
                f"unknown plant option(s) {unknown}; the model errors are "
                f"{sorted(PlantErrors.__dataclass_fields__)}"
            )
        errors = PlantErrors(**error_options)
    plant: Plant = engine_class(engine)(arm, errors, urdf_friction=urdf_friction)
    if delay != 0:
        plant = ActuationDelay(plant, delay)
    if actuator_response != 1.0:
        plant = ActuatorLag(plant, actuator_response)
    if torque_noise != 0.0:
        plant = TorqueNoise(plant, torque_noise, seed + 1)
    if torque_limits is not None:
        plant = TorqueLimits(plant, torque_limits)
    if pushes:
        plant = Pushes(plant, pushes)
    if encoder_counts is not None:
        plant = Encoder(plant, encoder_counts)
    if noise is not None and any(noise):
        plant = MeasurementNoise(plant, noise[0], noise[1], seed)
    return plant


def __getattr__(name: str) -> object:
    if name == "MuJoCoPlant":  # imported on first use: mujoco is an optional extra
        return engine_class("mujoco")
    raise AttributeError(f"module 'passive_arm.plants' has no attribute '{name}'")


__all__ = [
    "ENGINES",
    "NO_ERRORS",
    "ActuationDelay",
    "ActuatorLag",
    "Encoder",
    "Engine",
    "EnginePlant",
    "MeasurementNoise",
    "MuJoCoPlant",
    "PinocchioPlant",
    "Plant",
    "PlantErrors",
    "PlantWrapper",
    "Push",
    "Pushes",
    "TorqueLimits",
    "TorqueNoise",
    "engine_class",
    "make_plant",
    "perturbed",
]
