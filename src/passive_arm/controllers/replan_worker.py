"""The robust controller's periodic re-plans off the control path: deferred, or in a worker process.

A re-plan (:meth:`~passive_arm.controllers.replanning.Replanner.best`) costs 3 to 7 ms on the
paper's case, several 1 kHz periods. With ``replan_delay=D`` the controller asks for a re-plan at
period k from the state measured then and adopts it at the start of period k + D, tracking the
reference it has until then (docs/derivations.md, D18): the new reference starts at the time of
its measurement, so adopting it D periods later only skips its first D periods, and the
compensator (xi, eta), which followed the old reference meanwhile, is kept. Two services give
the same plans at the same periods:

* :class:`InlineService` computes the re-plan when it is asked for and keeps it until it is due
  (one update call still pays for it: for sweeps and tests, and to check the worker);
* :class:`ProcessService` sends the request to a worker process (a Python thread would hold
  the interpreter lock through most of the re-plan) and receives the plan when it is due,
  waiting for it if the worker is late, so that a simulation gives the same result on a loaded
  machine. The update calls then pay only for the request and the receipt (a tenth of a
  millisecond, measured); on hardware a worker later than D periods shows as an update over the
  deadline (count them with ``benchmarks/run.py --deadline``).

Each service owns its :class:`~passive_arm.controllers.replanning.Replanner`, whose remembered
goal values (xi_g, eta_g) change with the requests it serves in their order, so both give the
same sequence. The model with the K estimate is built by each side from the same K scale
(:func:`~passive_arm.plants.errors.perturbed`), not sent. The estimates (K, the passive
friction) are taken when the re-plan is asked for; the rescue re-plans near gamma = 0
(:meth:`RobustController._guard <passive_arm.controllers.robust.RobustController._guard>`)
stay in the update call, at once: they cannot wait.
"""

from __future__ import annotations

import os
import pickle
import select
import subprocess
import sys
import weakref
from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any, BinaryIO, NamedTuple

from passive_arm.controllers.replanning import Replan, Replanner
from passive_arm.exceptions import PassiveArmError
from passive_arm.flat import LinkState
from passive_arm.model import Arm
from passive_arm.plants.errors import perturbed
from passive_arm.trajectory import Plan

START_TIMEOUT = 120.0
"""Seconds a worker process may take to start (it imports Pinocchio and this package)."""


class Request(NamedTuple):
    """A re-plan asked for at period ``period``: from ``start`` at time ``t`` [s] with the
    compensator (xi, eta), on the model whose K is ``K_scale`` times the plan's."""

    period: int
    t: float
    start: LinkState
    compensator: tuple[float, float]
    K_scale: float


class WorkerError(PassiveArmError):
    """The re-planning worker process failed or stopped."""


def solve(
    replanner: Replanner, nominal: Arm, request: Request, models: dict[float, Arm]
) -> Replan | None:
    """The re-plan for ``request`` (None where none exists), as both services compute it;
    ``models`` keeps the last model with the K estimate (by K scale) for the next requests."""
    arm = models.get(request.K_scale)
    if arm is None:
        arm = nominal if request.K_scale == 1.0 else perturbed(nominal, 1.0, request.K_scale)
        models.clear()
        models[request.K_scale] = arm
    return replanner.best(arm, request.start, request.t, request.compensator)


class ReplanService(ABC):
    """Where the deferred re-plans are computed; each is handed out ``delay`` periods after the
    period it was asked for, one at a time."""

    def __init__(self, plan: Plan, delay: int) -> None:
        self.plan, self.delay = plan, delay

    @abstractmethod
    def reset(self, goal: tuple[float, float], wanted: float, floor: float) -> None:
        """Start a run: a fresh replanner from the goal values (xi_g, eta_g), the margin
        wanted and the floor [m/s^2], nothing pending."""

    @abstractmethod
    def request(self, request: Request) -> None:
        """Ask for a re-plan."""

    @property
    @abstractmethod
    def asked(self) -> Request | None:
        """The request out, None if there is none."""

    @abstractmethod
    def _take(self) -> Replan | None:
        """The re-plan of the request out (which is then no longer out)."""

    @property
    def busy(self) -> bool:
        """Whether a request is out."""
        return self.asked is not None

    def due(self, period: int) -> tuple[Request, Replan | None] | None:
        """The request and its re-plan if it is due at ``period``, else None."""
        asked = self.asked
        if asked is None or period < asked.period + self.delay:
            return None
        return asked, self._take()

    def close(self) -> None:  # noqa: B027 (optional: a service that holds nothing)
        """Release what the service holds outside this process."""

    def __deepcopy__(self, memo: dict[int, Any]) -> ReplanService:
        return type(self)(self.plan, self.delay)  # a copy starts afresh (its own worker)


class InlineService(ReplanService):
    """Re-plans computed when asked for, handed out ``delay`` periods later."""

    def __init__(self, plan: Plan, delay: int) -> None:
        super().__init__(plan, delay)
        self._replanner: Replanner | None = None
        self._pending: tuple[Request, Replan | None] | None = None
        self._models: dict[float, Arm] = {}

    def reset(self, goal: tuple[float, float], wanted: float, floor: float) -> None:
        self._replanner = Replanner(self.plan, goal, wanted, floor)
        self._pending = None

    def request(self, request: Request) -> None:
        assert self._replanner is not None, "reset() first"
        self._pending = (request, solve(self._replanner, self.plan.arm, request, self._models))

    @property
    def asked(self) -> Request | None:
        return None if self._pending is None else self._pending[0]

    def _take(self) -> Replan | None:
        assert self._pending is not None
        found, self._pending = self._pending[1], None
        return found


class ProcessService(ReplanService):
    """Re-plans computed by a worker process, received ``delay`` periods after the request
    (waiting for it if the worker is late).

    The worker is ``python -m passive_arm.controllers._replan_server``, a subprocess of its own
    (not :mod:`multiprocessing`: that would run the user's script again in the child, and may
    not start children from a Dask worker), exchanging pickles over its standard input and
    output. POSIX systems (it waits for the worker's start with ``select`` on the pipe)."""

    def __init__(self, plan: Plan, delay: int) -> None:
        super().__init__(plan, delay)
        self._process: subprocess.Popen[bytes] | None = None
        self._asked: Request | None = None

    def reset(self, goal: tuple[float, float], wanted: float, floor: float) -> None:
        """Start a run: the worker started if it is not yet (waiting until it is ready) and
        given a fresh replanner; a request still out from the last run is received first."""
        if self._process is None:
            self._start()
        if self._asked is not None:
            self._asked = None
            self._receive()
        self._send(("reset", goal, wanted, floor))
        self._receive()

    def request(self, request: Request) -> None:
        """Send the request to the worker."""
        self._send(("plan", request))
        self._asked = request

    @property
    def asked(self) -> Request | None:
        return self._asked

    def _take(self) -> Replan | None:
        self._asked = None
        found: Replan | None = self._receive()  # waits for a late worker
        return found

    def close(self) -> None:
        """Stop the worker (the next :meth:`reset` starts another)."""
        if self._process is not None:
            self._finalizer()
            self._process, self._asked = None, None

    def _start(self) -> None:
        package = str(Path(__file__).resolve().parents[2])  # the directory passive_arm is in
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, (package, env.get("PYTHONPATH"))))
        process = subprocess.Popen(
            [sys.executable, "-m", "passive_arm.controllers._replan_server"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env,
        )  # fmt: skip
        self._process = process
        self._finalizer = weakref.finalize(self, _stop, process)
        _away_from_this_process(process.pid)
        self._send(("start", self.plan))
        assert process.stdout is not None
        ready, _, _ = select.select([process.stdout], [], [], START_TIMEOUT)
        if not ready:
            self.close()
            raise WorkerError(f"the re-planning worker did not start within {START_TIMEOUT:g} s")
        self._receive()

    def _send(self, message: tuple[Any, ...]) -> None:
        if self._process is None or self._process.stdin is None:
            raise WorkerError(
                "the re-planning worker was closed during the run: call reset() (or simulate) "
                "to start a new one"
            )
        try:
            pickle.dump(message, self._process.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            self._process.stdin.flush()
        except OSError as error:
            self.close()
            raise WorkerError(f"the re-planning worker stopped ({error})") from error

    def _receive(self) -> Any:
        assert self._process is not None and self._process.stdout is not None
        try:
            kind, value = pickle.load(self._process.stdout)
        except (OSError, EOFError, pickle.UnpicklingError) as error:
            code = self._process.poll()
            self.close()
            raise WorkerError(
                f"the re-planning worker stopped (exit code {code}: its error is on stderr)"
            ) from error
        if kind == "error":
            raise WorkerError(f"the re-planning worker failed: {value}")
        return value

    def __getstate__(self) -> dict[str, Any]:
        return {"plan": self.plan, "delay": self.delay}  # the worker stays with its process

    def __setstate__(self, state: dict[str, Any]) -> None:
        ProcessService.__init__(self, state["plan"], state["delay"])


def _away_from_this_process(pid: int) -> None:
    """Keep the worker off the cores this process is pinned to, if it is pinned to some
    (``os.sched_setaffinity(0, {0})`` in a control loop): else the worker, woken by the loop's
    request, shares the loop's core and the loop's calls wait for it (measured: calls of 0.5 ms
    of CPU over 1.5 to 3 ms of wall time while a re-plan ran). Linux only; nothing elsewhere."""
    if not hasattr(os, "sched_setaffinity"):
        return
    others = set(range(os.cpu_count() or 1)) - os.sched_getaffinity(0)
    if others:
        os.sched_setaffinity(pid, others)


def _stop(process: subprocess.Popen[bytes]) -> None:
    try:
        if process.stdin is not None:
            pickle.dump(("stop",), process.stdin)
            process.stdin.close()
        process.wait(timeout=5.0)
    except (OSError, subprocess.TimeoutExpired):
        process.kill()


def _serve(read: BinaryIO, write: BinaryIO) -> None:
    """The worker's loop: answer each message in order until told to stop."""
    plan: Plan | None = None
    replanner: Replanner | None = None
    models: dict[float, Arm] = {}
    while True:
        try:
            message = pickle.load(read)
        except EOFError:
            return
        try:
            if message[0] == "stop":
                return
            if message[0] == "start":
                plan = message[1]
                answer: tuple[str, Any] = ("ready", None)
            elif message[0] == "reset":
                assert plan is not None, "start before reset"
                replanner = Replanner(plan, *message[1:])
                answer = ("ok", None)
            else:
                assert plan is not None and replanner is not None, "reset before a request"
                answer = ("plan", solve(replanner, plan.arm, message[1], models))
        except Exception as error:  # sent back: the controller stops safely on it
            answer = ("error", f"{type(error).__name__}: {error}")
        pickle.dump(answer, write, protocol=pickle.HIGHEST_PROTOCOL)
        write.flush()


def serve_standard_streams() -> None:
    """The worker process's main (:mod:`passive_arm.controllers._replan_server`): requests on
    standard input, answers on standard output, anything printed sent to stderr instead."""
    protocol = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    _serve(sys.stdin.buffer, protocol)
