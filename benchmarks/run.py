"""Benchmarks of passive-arm, measured side by side in one process on the same inputs.

    python benchmarks/run.py            # full run, rewrites benchmarks/README.md and results.json
    python benchmarks/run.py --quick    # smoke run (small sizes), prints only
    python benchmarks/run.py --deadline # the controllers' update times alone (about a minute)

Every table gives the median over repeats of microseconds per sample (or per call) and ratios to a
reference row of the same table: only ratios are stable on a noisy machine.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import itertools
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from passive_arm import (  # noqa: E402
    REST_TO_REST,
    TRACKING_START,
    Arm,
    inverse_dynamics,
    load_arm,
    make_controller,
    make_plant,
    plan_motion,
    simulate,
    track,
)
from passive_arm.controllers import (  # noqa: E402
    CONTROLLERS,
    Controller,
    FlatController,
    LinkMeasurement,
    flat_law,
)
from passive_arm.flat import cp_derivatives, gamma  # noqa: E402
from passive_arm.linearization import measure, partial_linearization  # noqa: E402
from passive_arm.plants import PinocchioPlant, PlantErrors  # noqa: E402
from passive_arm.simulation import simulate_batch  # noqa: E402
from passive_arm.tracking import initial_joints  # noqa: E402

Row = dict[str, object]


def median_seconds(runs: dict[str, Callable[[], object]], repeats: int) -> dict[str, float]:
    """Median wall time [s] of each ``run()`` over ``repeats`` rounds, after one warm-up call.

    Every round calls every run once, in turn, so that a burst of load on the machine slows all
    of them alike and the ratios between them hold.
    """
    for run in runs.values():
        run()
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            start = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - start)
    return {name: statistics.median(values) for name, values in times.items()}


def torque_table(n: int, repeats: int) -> tuple[list[Row], dict[str, float]]:
    """Torques along the paper's rest-to-rest plan for n samples, every method on the same input."""
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    times = plan.times(n)
    joints = plan.joints(times)
    q, qd, qdd = joints.q, joints.qd, joints.qdd
    config = arm.configuration(q)
    model, data = arm.model, arm.model.createData()
    reference = inverse_dynamics(arm, q, qd, qdd)
    checks: dict[str, float] = {}

    def rnea_loop() -> np.ndarray:
        return np.array(
            [pin.rnea(model, data, c, v, a) for c, v, a in zip(config, qd, qdd, strict=True)]
        )

    def crba_loop() -> np.ndarray:
        out = np.empty((n, 3))
        for k in range(n):
            M = pin.crba(model, data, config[k])
            M = np.triu(M) + np.triu(M, 1).T
            out[k] = M @ qdd[k] + pin.nonLinearEffects(model, data, config[k], qd[k])
        return out

    pools = {threads: pin.ModelPool(model, threads) for threads in (1, 2)}
    Q, V, A = config.T, qd.T, qdd.T

    def batched(threads: int) -> Callable[[], np.ndarray]:
        return lambda: np.asarray(pin.rneaInParallel(threads, pools[threads], Q, V, A)).T

    methods: list[tuple[str, Callable[[], np.ndarray]]] = [
        ("Pinocchio rnea, Python loop", rnea_loop),
        ("Pinocchio crba + nonLinearEffects, Python loop", crba_loop),
        ("Pinocchio rneaInParallel, 1 thread", batched(1)),
        ("Pinocchio rneaInParallel, 2 threads", batched(2)),
        ("passive_arm.inverse_dynamics (batched RNEA)", lambda: inverse_dynamics(arm, q, qd, qdd)),
    ]
    try:
        import mujoco

        from passive_arm.plants.mjcf import mjcf

        mj_model = mujoco.MjModel.from_xml_string(mjcf(arm))
        mj_data = mujoco.MjData(mj_model)

        def mujoco_loop() -> np.ndarray:
            out = np.empty((n, 3))
            for k in range(n):
                mj_data.qpos[:] = q[k]
                mj_data.qvel[:] = qd[k]
                mj_data.qacc[:] = qdd[k]
                mujoco.mj_inverse(mj_model, mj_data)
                out[k] = mj_data.qfrc_inverse
            return out

        methods.append(("MuJoCo mj_inverse, Python loop", mujoco_loop))
    except ImportError:
        print("MuJoCo not installed (pip install -e '.[bench]'): its row is left out")
    try:
        from closed_form import inverse_dynamics as closed
        from closed_form import parameters

        p = parameters(arm)
        methods.append(("closed form, numba (the limit)", lambda: closed(p, q, qd, qdd)))
    except ImportError:
        print("numba not installed (pip install -e '.[bench]'): the limit row is left out")
    methods.append(
        ("end to end: plan.sample (flat maps, IK, RNEA)", lambda: plan.sample(times).tau)
    )

    for name, method in methods:
        checks[name] = float(np.max(np.abs(np.asarray(method()) - reference)))
    seconds = median_seconds(dict(methods), repeats)
    rows: list[Row] = [
        {"method": name, "us_per_sample": 1e6 * seconds[name] / n} for name, _ in methods
    ]
    return rows, checks


def control_table(repeats: int) -> list[Row]:
    """One evaluation of the tracking controller and its parts, at a state near the plan."""
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    q = plan.joints([1.0]).q[0] + 0.01
    qd = plan.joints([1.0]).qd[0]
    stepped = FlatController(plan, 1e-3)
    stepped.reset(q, qd)
    clock = (1.0 + 1e-3 * k for k in itertools.count())  # the controller's clock advances
    tvlqr_clock = (1.0 + 1e-3 * k for k in itertools.count())
    tvlqr = make_controller(plan, "tvlqr", 1e-3)
    tvlqr.reset(q, qd)
    data = arm.model.createData()
    values = measure(arm, q, qd, data)
    x, y, theta, xd, yd, thetad = (
        values.x,
        values.y,
        values.theta,
        values.xd,
        values.yd,
        values.thetad,
    )
    c, s = math.cos(theta), math.sin(theta)
    desired = plan.flat_at(1.0).T.tolist()
    link = LinkMeasurement(x, y, c, s, xd, yd, thetad)
    g = gamma(-0.1, thetad, arm.K)
    law = flat_law(stepped.gains, desired, link, -0.1, 0.0, g, arm.K, (0.0, 0.0))
    ax, ay = law.ax, law.ay
    calls = 2000
    parts: list[tuple[str, Callable[[], object]]] = [
        (
            "make_controller('flat').update, the real-loop interface",
            lambda: (stepped.set_law_state([-0.1, 0.0]), stepped.update(next(clock), q, qd)),
        ),
        (
            "make_controller('tvlqr').update, for comparison",
            lambda: tvlqr.update(next(tvlqr_clock), q, qd),
        ),
        (
            "Pinocchio: computeAllTerms, frame quantities in the plane",
            lambda: measure(arm, q, qd, data),
        ),
        (
            "flat outputs, eqs. (4), (5), (8), (11)",
            lambda: cp_derivatives(x, y, c, s, xd, yd, thetad, -0.1, 0.0, arm.K),
        ),
        ("reference: plan.flat_at", lambda: plan.flat_at(1.0)),
        (
            "the law: eq. (14), inversion (12)",
            lambda: flat_law(stepped.gains, desired, link, -0.1, 0.0, g, arm.K, (0.0, 0.0)),
        ),
        ("partial linearization: torques", lambda: partial_linearization(values, ax, ay)),
    ]
    seconds = median_seconds(
        {name: lambda part=part: [part() for _ in range(calls)] for name, part in parts}, repeats
    )
    return [{"part": name, "us_per_call": 1e6 * seconds[name] / calls} for name, _ in parts]


class _TimedUpdate:
    """A controller's update method, timed call by call: wall time and the calling thread's CPU
    time (which a loaded machine inflates less). Each call is paced to start ``period`` [s]
    after the last one began, as a hardware loop at that rate calls it: the simulation alone
    runs faster than real time, and a re-planning worker would then get fewer milliseconds
    between a request and its adoption than on the arm."""

    def __init__(self, update: Callable[..., np.ndarray], period: float) -> None:
        self.update, self.period = update, period
        self.calls: list[float] = []
        self.cpu: list[float] = []
        self._next: float | None = None

    def __call__(self, *args: object) -> np.ndarray:
        now = time.perf_counter()
        if self._next is not None:
            while now < self._next:  # spun, as a real-time loop waits: a sleep gives the core
                now = time.perf_counter()  # away and the next call starts with cold caches
        begin, cpu = time.perf_counter(), time.thread_time()
        self._next = begin + self.period
        out = self.update(*args)
        self.cpu.append(time.thread_time() - cpu)
        self.calls.append(time.perf_counter() - begin)
        return out


DEADLINE_S = 1e-3
"""The control period whose deadline every update must meet (1 kHz)."""
WORKER_OPTIONS = {"replan_delay": 10, "replan_worker": True}
"""The robust controller with its periodic re-plans in a worker process, adopted 10 periods
after their request (a re-plan takes 3 to 7 ms here)."""


def controllers_table(t_end: float, search: bool = True) -> list[Row]:
    """Each controller kind on the paper's tracking case (1 kHz, RK4 at 1 ms, plant with mass
    x 1.1, the safety layer on): the time to build it (TVLQR gains, the robust controller's first
    plan) and the time of its update calls over the run, re-plans included: mean, median, 99th
    and 99.9th percentiles and the largest, and how many took longer than the 1 ms deadline
    (wall time; thread CPU time beside it). Each run starts with the objects made so far frozen
    out of the garbage collector's scans (``gc.freeze``): without it, the collection of the
    oldest generation that falls in a 10 s run scans every object Pinocchio and the imports made
    and took 27 ms inside one update call (measured). The robust controller also with its periodic
    re-plans in a worker process (:data:`WORKER_OPTIONS`; its build includes the worker's start
    and the first plan, not the compensator's optimization, whose values it takes from the
    first)."""
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    plant = make_plant(arm, mass_scale=1.1)
    rows: list[Row] = []
    cases: list[tuple[str, str, dict[str, object]]] = [(kind, kind, {}) for kind in CONTROLLERS]
    if not search:  # --quick: the robust controller without its compensator search
        cases = [
            (k, label, {"compensator": "plan"} if k == "robust" else o) for k, label, o in cases
        ]
    cases.append(("robust", "robust, re-plans in a worker", WORKER_OPTIONS))
    pinned = _pin_to_one_core()
    boundary = None
    for kind, label, options in cases:
        start = time.perf_counter()
        if options and boundary is not None:  # the compensator values found already
            options = {**options, "compensator": boundary}
        controller = make_controller(plan, kind, 1e-3, **options)
        boundary = getattr(controller, "boundary", boundary)
        if options:
            controller.reset(q0, qd0)  # starts the worker process (once) before the timed run
        built = time.perf_counter() - start
        timed = _TimedUpdate(controller.update, DEADLINE_S)
        controller.update = timed  # type: ignore[method-assign]  # the timing wrapper
        gc.collect()
        gc.freeze()  # as a real-time loop does after its setup (README: the deadline)
        try:
            simulate(controller, q0, qd0, t_end, plant)
        finally:
            gc.unfreeze()
        controller.close()
        wall, cpu = np.array(timed.calls), np.array(timed.cpu)
        rows.append(
            {
                "kind": label,
                "build_s": built,
                "update_mean_us": 1e6 * float(wall.mean()),
                "update_median_us": 1e6 * float(np.median(wall)),
                "p99_us": 1e6 * float(np.percentile(wall, 99)),
                "p999_us": 1e6 * float(np.percentile(wall, 99.9)),
                "max_us": 1e6 * float(wall.max()),
                "over_deadline": int(np.sum(wall > DEADLINE_S)),
                "cpu_p999_us": 1e6 * float(np.percentile(cpu, 99.9)),
                "cpu_max_us": 1e6 * float(cpu.max()),
                "calls": int(wall.size),
            }
        )
    if pinned is not None:
        os.sched_setaffinity(0, pinned)
    return rows


def _pin_to_one_core() -> set[int] | None:
    """Pin this process to its first allowed core, as a control loop is (the re-planning worker
    then runs on the others); the affinity it had, None where it cannot be set or one core is
    all there is."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    allowed = os.sched_getaffinity(0)
    if len(allowed) < 2:
        return None
    os.sched_setaffinity(0, {min(allowed)})
    return allowed


SAFETY_GOAL_US = 10.0
"""The safety layer may cost at most this per update [µs] on a quiet machine."""


def safety_table(repeats: int) -> list[Row]:
    """The safety layer's cost per update: the flat and TVLQR controllers without it and with
    it (the default), at one state near the plan (the flat compensator set back before each
    call, the clock stepped a period a call), timed in interleaved rounds; the layer's cost is
    the difference, and its monitor's two checks alone are a row of their own."""
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    q = (plan.joints([1.0]).q[0] + 0.01).tolist()
    qd = plan.joints([1.0]).qd[0].tolist()
    calls = 2000
    runs: dict[str, Callable[[], object]] = {}
    for kind in ("flat", "tvlqr"):
        bare, safe = make_controller(plan, kind, 1e-3, safety=False), make_controller(plan, kind)
        bare.reset(q, qd)
        safe.reset(q, qd)
        for name, controller in ((kind, bare), (f"{kind} + safety", safe)):
            set_back = getattr(controller, "set_law_state", lambda z: None)
            clock = (1.0 + 1e-3 * k for k in itertools.count())

            def call(
                c: Controller = controller, back: Callable[..., None] = set_back, times=clock
            ) -> None:
                back([-0.1, 0.0])
                c.update(next(times), q, qd)

            runs[name] = call
        monitor = safe.safety.monitor  # type: ignore[union-attr]
        tau1, tau2 = safe.evaluate(1.0, q, qd).tolist()
        runs[f"{kind}: the monitor's checks alone"] = lambda m=monitor, a=tau1, b=tau2: (
            m.state(q, qd),
            m.command(a, b),
        )
    seconds = median_seconds(
        {name: lambda run=run: [run() for _ in range(calls)] for name, run in runs.items()}, repeats
    )
    return [{"case": name, "us_per_call": 1e6 * seconds[name] / calls} for name in runs]


def pd_reference_loop(arm: Arm, t_end: float, dt: float = 1e-3) -> None:
    """The issue's reference point: a Python RK4 loop over pin.aba with a plain PD law."""
    model, data = arm.model, arm.model.createData()
    q, qd, goal = np.zeros(3), np.zeros(3), np.array([1.0, 0.5, 0.0])
    for _ in range(round(t_end / dt)):
        tau = np.r_[(-50.0 * (q - goal) - 10.0 * qd)[:2], 0.0]

        def accel(qq: np.ndarray, vv: np.ndarray, tau: np.ndarray = tau) -> np.ndarray:
            return np.asarray(pin.aba(model, data, arm.configuration(qq), vv, tau))

        a1 = accel(q, qd)
        v2 = qd + dt / 2 * a1
        a2 = accel(q + dt / 2 * qd, v2)
        v3 = qd + dt / 2 * a2
        a3 = accel(q + dt / 2 * v2, v3)
        v4 = qd + dt * a3
        a4 = accel(q + dt * v3, v4)
        q = q + dt / 6 * (qd + 2 * v2 + 2 * v3 + v4)
        qd = qd + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)


def batched_calls_alone(arm: Arm, runs: int, threads: int, t_end: float, dt: float = 1e-3) -> None:
    """The batch's floor: per step only its Pinocchio calls (4 abaInParallel for the RK4 stages,
    1 rneaInParallel over 2B samples for the torques), on fixed inputs."""
    rng = np.random.default_rng(0)
    config = arm.configuration(rng.normal(size=(runs, 3))).T
    v, tau = rng.normal(size=(runs, 3)).T, rng.normal(size=(runs, 3)).T
    config2, v2, a2 = np.hstack([config, config]), np.hstack([v, v]), np.hstack([tau, tau])
    pool = arm.model_pool(threads)
    for _ in range(round(t_end / dt)):
        for _ in range(4):
            pin.abaInParallel(threads, pool, config, v, tau)
        pin.rneaInParallel(threads, pool, config2, v2, a2)


def simulation_table(t_end: float, batch: int) -> list[Row]:
    """Real-time factor of the paper's tracking case: controller at 1 kHz, RK4 at 1 ms."""
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    q0, qd0 = initial_joints(plan, TRACKING_START)
    scales = np.random.default_rng(0).uniform(0.999, 1.001, batch)
    rows: list[Row] = []

    def wall(run: Callable[[], object]) -> float:
        start = time.perf_counter()
        run()
        return time.perf_counter() - start

    def add(case: str, run: Callable[[], object], runs: int) -> None:
        """One case, with the reference loop timed just before it (the machine's speed drifts)."""
        reference = t_end / wall(lambda: pd_reference_loop(arm, t_end))
        seconds = wall(run)
        factor = runs * t_end / seconds
        rows.append(
            {"case": case, "wall_s": seconds, "real_time_factor": factor, "reference": reference}
        )

    add("reference: Python RK4 loop over pin.aba, PD law", lambda: pd_reference_loop(arm, t_end), 1)
    add(
        "one run: track(control_period=1e-3)",
        lambda: track(plan, TRACKING_START, dt=1e-3, control_period=1e-3, t_end=t_end),
        1,
    )
    add(
        "one run, plant with viscous friction (the path of a URDF's joint damping)",
        lambda: track(plan, TRACKING_START, dt=1e-3, control_period=1e-3, t_end=t_end,
                      plant=make_plant(arm, passive_damping=0.003)),
        1,
    )  # fmt: skip
    serial = max(2, batch // 10)
    add(
        f"{serial} runs with mass errors, one track() after another",
        lambda: [
            track(plan, TRACKING_START, control_period=1e-3, t_end=t_end,
                  plant=make_plant(arm, mass_scale=float(s)))
            for s in scales[:serial]
        ],
        serial,
    )  # fmt: skip
    for runs in (batch, 10 * batch):
        add(
            f"floor: Pinocchio's batched calls alone, {runs} runs, 2 threads",
            lambda runs=runs: batched_calls_alone(arm, runs, 2, t_end),
            runs,
        )
    for runs, threads in ((1, 1), (batch, 1), (batch, 2), (10 * batch, 2)):
        scale = np.resize(scales, runs)
        add(
            f"simulate_batch: {runs} runs with mass errors, {threads} thread(s)",
            lambda runs=runs, threads=threads, scale=scale: simulate_batch(
                make_controller(plan, "flat", 1e-3, safety=False), np.repeat(q0[None], runs, 0),
                np.repeat(qd0[None], runs, 0), t_end,
                PinocchioPlant(arm, PlantErrors(mass_scale=scale), threads=threads),
            ),
            runs,
        )  # fmt: skip
    return rows


STARTUP_GOAL = 2.5
"""The plan command may take at most this many times ``python -c "import pinocchio"``."""


def startup_table(repeats: int) -> list[Row]:
    """Wall time of ``passive-arm plan`` (the paper's example, summary only) and of importing
    Pinocchio alone, each a fresh interpreter, run in turn so that both see the same load."""
    import passive_arm

    env = dict(os.environ)
    source = str(Path(passive_arm.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (source, env.get("PYTHONPATH")) if p)
    commands = {
        "python -c 'import pinocchio'": [sys.executable, "-c", "import pinocchio"],
        "passive-arm plan": [sys.executable, "-m", "passive_arm.cli", "plan"],
    }

    def runner(argv: list[str]) -> Callable[[], object]:
        return lambda: subprocess.run(argv, env=env, check=True, capture_output=True)

    seconds = median_seconds({name: runner(argv) for name, argv in commands.items()}, repeats)
    return [{"command": name, "wall_s": value} for name, value in seconds.items()]


IDENTIFY_GOAL = 2.0
"""Seconds to identify the arm from a 20 s run at 1 kHz (the identification issue's goal)."""


def identification_table(duration: float, repeats: int) -> list[Row]:
    """Wall time of ``passive_arm.identify`` on a run of ``duration`` [s] at 1 kHz, recorded on
    the Pinocchio plant with mass x1.2, K x0.9, dry friction, 2^17-count encoders and torque
    noise (the recording itself is not timed)."""
    from passive_arm import identify
    from passive_arm.plants import PlantErrors

    arm = load_arm("rrr")
    errors = PlantErrors(mass_scale=1.2, K_scale=0.9, passive_damping=0.02, friction=(2, 2, 0.02))
    plant = make_plant(arm, "pinocchio", errors, torque_noise=0.5, encoder_counts=2**17)
    motion = identify.excitation_plan(arm, duration, candidates=1)
    run = identify.record_excitation(motion, plant)
    seconds = median_seconds({"identify": lambda: identify(arm, run)}, repeats)["identify"]
    return [
        {"case": f"identify, {duration:g} s at 1 kHz ({run.samples} samples)", "wall_s": seconds}
    ]


def sweep_table(
    runs: int, duration: float, chunks: tuple[int, ...], workers: tuple[int, ...]
) -> list[Row]:
    """Cases per second of a robustness sweep (the Panda's demo task in ``duration`` s, flat
    controller, noiseless: batched chunks) in-process for each chunk size and on local clusters
    at the default chunk size, and Dask's round trip per chunk. The clusters are started (and
    timed) before their sweeps."""
    from distributed import Client, LocalCluster

    from passive_arm import sweeps
    from passive_arm.tasks import preset_task

    arm = load_arm("panda")
    task = dataclasses.replace(preset_task(arm), duration=duration)
    # shortened to keep the benchmark quick: faster than the Panda's URDF allows, which the
    # timing does not care about
    plan = plan_motion(
        arm, task.start, task.goal, task.duration, task.xi, task.eta, allow_over_limits=True
    )
    cases = sweeps.robustness_cases(
        runs, seed=1, mass_spread=1e-3, K_spread=1e-3, initial_error=1e-3
    )
    setup = sweeps.RobustnessSetup(plan)
    rows: list[Row] = []

    def add(case: str, run: Callable[[], object], count: int) -> float:
        start = time.perf_counter()
        run()
        seconds = time.perf_counter() - start
        rows.append(
            {"case": case, "cases": count, "wall_s": seconds, "cases_per_s": count / seconds}
        )
        return seconds

    serial = cases[: max(2, min(runs, 20))]
    add(
        "in-process, one track() per case",
        lambda: [
            track(plan, sweeps.initial_state(setup, c), control_period=1e-3,
                  plant=make_plant(arm, mass_scale=c.mass_scale, K_scale=c.K_scale,
                                   passive_damping=c.passive_damping))
            for c in serial
        ],
        len(serial),
    )  # fmt: skip
    chunk_seconds = {}
    for chunk in chunks:
        seconds = add(
            f"in-process batch, chunk {chunk}",
            lambda chunk=chunk: sweeps.run_robustness_sweep(plan, cases, chunk_size=chunk),
            runs,
        )
        chunk_seconds[chunk] = seconds / math.ceil(runs / chunk)
    chunk = sweeps.DEFAULT_CHUNK_SIZE if sweeps.DEFAULT_CHUNK_SIZE in chunks else chunks[-1]
    for count in workers:
        start = time.perf_counter()
        with (
            LocalCluster(
                n_workers=count, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            Client(cluster) as client,
        ):
            startup = time.perf_counter() - start
            sweeps.run_robustness_sweep(plan, cases[:count], chunk_size=1, client=client)
            add(
                f"LocalCluster, {count} worker process(es), chunk {chunk} (started in "
                f"{startup:.2f} s)",
                lambda client=client: sweeps.run_robustness_sweep(
                    plan, cases, chunk_size=chunk, client=client
                ),
                runs,
            )
            client.gather([client.submit(sweeps.workspace_chunk, None, []) for _ in range(5)])
            start = time.perf_counter()
            empty = [client.submit(sweeps.workspace_chunk, None, [], pure=False) for _ in range(50)]
            client.gather(empty)
            overhead = (time.perf_counter() - start) / len(empty)
            rows.append(
                {
                    "case": f"Dask round trip of an empty chunk, {count} worker(s)",
                    "overhead_ms": 1e3 * overhead,
                    "share_of_chunk": overhead / chunk_seconds[chunk],
                }
            )
    return rows


def controllers_markdown(rows: list[Row]) -> list[str]:
    """The controllers table (:func:`controllers_table`) as Markdown lines."""
    lines = ["### The controllers on the paper's case (plant: mass x 1.1)", ""]
    lines += [
        "Every update call of a 10 s run at 1 kHz, re-plans included, timed (wall; thread CPU "
        "time in the last columns). The deadline is the 1 ms period.",
        "",
        "| kind | build [s] | mean [µs] | median | 99th | 99.9th | max | calls > 1 ms "
        "| CPU 99.9th | CPU max | mean × flat's |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    flat = rows[0]["update_mean_us"]
    for r in rows:
        lines.append(
            f"| {r['kind']} | {r['build_s']:.3g} | {r['update_mean_us']:.3g} | "
            f"{r['update_median_us']:.3g} | {r['p99_us']:.3g} | {r['p999_us']:.3g} | "
            f"{r['max_us']:.3g} | {r['over_deadline']} of {r['calls']} | "
            f"{r['cpu_p999_us']:.3g} | {r['cpu_max_us']:.3g} | "
            f"{r['update_mean_us'] / flat:.2f} |"
        )
    return lines


def markdown(results: dict[str, object]) -> str:
    """The tables as Markdown, with ratios to each table's reference row."""
    lines = [f"Measured on {results['machine']}.", ""]
    for size, table in results["torques"].items():
        ref = next(r for r in table if r["method"].startswith("Pinocchio rneaInParallel, 1"))
        lines += [f"### Torques along the rest-to-rest plan, N = {size}", ""]
        lines += [
            "| method | µs per sample | × rneaInParallel (1 thread) | max |Δτ| vs Pinocchio [N m] |"
        ]
        lines += ["|---|---|---|---|"]
        for r in table:
            ratio = r["us_per_sample"] / ref["us_per_sample"]
            error = results["agreement"][size][r["method"]]  # type: ignore[index]
            lines.append(
                f"| {r['method']} | {r['us_per_sample']:.3g} | {ratio:.2f} | {error:.1e} |"
            )
        lines.append("")
    lines += [
        "### The control step",
        "",
        "| part | µs per call | share of the call |",
        "|---|---|---|",
    ]
    whole = results["control"][0]["us_per_call"]  # type: ignore[index]
    for r in results["control"]:
        lines.append(f"| {r['part']} | {r['us_per_call']:.3g} | {r['us_per_call'] / whole:.2f} |")
    if "controllers" in results:
        lines += ["", *controllers_markdown(results["controllers"])]  # type: ignore[arg-type]
    if "safety" in results:
        lines += ["", "### The safety layer's cost per update", ""]
        lines += [
            f"| case | µs per call | × the bare controller | layer's cost [µs] (goal ≤ "
            f"{SAFETY_GOAL_US:g} on a quiet machine) |",
            "|---|---|---|---|",
        ]
        timed = {r["case"]: r["us_per_call"] for r in results["safety"]}  # type: ignore[attr-defined]
        for case, us in timed.items():
            kind = case.split(" ")[0].rstrip(":")
            bare = timed[kind]
            cost = f"{us - bare:.3g}" if case.endswith("safety") else "—"
            lines.append(f"| {case} | {us:.3g} | {us / bare:.2f} | {cost} |")
    lines += ["", "### Closed-loop simulation", ""]
    lines += [
        "| case | wall time [s] | real-time factor | reference loop just before | ratio |",
        "|---|---|---|---|---|",
    ]
    for r in results["simulation"]:
        factor, reference = r["real_time_factor"], r["reference"]
        lines.append(
            f"| {r['case']} | {r['wall_s']:.3g} | {factor:.3g} | {reference:.3g} | "
            f"{factor / reference:.2f} |"
        )
    if "startup" in results:
        lines += ["", "### Start-up of the plan command", ""]
        lines += [f"| command | wall time [s] | × import pinocchio (goal ≤ {STARTUP_GOAL:g}) |"]
        lines += ["|---|---|---|"]
        reference = results["startup"][0]["wall_s"]  # type: ignore[index]
        for r in results["startup"]:
            lines.append(f"| {r['command']} | {r['wall_s']:.3g} | {r['wall_s'] / reference:.2f} |")
    if "identification" in results:
        lines += ["", "### Identification from a recorded run", ""]
        lines += [f"| case | wall time [s] | × the goal ({IDENTIFY_GOAL:g} s) |", "|---|---|---|"]
        for r in results["identification"]:  # type: ignore[attr-defined]
            lines.append(f"| {r['case']} | {r['wall_s']:.3g} | {r['wall_s'] / IDENTIFY_GOAL:.2f} |")
    lines += ["", "### Sweeps: cases per second", ""]
    sweep = results["sweeps"]  # type: ignore[index]
    timed = [r for r in sweep if "cases_per_s" in r]
    chunk = timed[-1]["case"].split("chunk ")[1].split(" ")[0]
    batch = next(r for r in timed if r["case"] == f"in-process batch, chunk {chunk}")
    lines += [f"| case | cases | wall time [s] | cases per s | x in-process batch, chunk {chunk} |"]
    lines += ["|---|---|---|---|---|"]
    for r in timed:
        ratio = r["cases_per_s"] / batch["cases_per_s"]
        lines.append(
            f"| {r['case']} | {r['cases']} | {r['wall_s']:.3g} | {r['cases_per_s']:.3g} | "
            f"{ratio:.2f} |"
        )
    lines += ["", "| Dask overhead | ms per chunk | share of a chunk's run time |", "|---|---|---|"]
    for r in sweep:
        if "overhead_ms" in r:
            lines.append(f"| {r['case']} | {r['overhead_ms']:.3g} | {r['share_of_chunk']:.2%} |")
    return "\n".join(lines) + "\n"


def machine() -> str:
    """The processor, its core count and the software versions, for the tables' heading."""
    processor = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        names = [line for line in cpuinfo.read_text().splitlines() if line.startswith("model name")]
        processor = names[0].split(":", 1)[1].strip() if names else processor
    return (
        f"{processor} ({platform.machine()}), {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, Pinocchio {pin.__version__}, numpy {np.__version__}, "
        f"on {time.strftime('%Y-%m-%d')}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes; print, write nothing")
    parser.add_argument(
        "--deadline", action="store_true",
        help="only the controllers' update times over the paper's 10 s case; print them",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if args.deadline:
        print(f"Measured on {machine()}.\n")
        print("\n".join(controllers_markdown(controllers_table(10.0))))
        return 0
    sizes = (1_000,) if args.quick else (1_000, 10_000, 100_000)
    repeats = 1 if args.quick else 7
    results: dict[str, object] = {"machine": machine(), "torques": {}, "agreement": {}}
    for n in sizes:
        print(f"torques, N = {n} ...", flush=True)
        rows, checks = torque_table(n, repeats)
        results["torques"][str(n)] = rows  # type: ignore[index]
        results["agreement"][str(n)] = checks  # type: ignore[index]
    print("control step ...", flush=True)
    results["control"] = control_table(repeats)
    print("controllers ...", flush=True)
    results["controllers"] = controllers_table(0.3 if args.quick else 10.0, not args.quick)
    print("safety layer ...", flush=True)
    results["safety"] = safety_table(repeats)
    print("closed-loop simulation ...", flush=True)
    results["simulation"] = simulation_table(0.2 if args.quick else 10.0, 4 if args.quick else 100)
    print("start-up ...", flush=True)
    results["startup"] = startup_table(repeats)
    print("identification ...", flush=True)
    results["identification"] = identification_table(2.5 if args.quick else 20.0, repeats)
    print("sweeps ...", flush=True)
    if args.quick:
        results["sweeps"] = sweep_table(4, 0.5, (2,), (2,))
    else:
        results["sweeps"] = sweep_table(1000, 1.0, (10, 50, 100, 250), (1, 2))
    text = markdown(results)
    print(text)
    if not args.quick:
        (HERE / "results.json").write_text(json.dumps(results, indent=2))
        readme = HERE / "README.md"
        head = readme.read_text().split("<!-- results -->")[0] if readme.exists() else ""
        readme.write_text(head + "<!-- results -->\n" + text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
