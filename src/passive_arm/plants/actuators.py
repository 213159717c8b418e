"""What a real arm's actuators add to a rigid-body engine, as plant wrappers.

Each wrapper changes the torques between the controller's command and the joints, once per
control period (:meth:`~passive_arm.plants.base.Plant.actuate`), in the order a drive chain
applies them: the command arrives ``periods`` late (:class:`ActuationDelay`), the motor responds
with a first-order lag (:class:`ActuatorLag`), adds noise (:class:`TorqueNoise`), saturates at
its limits (:class:`TorqueLimits`), and the world pushes the links (:class:`Pushes`, not clipped:
an external torque). :func:`~passive_arm.plants.make_plant` stacks them in that order. The ranges
follow RealAIGym's robustness benchmark (dfki-ric-underactuated-lab/double_pendulum), whose motor
model is u_out = k u + (1 - k) u_last + noise.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from passive_arm._numbers import real, whole
from passive_arm.events import Event, EventKind
from passive_arm.exceptions import InvalidPlantError, InvalidPlantOptionError, shown
from passive_arm.plants.base import Array, Plant, PlantWrapper
from passive_arm.plants.wrappers import check_seed


class TorqueLimits(PlantWrapper):
    """Actuated torques clipped at +-``limits`` (2,) [N m or N] before they reach the joints; the
    first clip is a ``torque_saturation`` event."""

    def __init__(self, plant: Plant, limits: Sequence[float]) -> None:
        super().__init__(plant)
        try:
            values = np.asarray(limits, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            values = np.full(1, np.nan)  # not numbers: refused below
        if values.shape != (2,) or not np.all(np.isfinite(values)) or np.any(values <= 0.0):
            raise InvalidPlantError(
                f"torque limits must be two positive numbers [N m or N], got {shown(limits)}"
            )
        self.limits = values
        self._saturated: dict[int | None, Event] = {}

    def actuate(self, tau: Array, t: float) -> Array:
        wanted = self.plant.actuate(tau, t)
        applied = np.asarray(np.clip(wanted, -self.limits, self.limits))
        if np.any(applied != wanted):
            clipped = np.any(applied != wanted, axis=-1)
            for run in [None] if clipped.ndim == 0 else np.flatnonzero(clipped).tolist():
                if run not in self._saturated:
                    row = wanted if run is None else wanted[run]
                    detail = f"torques {np.round(row, 3).tolist()} clipped to limits"
                    self._saturated[run] = Event(t, EventKind.TORQUE_SATURATION, detail, run=run)
        return applied

    def reset(self) -> None:
        super().reset()
        self._saturated = {}

    def events(self) -> list[Event]:
        return [*self.plant.events(), *self._saturated.values()]

    def describe(self) -> str:
        return f"{self.plant.describe()}, torques clipped at {np.round(self.limits, 3).tolist()}"


class _Stateful(PlantWrapper):
    """An actuator wrapper whose output depends on earlier commands: stepped once per period."""

    @property
    def stateless_actuators(self) -> bool:
        return False


class ActuationDelay(_Stateful):
    """The torque commanded at a period's start reaches the joints ``periods`` periods later (L
    whole control periods of latency, as measured on a bench); zero torque until the first command
    arrives."""

    def __init__(self, plant: Plant, periods: int) -> None:
        super().__init__(plant)
        number = whole(periods, 0)
        if number is None:
            raise InvalidPlantOptionError(
                "delay", periods, "a whole number >= 0 of control periods"
            )
        self.periods = number
        self._queue: deque[Array] = deque()

    def actuate(self, tau: Array, t: float) -> Array:
        if not self._queue:
            self._queue.extend([np.zeros_like(tau)] * self.periods)
        self._queue.append(tau)
        return self.plant.actuate(self._queue.popleft(), t)

    def reset(self) -> None:
        super().reset()
        self._queue.clear()

    def describe(self) -> str:
        return f"{self.plant.describe()}, torques {self.periods} periods late"


class ActuatorLag(_Stateful):
    """First-order motor response: the applied torque moves by ``response`` k of the way to the
    command each period, tau <- tau + k (tau_cmd - tau), from zero at the start. k = 1 is an
    ideal actuator, k < 1 a lag, 1 < k < 2 an overshoot (k = 2 does not settle)."""

    def __init__(self, plant: Plant, response: float) -> None:
        super().__init__(plant)
        k = real("the actuator response", response)
        if not (math.isfinite(k) and 0.0 < k <= 2.0):
            raise InvalidPlantOptionError("actuator response", response, "a number in (0, 2]")
        self.response = k
        self._applied: Array | None = None

    def actuate(self, tau: Array, t: float) -> Array:
        previous = np.zeros_like(tau) if self._applied is None else self._applied
        self._applied = previous + self.response * (tau - previous)
        return self.plant.actuate(self._applied, t)

    def reset(self) -> None:
        super().reset()
        self._applied = None

    def describe(self) -> str:
        return f"{self.plant.describe()}, actuator response {self.response:g}"


class TorqueNoise(_Stateful):
    """Gaussian noise of standard deviation ``std`` [N m or N] on each actuated torque, drawn once
    per period from a generator seeded with ``seed`` at every reset."""

    def __init__(self, plant: Plant, std: float, seed: int = 0) -> None:
        super().__init__(plant)
        sigma = real("the torque noise", std, "N m")
        if not (math.isfinite(sigma) and sigma >= 0.0):
            raise InvalidPlantOptionError("torque noise", std, "a standard deviation >= 0 [N m]")
        self.std, self.seed = sigma, check_seed(seed)
        self._rng = np.random.default_rng(self.seed)

    def actuate(self, tau: Array, t: float) -> Array:
        noisy = tau + self.std * self._rng.normal(0.0, 1.0, np.shape(tau))
        return self.plant.actuate(noisy, t)

    def reset(self) -> None:
        super().reset()
        self._rng = np.random.default_rng(self.seed)

    def describe(self) -> str:
        return f"{self.plant.describe()}, torque noise {self.std:g}"


@dataclass(frozen=True)
class Push:
    """A torque pulse of ``torque`` [N m or N] on actuated joint ``joint`` (1 or 2) from
    ``start`` [s] for ``duration`` [s]."""

    start: float
    duration: float
    joint: int
    torque: float

    def __post_init__(self) -> None:
        start, duration = real("push start", self.start, "s"), real("push duration", self.duration)
        torque = real("push torque", self.torque, "N m")
        if not (math.isfinite(start) and start >= 0.0 and math.isfinite(duration) and duration > 0):
            raise InvalidPlantOptionError(
                "push", self, "a start >= 0 and a duration > 0 [s], both finite"
            )
        if self.joint not in (1, 2) or not math.isfinite(torque):
            raise InvalidPlantOptionError("push", self, "joint 1 or 2 and a finite torque")


class Pushes(PlantWrapper):
    """External torque pulses (:class:`Push`) added to what the actuators apply; a push acts over
    the control periods that start within it."""

    def __init__(self, plant: Plant, pushes: Sequence[Push]) -> None:
        super().__init__(plant)
        if isinstance(pushes, Push) or not all(isinstance(p, Push) for p in pushes):
            raise InvalidPlantOptionError("pushes", pushes, "a sequence of Push")
        self.pushes = tuple(pushes)

    def actuate(self, tau: Array, t: float) -> Array:
        applied = self.plant.actuate(tau, t)
        extra = [0.0, 0.0]
        for push in self.pushes:
            if push.start <= t < push.start + push.duration:
                extra[push.joint - 1] += push.torque
        return applied + np.array(extra) if any(extra) else applied

    @property
    def stateless_actuators(self) -> bool:
        return False  # the pushes depend on the time of the call

    def describe(self) -> str:
        return f"{self.plant.describe()}, {len(self.pushes)} pushes"
