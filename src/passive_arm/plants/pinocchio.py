"""The default plant: Pinocchio's articulated-body algorithm (ABA) on the arm's model.

The model errors are a :class:`~passive_arm.plants.errors.PlantErrors` (masses, K, passive
damping, dry friction, rotor inertia), the friction added to what the URDF declares (applied
unless ``urdf_friction`` is False; D12). With plain numbers the plant integrates the perturbed
model itself. For a batch the mass scale, K scale and passive damping may instead be arrays with
one value per run; all runs then
share the nominal model and the per-run errors enter exactly through two facts
(docs/derivations.md, D8): scaling all inertias by s scales M(q) and h(q, qd) by s, and changing
only the passive link's rotational inertia by dI adds dI w w^T to M(q), where w = d(theta)/dq is
constant, without changing h.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from passive_arm.dynamics import default_threads
from passive_arm.exceptions import InvalidPlantError, PlantInputError
from passive_arm.model import Arm
from passive_arm.plants.base import Array, EnginePlant, checked_batch, finite
from passive_arm.plants.errors import NO_ERRORS, PlantErrors, perturbed


class PinocchioPlant(EnginePlant):
    """Forward dynamics by Pinocchio's ABA, the passive joint driven by its friction alone;
    ``threads`` for the batched calls (default: by the batch's size)."""

    ENGINE = "Pinocchio ABA"
    PER_RUN = True

    def __init__(
        self,
        arm: Arm,
        errors: PlantErrors = NO_ERRORS,
        *,
        threads: int | None = None,
        urdf_friction: bool = True,
    ) -> None:
        super().__init__(arm, errors, urdf_friction)
        arm, errors = self.nominal, self.errors
        self.threads = threads
        self.per_run = self._runs is not None
        if self.per_run:
            if any(errors.rotor_inertia):
                raise InvalidPlantError(
                    "rotor inertia is one value for all runs of a batch with per-run errors; "
                    "run plants with rotor inertia one by one"
                )
            self._arm = arm
        else:
            self._arm = perturbed(
                arm, float(errors.mass_scale), float(errors.K_scale), errors.rotor_inertia
            )
        self._inverse_scale = 1.0 / np.asarray(errors.mass_scale)[..., None]
        self._inertia_change: tuple[Array, Array] | None = None
        if self.per_run and np.any(np.asarray(errors.K_scale) != 1.0):
            J3 = arm.K * arm.m3 * arm.d3  # the passive link's inertia about its joint
            c = np.asarray((np.asarray(errors.K_scale) - 1.0) * J3, dtype=float)
            self._inertia_change = (c, np.array([t.omega for t in arm.twists]))
        self._data: pin.Data | None = None
        self._applied = np.zeros(3)
        self._pool: tuple[int, pin.ModelPool] | None = None

    def accelerations(
        self, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]
    ) -> list[float]:
        if self.per_run:
            raise InvalidPlantError(
                "this plant has one model error per run (array options): step it with "
                "accelerations_batch, or give plain numbers for a single run"
            )
        if self._data is None:
            self._data = self._arm.model.createData()
        try:
            q1, q2, q3 = q
            applied = self._applied  # the caller's torques written into one buffer: no new array
            tau1, tau2 = tau
            if self._friction is None:
                applied[0], applied[1] = tau1, tau2
            else:
                f1, f2, f3 = self._friction.torques_at(qd)
                applied[0], applied[1], applied[2] = tau1 + f1, tau2 + f2, f3
            velocity = np.array(qd, dtype=float)
            config = self._arm.configuration_of(q1, q2, q3)
            qdd: list[float] = pin.aba(
                self._arm.model, self._data, config, velocity, applied
            ).tolist()
        except (TypeError, ValueError):  # wrong lengths or not numbers; Pinocchio's size check
            raise PlantInputError(q, qd, tau) from None
        return finite(qdd, q, qd, tau)

    def accelerations_batch(self, q: Array, qd: Array, tau: Array) -> Array:
        q, qd, tau = checked_batch(q, qd, tau)
        if self._runs is not None and len(q) != self._runs:
            raise PlantInputError(q, qd, tau, batch=True, runs=self._runs)
        applied = np.empty((q.shape[0], 3))
        applied[:, :2] = tau
        applied[:, 2] = 0.0
        if self._friction is not None:
            applied += self._friction.torques(qd)
        if not self.per_run:
            return self._aba(q, qd, applied)
        applied *= self._inverse_scale
        a0 = self._aba(q, qd, applied)
        if self._inertia_change is None:
            return a0
        # M' = s (M + c w w^T), c = (k - 1)(I3 + m3 d3^2): Sherman-Morrison with u = M^-1 w
        c, w = self._inertia_change
        applied += w
        u = self._aba(q, qd, applied) - a0
        factor = c * (a0 @ w) / (1.0 + c * (u @ w))
        return np.asarray(a0 - factor[:, None] * u)

    def _aba(self, q: Array, qd: Array, tau: Array) -> Array:
        runs = q.shape[0]
        threads = default_threads(runs * 10) if self.threads is None else self.threads
        if self._pool is None or self._pool[0] != threads:
            self._pool = (threads, self._arm.model_pool(threads))
        config = self._arm.configuration(q).T
        out = pin.abaInParallel(threads, self._pool[1], config, qd.T, tau.T)
        return np.asarray(out).reshape(3, -1).T

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without Pinocchio's work buffers (made anew where the plant is unpickled)."""
        return {**self.__dict__, "_data": None, "_pool": None}
