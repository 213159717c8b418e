"""The plant protocol: joint accelerations of an arm with a passive third joint from (q, qd, tau).

A plant is what a controller drives: a simulator's rigid-body engine (Pinocchio's ABA, MuJoCo) or,
through wrappers, the same engine seen through what a real arm adds to it: saturated actuators
(:class:`~passive_arm.plants.wrappers.TorqueLimits`) and noisy sensors
(:class:`~passive_arm.plants.wrappers.MeasurementNoise`). The simulation loops ask a plant for
four things only, so any member of the family serves any loop:

* :meth:`Plant.accelerations` for one state and :meth:`Plant.accelerations_batch` for many;
* :meth:`Plant.actuate`, the torques that reach the joints for the commanded ones;
* :meth:`Plant.measurement_noise`, the sensor error of one sample;
* :meth:`Plant.reset`, called at the start of every run (it restarts the noise stream).

Torques ``tau`` are the two actuated ones [N m or N]: the passive joint receives no torque but
the plant's own passive friction, -b qd3.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from passive_arm.model import Arm

Array = NDArray[np.float64]


class Plant(ABC):
    """Joint accelerations of a planar arm with a passive third joint under actuated torques."""

    @property
    @abstractmethod
    def arm(self) -> Arm:
        """The arm this plant simulates (its own masses and K, which may differ from a
        controller's model)."""

    @abstractmethod
    def accelerations(
        self, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]
    ) -> list[float]:
        """Joint accelerations (3) [rad/s^2 or m/s^2] at one state (q, qd) (3 each) under the
        actuated torques ``tau`` (2), as plain floats (the single-run loops call it at every
        integrator stage)."""

    @abstractmethod
    def accelerations_batch(self, q: Array, qd: Array, tau: Array) -> Array:
        """Joint accelerations (B, 3) at B states (B, 3) under actuated torques (B, 2)."""

    def actuate(self, tau: Array) -> Array:
        """The actuated torques (2,) that reach the joints when ``tau`` is commanded."""
        return tau

    def measurement_noise(self) -> list[float] | None:
        """The sensor error on (q, qd) (6) for one sample, or None for exact sensors."""
        return None

    def reset(self) -> None:  # noqa: B027 (optional hook: most plants keep no run state)
        """Start a new run (a noisy plant restarts its noise stream from its seed)."""

    def describe(self) -> str:
        """One line saying what this plant is."""
        return type(self).__name__


class PlantWrapper(Plant):
    """A plant that changes one aspect of another and passes everything else through."""

    def __init__(self, plant: Plant) -> None:
        self.plant = plant

    @property
    def arm(self) -> Arm:
        return self.plant.arm

    def accelerations(
        self, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]
    ) -> list[float]:
        return self.plant.accelerations(q, qd, tau)

    def accelerations_batch(self, q: Array, qd: Array, tau: Array) -> Array:
        return self.plant.accelerations_batch(q, qd, tau)

    def actuate(self, tau: Array) -> Array:
        return self.plant.actuate(tau)

    def measurement_noise(self) -> list[float] | None:
        return self.plant.measurement_noise()

    def reset(self) -> None:
        self.plant.reset()

    def describe(self) -> str:
        return self.plant.describe()
