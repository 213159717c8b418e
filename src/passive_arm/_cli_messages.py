"""What the command line says beyond a command's results: warnings in one line each, and what
to change when a run diverged."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from passive_arm import kinematics
from passive_arm.events import EventKind, Mode
from passive_arm.model import Arm
from passive_arm.results import TrackingResult


def one_line_warnings(command: str) -> Callable[..., str]:
    """Python's warning format for a command: one line, without the source line that Python
    prints under it (the toolkit's own, of no use to the user). A format, not a display, so that
    whoever records warnings (``warnings.catch_warnings(record=True)``, pytest) still gets them."""

    def line(message: Warning | str, category: type[Warning], *_where: object, **_: object) -> str:
        text = " ".join(str(message).split())
        return f"passive-arm {command}: warning: {text} ({category.__name__})\n"

    return line


def divergence_advice(result: TrackingResult, arm: Arm) -> str | None:
    """What a diverged run's user should change (None if it did not diverge). While tracking:
    the integration, the gains or the model error. While holding (after the plan or a
    singularity stop) neither step nor gains matter: the hold brakes the link-3 base gently
    (a = -2 v, the Guard's hold law), and a base still moving fast can carry the arm into its own
    singularity (the actuated Jacobian's determinant through zero), where no torque holds it."""
    diverged = [e for e in result.events if e.kind == EventKind.DIVERGED]
    if not diverged:
        return None
    when = diverged[0].time
    stops = [
        e
        for e in result.events
        if e.kind in (EventKind.SINGULARITY, EventKind.END_OF_PLAN) and e.time <= when
    ]
    if not stops or result.mode[-1] != Mode.HOLD:
        return (
            f"the run diverged at t = {when:.4g} s while tracking; try a smaller --dt, "
            "--integrator rk45, slower --poles (closer to 0), or a plant closer to the model"
        )
    stop = stops[-1]
    det = np.linalg.det(kinematics.jacobian(arm, result.q[:, :2]))
    flipped = np.flatnonzero(np.sign(det) != np.sign(det[0]))
    where = (
        f"the arm reached its own singularity at t = {result.t[flipped[0]]:.4g} s (the actuated "
        "Jacobian's determinant went through zero), where no torque holds it"
        if flipped.size
        else "the arm could not be held"
    )
    return (
        f"the run diverged at t = {when:.4g} s while holding, after {stop.kind} at t = "
        f"{stop.time:.4g} s: the hold brakes the link-3 base gently (a = -2 v), and before it "
        f"stopped {where}; the step and the poles are not the cause, the stop is: reduce the "
        "model error or the initial error, or use --controller robust (it re-plans instead of "
        "stopping)"
    )
