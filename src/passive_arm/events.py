"""What happens during a closed-loop run: controller modes and events, as enumerations.

Both are ``str`` enumerations, so ``event.kind == "singularity"`` holds and CSV or summary text
shows the plain names; :class:`Event` is shared by the controllers (mode changes), the safety
layer (limits a run met, the safe stop), the simulator and the plants (saturation, divergence).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class Mode(str, Enum):
    """What a controller is doing: tracking the plan, holding the arm (after the plan, or
    because its singularity guard acted), or bringing it to rest in joint space after tracking
    was given up (:mod:`~passive_arm.controllers.safe_stop`)."""

    TRACK = "track"
    HOLD = "hold"
    SAFE_STOP = "safe_stop"

    def __str__(self) -> str:
        return self.value

    __hash__ = str.__hash__  # equal to its value, in sets and dicts too

    @property
    def code(self) -> int:
        """The mode's index in :data:`MODES` (a run's modes are stored as these small ints)."""
        return MODES.index(self)


MODES: tuple[Mode, ...] = tuple(Mode)
"""Every mode, in the order of their codes."""


class EventKind(str, Enum):
    """The kinds of :class:`Event`."""

    END_OF_PLAN = "end_of_plan"
    SINGULARITY = "singularity"
    REPLAN = "replan"
    TORQUE_SATURATION = "torque_saturation"
    DIVERGED = "diverged"
    TORQUE_LIMIT = "torque_limit"
    TORQUE_RATE_LIMIT = "torque_rate_limit"
    POSITION_LIMIT = "position_limit"
    SPEED_LIMIT = "speed_limit"
    PASSIVE_SPEED_LIMIT = "passive_speed_limit"
    ARM_SINGULARITY = "arm_singularity"
    NON_FINITE_STATE = "non_finite_state"
    NON_FINITE_TORQUE = "non_finite_torque"
    CONTROLLER_ERROR = "controller_error"
    SAFE_STOP = "safe_stop"
    AT_REST = "at_rest"

    def __str__(self) -> str:
        return self.value

    __hash__ = str.__hash__  # equal to its value, in sets and dicts too


STOPS: frozenset[EventKind] = frozenset(
    {EventKind.SINGULARITY, EventKind.DIVERGED, EventKind.SAFE_STOP}
)
"""The events after which a run no longer tracks its plan."""


def outcome(events: tuple[Event, ...] | list[Event]) -> str:
    """How a run ended, from its events: ``"diverged"`` (its state blew up), ``"safe_stop"``
    (tracking given up, the arm braked to rest), ``"held"`` (given up and held without the
    safety layer) or ``"tracked"`` (to the end of the run)."""
    kinds = {e.kind for e in events}
    if EventKind.DIVERGED in kinds:
        return "diverged"
    if EventKind.SAFE_STOP in kinds:
        return "safe_stop"
    if kinds & STOPS:
        return "held"
    return "tracked"


@dataclass(frozen=True)
class Event:
    """Something that happened during a run: ``kind``; ``time`` [s]; ``detail`` a sentence for
    the user; for a limit the run met, the ``value`` found and the ``limit`` it met, in the unit
    the detail names (None otherwise); ``run`` the run of a batch it concerns (None: the one run,
    or every run)."""

    time: float
    kind: EventKind
    detail: str
    value: float | None = None
    limit: float | None = None
    run: int | None = None
