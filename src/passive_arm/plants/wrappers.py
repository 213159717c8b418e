"""What a real arm adds to a rigid-body engine: saturated actuators and noisy sensors."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from passive_arm.exceptions import InvalidPlantError, shown
from passive_arm.plants.base import Array, Plant, PlantWrapper


class TorqueLimits(PlantWrapper):
    """Actuated torques clipped at +-``limits`` (2,) [N m or N] before they reach the joints."""

    def __init__(self, plant: Plant, limits: Sequence[float]) -> None:
        super().__init__(plant)
        values = np.asarray(limits, dtype=float).reshape(-1)
        if values.shape != (2,) or not np.all(np.isfinite(values)) or np.any(values <= 0.0):
            raise InvalidPlantError(
                f"torque limits must be two positive numbers [N m or N], got {shown(limits)}"
            )
        self.limits = values

    def actuate(self, tau: Array) -> Array:
        return np.asarray(np.clip(self.plant.actuate(tau), -self.limits, self.limits))

    def describe(self) -> str:
        return f"{self.plant.describe()}, torques clipped at {np.round(self.limits, 3).tolist()}"


class MeasurementNoise(PlantWrapper):
    """Gaussian noise of standard deviation ``position`` [rad or m] on the measured joint
    positions and ``velocity`` [rad/s or m/s] on the velocities, drawn once per sample from a
    generator seeded with ``seed`` at every :meth:`reset`."""

    def __init__(self, plant: Plant, position: float, velocity: float, seed: int = 0) -> None:
        super().__init__(plant)
        for name, value in (("position", position), ("velocity", velocity)):
            if not (np.isfinite(value) and value >= 0.0):
                raise InvalidPlantError(
                    f"{name} noise must be a standard deviation >= 0, got {shown(value)}"
                )
        self.position, self.velocity, self.seed = float(position), float(velocity), int(seed)
        self._scale = np.r_[np.full(3, self.position), np.full(3, self.velocity)]
        self._rng = np.random.default_rng(self.seed)

    def reset(self) -> None:
        super().reset()
        self._rng = np.random.default_rng(self.seed)

    def measurement_noise(self) -> list[float] | None:
        inner = self.plant.measurement_noise()
        own: list[float] = (self._rng.normal(0.0, 1.0, 6) * self._scale).tolist()
        return own if inner is None else [a + b for a, b in zip(own, inner, strict=True)]

    def describe(self) -> str:
        return (
            f"{self.plant.describe()}, noise {self.position:g} on positions and "
            f"{self.velocity:g} on velocities"
        )
