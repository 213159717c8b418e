"""What a real arm adds to a rigid-body engine: saturated actuators and noisy sensors."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from passive_arm._numbers import real, whole
from passive_arm.exceptions import (
    InvalidPlantError,
    InvalidPlantOptionError,
    InvalidTypeError,
    shown,
)
from passive_arm.plants.base import Array, Plant, PlantWrapper


def plant_of(value: object) -> Plant:
    """``value`` if it is a :class:`Plant`, else :class:`InvalidTypeError`."""
    if not isinstance(value, Plant):
        raise InvalidTypeError(
            "plant", value, "a Plant", "make one with passive_arm.make_plant(arm)"
        )
    return value


def noise_pair(noise: object) -> tuple[float, float] | None:
    """The measurement noise (std on positions [rad or m], on velocities [rad/s or m/s]) as two
    floats, or None; :class:`InvalidPlantOptionError` if it is not a pair of numbers."""
    if noise is None:
        return None
    if isinstance(noise, (str, bytes)) or not isinstance(noise, (Sequence, np.ndarray)):
        items: list[object] = []
    else:
        items = list(noise)
    if len(items) != 2:
        raise InvalidPlantOptionError(
            "noise", noise, "a pair (std on positions [rad or m], on velocities [rad/s or m/s])"
        )
    return noise_stds(*items)


def noise_stds(position: object, velocity: object) -> tuple[float, float]:
    """The two standard deviations of the noise as floats, if they are real numbers."""
    return real("the position noise", position, "rad or m"), real(
        "the velocity noise", velocity, "rad/s or m/s"
    )


def check_seed(seed: object) -> int:
    """``seed`` of the noise generator as an int, if it is a whole number >= 0."""
    number = whole(seed, 0)
    if number is None:
        raise InvalidPlantOptionError("seed", seed, "a whole number >= 0 (numpy's generator seed)")
    return number


class TorqueLimits(PlantWrapper):
    """Actuated torques clipped at +-``limits`` (2,) [N m or N] before they reach the joints."""

    def __init__(self, plant: Plant, limits: Sequence[float]) -> None:
        super().__init__(plant_of(plant))
        try:
            values = np.asarray(limits, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            values = np.full(1, np.nan)  # not numbers: refused below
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
        super().__init__(plant_of(plant))
        stds = noise_stds(position, velocity)
        for name, value in zip(("position", "velocity"), stds, strict=True):
            if not (np.isfinite(value) and value >= 0.0):
                raise InvalidPlantError(
                    f"{name} noise must be a standard deviation >= 0, got {shown(value)}"
                )
        self.position, self.velocity = stds
        self.seed = check_seed(seed)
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
