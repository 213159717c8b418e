"""What a real arm's sensors add to a rigid-body engine: noise and quantized encoders.

The actuators' side (limits, lag, noise, delay, pushes) is :mod:`passive_arm.plants.actuators`;
the checks of the options both use are here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from passive_arm._numbers import real, whole
from passive_arm.exceptions import (
    InvalidPlantError,
    InvalidPlantOptionError,
    shown,
)
from passive_arm.plants.base import Plant, PlantWrapper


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


class MeasurementNoise(PlantWrapper):
    """Gaussian noise of standard deviation ``position`` [rad or m] on the measured joint
    positions and ``velocity`` [rad/s or m/s] on the velocities, drawn once per sample from a
    generator seeded with ``seed`` at every :meth:`reset`."""

    def __init__(self, plant: Plant, position: float, velocity: float, seed: int = 0) -> None:
        super().__init__(plant)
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

    def measure(self, x: list[float]) -> list[float]:
        noise = (self._rng.normal(0.0, 1.0, 6) * self._scale).tolist()
        return [a + b for a, b in zip(self.plant.measure(x), noise, strict=True)]

    @property
    def exact_sensors(self) -> bool:
        return False

    def describe(self) -> str:
        return (
            f"{self.plant.describe()}, noise {self.position:g} on positions and "
            f"{self.velocity:g} on velocities"
        )


class Encoder(PlantWrapper):
    """Joint positions as incremental encoders report them: rounded to a whole number of counts,
    ``counts`` per revolution on revolute joints (2 pi / counts [rad] a count) and
    ``resolution`` [m] a count on prismatic ones. Velocities pass through unchanged (a drive's own
    estimate, or the noise of :class:`MeasurementNoise`); a controller with
    ``measurements="positions"`` reads the positions only."""

    def __init__(self, plant: Plant, counts: int = 2**17, resolution: float = 1e-6) -> None:
        super().__init__(plant)
        number = whole(counts, 2)
        if number is None:
            raise InvalidPlantOptionError(
                "encoder counts", counts, "a whole number >= 2 of counts per revolution"
            )
        step = real("the encoder resolution", resolution, "m")
        if not (np.isfinite(step) and step > 0.0):
            raise InvalidPlantOptionError("encoder resolution", resolution, "a positive length [m]")
        self.counts, self.resolution = number, step
        self._steps = [
            2.0 * math.pi / number if kind == "R" else step for kind in self.plant.arm.joint_types
        ]

    def measure(self, x: list[float]) -> list[float]:
        measured = self.plant.measure(x)
        s1, s2, s3 = self._steps
        return [
            round(measured[0] / s1) * s1,
            round(measured[1] / s2) * s2,
            round(measured[2] / s3) * s3,
            *measured[3:6],
        ]

    @property
    def exact_sensors(self) -> bool:
        return False

    def describe(self) -> str:
        return f"{self.plant.describe()}, encoders of {self.counts} counts per revolution"
