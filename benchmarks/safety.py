"""The safety layer on the runs that blow up without it: what it stops, how hard, how far.

    python benchmarks/safety.py              # every case, with and without the layer
    python benchmarks/safety.py --only sweep # the cases whose name contains "sweep"
    python benchmarks/safety.py --with-only  # with the layer only (half the time)
    python benchmarks/safety.py --brake      # the brake's time constant against the passive swing

The cases are those of the real-conditions findings and of the safety issue: the 12-plant sweep
(its run 2 the flat controller's hold into the arm singularity), two periods of latency (the
plant's ActuationDelay), Coulomb friction on the passive joint, encoder velocities, the UR5 with
passive damping, rotor inertia (the plant's errors). The encoder is a controller-side wrapper
here: positions quantized to 2^17 counts per turn and velocities by backward difference of them.
Each row: the first stop event without the layer and its peak torque; with it, what made it
give up and when, the peak applied torque against the limit, the largest joint speeds, the stop
distance predicted and travelled, and the state at the end (actuated speeds, inside the position
limits or not).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from passive_arm import (
    REST_TO_REST,
    TRACKING_START,
    load_arm,
    make_controller,
    make_plant,
    simulate,
)
from passive_arm.controllers import Brake, Controller, FlatController, SafeController, SafetyLimits
from passive_arm.events import EventKind
from passive_arm.flat import LinkState
from passive_arm.plants import Plant
from passive_arm.sweeps import initial_state, robustness_cases
from passive_arm.tasks import preset_task
from passive_arm.tracking import initial_joints
from passive_arm.trajectory import Plan

Array = np.ndarray


class Encoder(Controller):
    """``controller`` fed positions quantized to ``counts`` per turn and velocities by backward
    difference of them (optionally through a first-order low-pass of ``cutoff`` [Hz])."""

    kind = "encoder"

    def __init__(self, controller: Controller, counts: int, cutoff: float | None = None) -> None:
        super().__init__(controller.plan, controller.period)
        self.controller, self.step = controller, 2.0 * math.pi / counts
        self.events = controller.events
        h = controller.period
        self.gain = 1.0 if cutoff is None else h / (h + 1.0 / (2.0 * math.pi * cutoff))
        self._last: Array | None = None
        self._velocity = np.zeros(3)

    @property
    def mode(self) -> Any:
        return self.controller.mode

    @property
    def compensator(self) -> tuple[float, float] | None:
        return self.controller.compensator

    def _quantized(self, q: ArrayLike) -> Array:
        return np.round(np.asarray(q, dtype=float) / self.step) * self.step

    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        self._last = self._quantized(q)
        self._velocity = np.zeros(3)
        self.controller.reset(self._last, self._velocity)
        self.events = self.controller.events

    def update(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        measured = self._quantized(q)
        assert self._last is not None
        raw = (measured - self._last) / self.period
        self._velocity = self._velocity + self.gain * (raw - self._velocity)
        self._last = measured
        out = self.controller.update(t, measured, self._velocity)
        self.events = self.controller.events
        return out


@dataclasses.dataclass(frozen=True)
class Case:
    """A run: its name, plan, start, controller kind, plant, controller wrapper, horizon [s]."""

    name: str
    plan: Plan
    initial: LinkState
    kind: str
    plant: Plant
    wrap: Callable[[Controller], Controller] = lambda c: c
    t_end: float | None = None


def cases() -> list[Case]:
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    out: list[Case] = []
    for case in robustness_cases(12, seed=7, mass_error=0.05, K_error=0.02, friction_max=0.005,
                                 initial_error=0.02):  # fmt: skip
        plant = make_plant(arm, mass_scale=case.mass_scale, K_scale=case.K_scale,
                           passive_damping=case.friction)  # fmt: skip
        name = f"sweep seed 7, run {case.run}"
        if case.run == 2:  # the case: mass x1.0132, K x0.99947, damping 1.7e-4, 2 cm off
            name += " (the hold into q2 -> 0)"
        out.append(Case(name, plan, initial_state(plan, case), "flat", plant))
    for kind in ("robust", "flat"):
        out += [
            Case("2 periods of latency", plan, TRACKING_START, kind, make_plant(arm, delay=2)),
            Case("Coulomb 0.02 N m on the passive joint", plan, TRACKING_START, kind,
                 make_plant(arm, friction=(0.0, 0.0, 0.02))),
            Case("encoder 2^17, backward difference", plan, TRACKING_START, kind,
                 make_plant(arm), lambda c: Encoder(c, 2**17)),
            Case("encoder 2^17, 100 Hz low-pass", plan, TRACKING_START, kind, make_plant(arm),
                 lambda c: Encoder(c, 2**17, 100.0)),
            Case("rotor inertia 0.05 kg m^2", plan, TRACKING_START, kind,
                 make_plant(arm, rotor_inertia=0.05)),
        ]  # fmt: skip
    ur5 = load_arm("ur5")
    ur5_plan = preset_task(ur5).plan(ur5)
    for kind in ("robust", "flat"):
        out.append(
            Case("UR5, passive damping 0.001", ur5_plan, ur5_plan.start, kind,
                 make_plant(ur5, passive_damping=0.001)),
        )  # fmt: skip
    return out


def run(case: Case, safe: bool) -> dict[str, Any]:
    """One case's run, with or without the safety layer, and what it measured."""
    plan = case.plan
    q0, qd0 = initial_joints(plan, case.initial)
    inner = make_controller(plan, case.kind, 1e-3)
    layer = SafeController(inner) if safe else None
    controller = case.wrap(layer if layer is not None else inner)
    start = time.perf_counter()
    result = simulate(controller, q0, qd0, case.t_end or plan.duration, case.plant)
    wall = time.perf_counter() - start
    kinds = [e.kind for e in result.events]
    stops = [e for e in result.events if e.kind in (EventKind.SINGULARITY, EventKind.DIVERGED)]
    row: dict[str, Any] = {
        "case": case.name,
        "controller": case.kind,
        "safe": safe,
        "wall_s": wall,
        "diverged": EventKind.DIVERGED in kinds,
        "first_stop": f"{stops[0].kind} at {stops[0].time:.3f} s" if stops else "none",
        "peak_tau": np.abs(result.tau).max(axis=0).tolist(),
        "peak_qd": np.abs(result.qd).max(axis=0).tolist(),
        "cp_error_T": result.error_at(plan.duration),
    }
    if layer is None:
        return row
    limits = layer.limits
    arm = plan.arm
    row["torque_limit"] = list(limits.torque)
    row["over_limit"] = int(np.sum(np.abs(result.tau) > np.array(limits.torque) * (1 + 1e-12)))
    start_stop = layer.stop_start
    row["given_up"] = (
        "no" if start_stop is None else f"{start_stop.cause} at {start_stop.time:.3f} s"
    )
    final_speed = np.abs(result.qd[-1, :2])
    row["final_actuated_speed"] = final_speed.tolist()
    lower, upper = arm.lower_limits[:2], arm.upper_limits[:2]
    row["inside_limits"] = bool(np.all(result.q[:, :2] >= lower) & np.all(result.q[:, :2] <= upper))
    if start_stop is not None:
        k = int(np.searchsorted(result.t, start_stop.time - 1e-9))
        travelled = np.abs(result.q[:, :2] - result.q[k, :2])[k:].max(axis=0)
        row["predicted_stop"] = list(start_stop.distances)
        row["travelled"] = travelled.tolist()
        row["peak_qd3_after"] = float(np.abs(result.qd[k:, 2]).max())
        rest = [e.time for e in result.events if e.kind == EventKind.AT_REST]
        row["at_rest"] = f"{rest[0]:.3f} s" if rest else "no"
    return row


class Failing(FlatController):
    """The flat controller whose law returns NaN from ``after`` [s] on: a give-up on demand."""

    def __init__(self, plan: Plan, after: float) -> None:
        super().__init__(plan, 1e-3)
        self.after = after

    def update(self, t: float, q: ArrayLike, qd: ArrayLike) -> Array:
        tau = super().update(t, q, qd)
        return np.full(2, np.nan) if t >= self.after else tau


def brake_study(names: tuple[str, ...] = ("rrr", "panda", "ur5")) -> str:
    """The brake's time constant T against what it leaves the passive link: each arm tracks its
    plan (the paper's on rrr, the preset's demo task otherwise) on the exact plant and the law
    fails at mid-plan; per T, the stop distances, the passive speed at the end (its range over
    the last second: the swing left where gravity acts) and the time to rest."""
    lines = [
        "| arm | T [s] | stop distance q1, q2 [rad] | passive speed over the last second [rad/s] | "
        "at rest after [s] |",
        "|---|---|---|---|---|",
    ]
    for name in names:
        arm = load_arm(name)
        plan = REST_TO_REST.plan(arm) if name == "rrr" else preset_task(arm).plan(arm)
        after = plan.duration / 2
        q0, qd0 = initial_joints(plan, plan.start)
        limits = SafetyLimits.for_arm(arm)
        for T in (0.05, 0.1, 0.25, 0.5, 1.0):
            brake = Brake.for_arm(arm, limits.torque, time_constant=T)
            safe = SafeController(Failing(plan, after), limits, brake)
            result = simulate(safe, q0, qd0, after + 3.0 + 5.0 * T, make_plant(arm))
            k = int(np.searchsorted(result.t, after - 1e-9))
            travel = np.abs(result.q[k:, :2] - result.q[k, :2]).max(axis=0)
            tail = result.qd[-1000:, 2]
            rest = [e.time - after for e in result.events if e.kind == EventKind.AT_REST]
            lines.append(
                f"| {name} | {T:g} | {travel[0]:.3g}, {travel[1]:.3g} | "
                f"{tail.min():.3g} to {tail.max():.3g} | {rest[0]:.2f} |"
            )
            print(lines[-1], file=sys.stderr, flush=True)
    return "\n".join(lines) + "\n"


def markdown(rows: list[dict[str, Any]]) -> str:
    """The with-layer rows as a table, each beside the same case without the layer."""
    without = {(r["case"], r["controller"]): r for r in rows if not r["safe"]}
    lines = [
        "| case | controller | without the layer | with: given up | peak tau (limit) [N m] | "
        "peak qd1, qd2, qd3 [rad/s] | stop: predicted, travelled [rad] | at rest | "
        "end: actuated speeds [rad/s], within limits |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if not r["safe"]:
            continue
        old = without.get((r["case"], r["controller"]))
        before = "—" if old is None else (
            f"{old['first_stop']}, peak {max(old['peak_tau']):.3g}"
        )  # fmt: skip
        tau = ", ".join(f"{v:.4g}" for v in r["peak_tau"])
        limit = ", ".join(f"{v:g}" for v in r["torque_limit"])
        speeds = ", ".join(f"{v:.3g}" for v in r["peak_qd"])
        stop = "—"
        if "predicted_stop" in r:
            stop = " / ".join(
                f"{p:.3g}, {d:.3g}"
                for p, d in zip(r["predicted_stop"], r["travelled"], strict=True)
            )
        end = ", ".join(f"{v:.2g}" for v in r["final_actuated_speed"])
        lines.append(
            f"| {r['case']} | {r['controller']} | {before} | {r['given_up']} | {tau} ({limit}) | "
            f"{speeds} | {stop} | {r.get('at_rest', '—')} | {end}; "
            f"{'yes' if r['inside_limits'] else 'NO'} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="", help="run the cases whose name contains this")
    parser.add_argument("--with-only", action="store_true", help="skip the runs without it")
    parser.add_argument("--brake", action="store_true", help="the brake's time constant study")
    args = parser.parse_args(argv)
    if args.brake:
        print(brake_study())
        return 0
    rows = []
    for case in cases():
        if args.only not in case.name:
            continue
        for safe in (False, True) if not args.with_only else (True,):
            row = run(case, safe)
            print(row, file=sys.stderr, flush=True)
            rows.append(row)
    print(markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
