"""A second engine: MuJoCo's forward dynamics on an MJCF built from the arm's Pinocchio model.

It answers the same questions as :class:`~passive_arm.plants.pinocchio.PinocchioPlant` with an
independent rigid-body code, so a controller tuned on Pinocchio can be checked on another
simulator. The MJCF (:func:`~passive_arm.plants.mjcf.mjcf`) has no contacts or limits, and the
plant only calls ``mj_forward``: MuJoCo's integrator and time step play no part, the simulation
loops integrate. Model errors are plain numbers here (one model per plant); for one error per run
use the Pinocchio plant.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from contextlib import suppress
from typing import Any

import numpy as np

from passive_arm.exceptions import (
    InvalidPlantError,
    MissingExtraError,
    NonFiniteStateError,
    PlantInputError,
)
from passive_arm.model import Arm
from passive_arm.plants.base import Array, EnginePlant, checked_batch, finite
from passive_arm.plants.errors import NO_ERRORS, PlantErrors, perturbed
from passive_arm.plants.mjcf import mjcf

try:
    import mujoco
except ImportError as error:  # pragma: no cover - depends on the environment
    raise MissingExtraError("the MuJoCo plant", "mujoco", "mujoco") from error


class MuJoCoPlant(EnginePlant):
    """Forward dynamics by MuJoCo, the passive joint driven by its friction alone.

    The errors (:class:`~passive_arm.plants.errors.PlantErrors`, plain numbers here) are those of
    the Pinocchio plant: the MJCF is built from the perturbed model (masses, K, rotor inertia as
    armature), and the friction law (the URDF's with the errors' passive damping and dry
    friction, applied unless ``urdf_friction`` is False) is the same (D12).
    """

    ENGINE = "MuJoCo"

    def __init__(
        self, arm: Arm, errors: PlantErrors = NO_ERRORS, *, urdf_friction: bool = True
    ) -> None:
        super().__init__(arm, errors, urdf_friction)
        e = (
            self.errors
        )  # plain numbers (EnginePlant refused arrays); InvalidScaleError if unphysical
        self._arm = perturbed(self.nominal, float(e.mass_scale), float(e.K_scale), e.rotor_inertia)
        self.mjcf = mjcf(self._arm)
        self._model: Any = None
        self._data: Any = None
        self._compile()

    def accelerations(
        self, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]
    ) -> list[float]:
        if self._data is None:
            self._compile()
        model, data = self._model, self._data
        try:
            tau1, tau2 = tau
            data.qpos[:] = _three(q)
            data.qvel[:] = _three(qd)
            if self._friction is None:
                data.qfrc_applied[:] = (tau1, tau2, 0.0)
            else:
                f1, f2, f3 = self._friction.torques_at(qd)
                data.qfrc_applied[:] = (tau1 + f1, tau2 + f2, f3)
        except (TypeError, ValueError):
            raise PlantInputError(q, qd, tau) from None
        if not math.isfinite(float(np.sum(data.qpos) + np.sum(data.qvel) + tau1 + tau2)):
            raise NonFiniteStateError(q, qd, tau)  # MuJoCo would reset the state and go on
        mujoco.mj_forward(model, data)
        return finite(data.qacc.tolist(), q, qd, tau)

    def accelerations_batch(self, q: Array, qd: Array, tau: Array) -> Array:
        q, qd, tau = checked_batch(q, qd, tau)
        out = np.full(q.shape, np.nan)  # a run whose values are not finite keeps its NaN row
        for k, row in enumerate(zip(q.tolist(), qd.tolist(), tau.tolist(), strict=True)):
            with suppress(NonFiniteStateError):
                out[k] = self.accelerations(*row)
        return out

    def _compile(self) -> None:
        try:
            self._model = mujoco.MjModel.from_xml_string(self.mjcf)
        except ValueError as error:
            reason = str(error).strip().replace("\n", " ")
            raise InvalidPlantError(
                f"MuJoCo cannot compile the model of '{self._arm.name}': {reason}; "
                "fix the URDF's <inertial> or use the Pinocchio plant"
            ) from None
        self._data = mujoco.MjData(self._model)

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without MuJoCo's model and data (compiled anew where the plant is unpickled)."""
        return {**self.__dict__, "_model": None, "_data": None}


def _three(values: Sequence[float]) -> tuple[float, float, float]:
    """Three joint values as a tuple (ValueError otherwise: MuJoCo would broadcast one value)."""
    a, b, c = values
    return a, b, c
