"""Cost per control period of the sensing front end (observer, latency predictor), in a loop.

    python benchmarks/sensing.py              # 10 000 periods per row (10 s at 1 kHz)
    python benchmarks/sensing.py --steps 2000

The flat controller tracks the paper's plan on the exact plant of ``rrr`` at 1 kHz through
:class:`~passive_arm.controllers.sensing.Sensing`, the positions quantized by a 2^17-count
encoder and the torques delayed by the latency. Each row times, per period, the front end alone
(``estimate`` + ``sent``) and the front end with the controller's ``update``: median, 99th and
99.9th percentiles and maximum [us] of thread CPU time (what preemption on a shared machine adds
is left out), and the Pinocchio ABA calls per period. The last row is the
alternative the predictor replaces: the L periods integrated anew every period (4 L ABA calls).
Prints a markdown table; a loaded machine inflates the tails.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from passive_arm import REST_TO_REST, TRACKING_START, load_arm, make_controller, make_plant
from passive_arm.controllers.sensing import Sensing
from passive_arm.integrators import rk4_step
from passive_arm.tracking import initial_joints

H = 1e-3
STEP = 2.0 * math.pi / 2**17
ROWS = (("state", 0), ("positions", 0), ("state", 2), ("positions", 2), ("positions", 20))


def _full(sensing: Sensing) -> None:
    """Make ``sensing`` integrate its L periods anew at every estimate (the reference row)."""
    estimate = sensing.estimate

    def full(q: object, qd: object = None) -> tuple[list[float], list[float]]:
        estimate(q, qd)  # type: ignore[arg-type]
        p = sensing._x  # the estimate at t_k, before the prediction
        for tau in list(sensing._queue):
            p = sensing._step(p, tau, sensing._observer_disturbance())  # type: ignore[arg-type]
        return p[:3], p[3:]  # type: ignore[index]

    sensing.estimate = full  # type: ignore[method-assign]


def run(measurements: str, latency: int, steps: int, full: bool = False) -> dict[str, object]:
    """Time ``steps`` periods of the loop; percentiles [us] of the front end and of the period."""
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    plant, controller = make_plant(arm), make_controller(plan, "flat", period=H)
    sensing = Sensing(arm, H, measurements, latency, duration=plan.duration)
    if full:
        _full(sensing)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    x = [*q0.tolist(), *qd0.tolist()]
    sensing.reset(x[:3], x[3:])
    controller.reset(x[:3], x[3:])
    queue = [[0.0, 0.0]] * latency
    front, total = np.empty(steps), np.empty(steps)
    clock = time.thread_time_ns  # CPU time of this thread: preemption on a shared machine excluded
    for k in range(steps):
        q = [round(v / STEP) * STEP for v in x[:3]]
        qd = None if measurements == "positions" else x[3:]
        t0 = clock()
        q_hat, qd_hat = sensing.estimate(q, qd)
        t1 = clock()
        tau = controller.update(k * H + sensing.lead, q_hat, qd_hat)
        t2 = clock()
        sensing.sent(tau)
        t3 = clock()
        front[k], total[k] = (t1 - t0) + (t3 - t2), t3 - t0
        queue.append(tau.tolist())
        applied = queue.pop(0)

        def rates(t: float, s: list[float], a: list[float] = applied) -> list[float]:
            return [*s[3:], *plant.accelerations(s[:3], s[3:], a)]

        x = rk4_step(rates, k * H, x, H)
    calls = (0 if measurements == "state" else 4) + (4 if latency else 0)
    if full:
        calls += 4 * latency
    if measurements == "state" and latency:
        calls += 4  # the one-period model prediction the innovation is measured against
    return {"front": front / 1e3, "total": total / 1e3, "calls": calls}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000)
    args = parser.parse_args(argv)
    print("| measurements | L | ABA calls | front end median / p99 / p99.9 / max [us] | "
          "with flat update median / p99 / p99.9 / max [us] |")  # fmt: skip
    print("|---|---|---|---|---|")
    cases = [(m, L, False) for m, L in ROWS] + [("positions", 20, True)]
    for measurements, latency, full in cases:
        out = run(measurements, latency, args.steps, full)
        cells = []
        for key in ("front", "total"):
            values = np.asarray(out[key])
            p = np.percentile(values, [50, 99, 99.9])
            cells.append(f"{p[0]:.0f} / {p[1]:.0f} / {p[2]:.0f} / {values.max():.0f}")
        name = f"{measurements}{' (integrated anew)' if full else ''}"
        print(f"| {name} | {latency} | {out['calls']} | {cells[0]} | {cells[1]} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
