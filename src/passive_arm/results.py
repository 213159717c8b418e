"""What a closed-loop run records: :class:`TrackingResult`, one run or a batch of them.

A result holds the true joint states, the applied torques, the controller's mode and the channels
its kind declares (e.g. gamma, xi, eta for the flat family) at every integration step, the CP of
the controller's model and the plan's, and the events. A batch's arrays have a leading run axis
and its events are one tuple per run; :meth:`TrackingResult.run` takes one run out.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from passive_arm import kinematics
from passive_arm.events import MODES, Event
from passive_arm.exceptions import InvalidTypeError, UnknownChoiceError
from passive_arm.export import write_csv

if TYPE_CHECKING:
    from passive_arm.controllers.base import Controller
    from passive_arm.plants import Plant

Array = NDArray[np.float64]

DIVERGED_RATE = 1e4
"""Joint speed [rad/s or m/s] beyond which a run is stopped as diverged."""

BASE_COLUMNS: tuple[str, ...] = (
    "t", "q1", "q2", "q3", "qd1", "qd2", "qd3", "tau1", "tau2",
    "cp_x", "cp_y", "cp_x_ref", "cp_y_ref",
)  # fmt: skip
"""The columns every tracking CSV starts with, SI units and radians; the controller's channels
follow (gamma, xi, eta for the flat and robust controllers)."""

_MODE_NAMES = np.array([str(m) for m in MODES])


@dataclass(frozen=True)
class TrackingResult:
    """A closed-loop run, sampled at every integration step (B runs: a leading run axis).

    ``t`` (N,) [s]; ``q``, ``qd`` (N, 3) joint coordinates and velocities (true, not measured);
    ``tau`` (N, 2) the torques the actuators applied; ``cp`` (N, 2) the CP of the controller's
    model (its K) at the true joints, which is what the plan and its goal are stated in, and
    ``cp_reference`` (N, 2) the plan's CP; ``modes`` (N,) the controller's mode codes (``mode``
    by name); ``channels`` what the controller's kind records (name -> (N,)); ``events`` in time
    order (a tuple per run for a batch). A run that diverged has NaN after it blew up.
    """

    t: Array
    q: Array
    qd: Array
    tau: Array
    cp: Array
    cp_reference: Array
    modes: NDArray[np.int8] = field(repr=False)
    events: tuple[Any, ...]
    channels: Mapping[str, Array] = field(default_factory=dict, repr=False)

    @property
    def runs(self) -> int | None:
        """The number of runs of a batch (None for one run)."""
        return None if self.q.ndim == 2 else int(self.q.shape[0])

    @property
    def mode(self) -> NDArray[np.str_]:
        """The controller's mode at each step, by name (``"track"``, ``"hold"``)."""
        return np.asarray(_MODE_NAMES[self.modes])

    @property
    def cp_error(self) -> Array:
        """Desired minus actual CP position (..., N, 2) [m]."""
        return np.asarray(self.cp_reference - self.cp)

    def error_at(self, time: float) -> Any:
        """|CP error| [m] at the output step nearest to ``time`` [s] (one per run of a batch)."""
        k = int(np.argmin(np.abs(self.t - time)))
        norm = np.linalg.norm(self.cp_error[..., k, :], axis=-1)
        return float(norm) if self.runs is None else np.asarray(norm)

    def channel(self, name: str) -> Array:
        """A recorded channel (..., N), refused with the channels there are if it is not one."""
        if name not in self.channels:
            raise UnknownChoiceError("channel", name, tuple(self.channels))
        return self.channels[name]

    def run(self, b: int) -> TrackingResult:
        """Run ``b`` of a batch as a result of its own."""
        if self.runs is None:
            raise InvalidTypeError("result", self, "a batch's result", "this is one run already")
        return TrackingResult(
            self.t, self.q[b], self.qd[b], self.tau[b], self.cp[b], self.cp_reference,
            self.modes[b], self.events[b], {k: v[b] for k, v in self.channels.items()},
        )  # fmt: skip

    @property
    def columns(self) -> tuple[str, ...]:
        """The CSV columns: :data:`BASE_COLUMNS`, then the channels."""
        return (*BASE_COLUMNS, *self.channels)

    def table(self) -> Array:
        """The columns of :attr:`columns` as an array (N, columns) (one run)."""
        if self.runs is not None:
            raise InvalidTypeError("result", self, "one run", "take one with result.run(b)")
        columns = [self.t, self.q, self.qd, self.tau, self.cp, self.cp_reference]
        return np.column_stack([*columns, *self.channels.values()])

    def write_csv(self, path: str | Path) -> Path:
        """Write the run as CSV with the columns of :attr:`columns` (atomically; ``"-"`` for
        standard output)."""
        return write_csv(path, self.columns, self.table())


class Recorder:
    """The arrays a run (or B runs) is recorded into, step by step, and the result made of them."""

    def __init__(
        self,
        plant: Plant,
        controller: Controller,
        steps: int,
        runs: int | None,
        progress: Callable[[float], None] | None,
    ) -> None:
        self.plant, self.controller, self.steps, self.progress = plant, controller, steps, progress
        lead = () if runs is None else (runs,)
        self.states = np.empty((steps + 1, *lead, 6))
        self.applied = np.empty((steps + 1, *lead, 2))
        self.mode_codes = np.empty((steps + 1, *lead), dtype=np.int8)
        self.recorded = np.empty((steps + 1, len(controller.channels), *lead))
        self.events: list[Event] = []
        self.count = 0

    def store(self, k: int, state: Any, tau: Any, mode: Any, channels: Any) -> bool:
        """Store step k; False once the last step is stored."""
        self.states[k] = state
        self.applied[k] = tau
        self.mode_codes[k] = mode
        if channels:
            self.recorded[k] = channels
        self.count = k + 1
        if k == self.steps:
            return False
        if self.progress is not None and k % max(1, self.steps // 100) == 0:
            self.progress(k / self.steps)
        return True

    def finish(self, dt: float, events: tuple[Any, ...]) -> TrackingResult:
        if self.progress is not None:
            self.progress(1.0)
        count = self.count
        t = np.arange(count, dtype=np.float64) * dt
        states = np.moveaxis(self.states[:count], 0, -2)
        q, qd = states[..., :3], states[..., 3:6]
        plan = self.controller.plan
        arm = plan.arm  # the controller's model: its CP is the one the plan and the goal name
        recorded = np.moveaxis(self.recorded[:count], 0, -1)  # (channels, ..., N)
        return TrackingResult(
            t=t,
            q=q,
            qd=qd,
            tau=np.moveaxis(self.applied[:count], 0, -2),
            cp=kinematics.cp_position(arm, q),
            cp_reference=plan.flat(np.minimum(t, plan.duration))[:, 0],
            modes=np.moveaxis(self.mode_codes[:count], 0, -1),
            events=events,
            channels=dict(zip(self.controller.channels, recorded, strict=True)),
        )


def stack(results: Sequence[TrackingResult], steps: int) -> TrackingResult:
    """The runs of ``results`` (one run each) as one batch of ``steps`` steps; a run that
    stopped early (it diverged) is padded with NaN and its last mode."""

    def padded(array: Array, fill: float = math.nan) -> Array:
        out = np.full((steps, *array.shape[1:]), fill, dtype=array.dtype)
        out[: len(array)] = array
        if len(array) < steps and not math.isnan(fill):
            out[len(array) :] = array[-1]
        return out

    first = max(results, key=lambda r: len(r.t))
    return TrackingResult(
        t=first.t,
        q=np.stack([padded(r.q) for r in results]),
        qd=np.stack([padded(r.qd) for r in results]),
        tau=np.stack([padded(r.tau) for r in results]),
        cp=np.stack([padded(r.cp) for r in results]),
        cp_reference=first.cp_reference,
        modes=np.stack([padded(r.modes.astype(float), 0.0).astype(np.int8) for r in results]),
        events=tuple(r.events for r in results),
        channels={
            name: np.stack([padded(r.channels[name]) for r in results]) for name in first.channels
        },
    )
