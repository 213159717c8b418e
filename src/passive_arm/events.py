"""What happens during a closed-loop run: controller modes and events, as enumerations.

Both are ``str`` enumerations, so ``event.kind == "singularity"`` holds and CSV or summary text
shows the plain names; :class:`Event` is shared by the controllers (mode changes) and the
simulator and plants (what the plant did: saturation, divergence).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class Mode(str, Enum):
    """What a controller is doing: tracking the plan, or holding the arm (after the plan, or
    because its singularity guard acted)."""

    TRACK = "track"
    HOLD = "hold"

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

    def __str__(self) -> str:
        return self.value

    __hash__ = str.__hash__  # equal to its value, in sets and dicts too


STOPS: frozenset[EventKind] = frozenset({EventKind.SINGULARITY, EventKind.DIVERGED})
"""The events after which a run no longer tracks its plan."""


@dataclass(frozen=True)
class Event:
    """Something that happened during a run: ``kind``; ``time`` [s]; ``detail`` a sentence for
    the user; ``run`` the run of a batch it concerns (None: the one run, or every run)."""

    time: float
    kind: EventKind
    detail: str
    run: int | None = None
