"""Where a sweep's chunks run: in-process, on a local Dask cluster of processes, or on a running
Dask scheduler. Dask (the ``sweeps`` extra) is imported only when a cluster is asked for."""

from __future__ import annotations

import contextlib
import math
import re
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from passive_arm._numbers import callback, real
from passive_arm.exceptions import (
    InvalidSweepError,
    MissingExtraError,
    SchedulerAddressError,
    SchedulerUnreachableError,
)

Case = TypeVar("Case")
Setup = TypeVar("Setup")
Row = TypeVar("Row")

Progress = Callable[[int, int], None]
"""Called with (cases done, cases in all) as chunks come back."""

DEFAULT_TIMEOUT = 10.0  # [s] to reach a scheduler
MAX_TIMEOUT = 3600.0
"""Longest wait for a scheduler [s]: Dask retries a refused connection until the timeout, so a
longer one only hides a scheduler that is not there."""

SCHEMES = ("tcp", "tls", "ws", "wss")
"""Dask's network transports, whose addresses are HOST:PORT."""

_ADDRESS = re.compile(
    r"^(?:(?P<scheme>[a-z]+)://)?(?P<host>\[[0-9a-fA-F:.]+\]|[^:/\[\]\s]+):(?P<port>[^:]*)$"
)


def run_chunks(
    function: Callable[[Setup, Sequence[Case]], list[Row]],
    setup: Setup,
    cases: Sequence[Case],
    chunk_size: int,
    progress: Progress | None = None,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float = DEFAULT_TIMEOUT,
) -> list[Row]:
    """``function(setup, chunk)`` over the chunks of ``chunk_size`` cases, their rows in the
    order they come back. Runs in-process unless given a Dask ``client``, a number of local
    ``workers`` (one single-threaded process each) or a ``scheduler`` address, which must
    answer within ``timeout`` [s]. Ctrl-C cancels the chunks still running."""
    check_place(chunk_size, client, workers, scheduler, timeout)
    if not cases:
        raise InvalidSweepError("the cases", "none", "at least one case")
    callback("progress", progress, "(cases done, cases in all)")
    chunks = [list(cases[i : i + chunk_size]) for i in range(0, len(cases), chunk_size)]
    report = progress or (lambda done, total: None)
    if client is None and workers is None and scheduler is None:
        rows: list[Row] = []
        for chunk in chunks:
            rows += function(setup, chunk)
            report(len(rows), len(cases))
        return rows
    with dask_client(client, workers, scheduler, timeout) as connected:
        return _gather(connected, function, setup, chunks, report, len(cases))


def check_place(
    chunk_size: int,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float = DEFAULT_TIMEOUT,
    source: str = "scheduler",
) -> None:
    """Refuse, before any case is made or run, a chunk size or a number of workers that is not a
    positive whole number, more than one place to run, or a ``scheduler`` address (given by
    ``source``) or ``timeout`` that cannot be used (:func:`check_scheduler_address`,
    :func:`check_timeout`)."""
    for name, value in (("the chunk size", chunk_size), ("the number of workers", workers)):
        if value is None and name == "the number of workers":
            continue
        if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
            raise InvalidSweepError(name, value, "a positive whole number")
    if sum(x is not None for x in (client, workers, scheduler)) > 1:
        raise InvalidSweepError(
            "the place to run", "more than one", "one of client, workers or scheduler"
        )
    if scheduler is not None:
        check_scheduler_address(scheduler, source)
    check_timeout(timeout)


@contextlib.contextmanager
def dask_client(
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float = DEFAULT_TIMEOUT,
) -> Iterator[Any]:
    """The given client, or one of a new ``LocalCluster`` of ``workers`` processes, or one
    connected to ``scheduler``; the ones made here are closed on exit."""
    if client is not None:
        yield client
        return
    distributed = _import_distributed()
    if workers is not None:
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        with cluster, distributed.Client(cluster) as local:
            yield local
        return
    address = check_scheduler_address(str(scheduler))
    seconds = check_timeout(timeout)
    try:
        remote = distributed.Client(address, timeout=seconds)
    except (OSError, TimeoutError) as error:
        raise SchedulerUnreachableError(str(scheduler), timeout, str(error)) from None
    with remote:
        yield remote


def check_scheduler_address(address: object, source: str = "scheduler") -> str:
    """``address`` if it names a Dask scheduler on the network, ``[SCHEME://]HOST:PORT`` with a
    scheme of :data:`SCHEMES` (default tcp) and a port in 1..65535, else
    :class:`SchedulerAddressError` naming where the address came from (``source``)."""
    if not isinstance(address, str):
        raise SchedulerAddressError(repr(address), source, "an address is text")
    match = _ADDRESS.match(address.strip())
    if match is None:
        raise SchedulerAddressError(address, source, "it has no HOST:PORT")
    scheme, port = match["scheme"], match["port"]
    if scheme is not None and scheme not in SCHEMES:
        raise SchedulerAddressError(
            address, source, f"unknown scheme '{scheme}://' (Dask's are {', '.join(SCHEMES)})"
        )
    if not (port.isdigit() and 1 <= int(port) <= 65535):
        raise SchedulerAddressError(address, source, f"the port '{port}' is not in 1..65535")
    return address.strip()


def check_timeout(timeout: object) -> float:
    """``timeout`` [s] if it is a number in (0, :data:`MAX_TIMEOUT`], else
    :class:`InvalidSweepError`."""
    seconds = real("the timeout", timeout, "s")
    if not (math.isfinite(seconds) and 0.0 < seconds <= MAX_TIMEOUT):
        raise InvalidSweepError(
            "the timeout to reach the scheduler",
            seconds,
            f"a number of seconds in (0, {MAX_TIMEOUT:g}] (Dask retries until then)",
        )
    return seconds


def _gather(
    client: Any,
    function: Callable[[Setup, Sequence[Case]], list[Row]],
    setup: Setup,
    chunks: list[list[Case]],
    report: Progress,
    total: int,
) -> list[Row]:
    distributed = _import_distributed()
    shared = client.scatter(setup, broadcast=True)
    futures = [client.submit(function, shared, chunk, pure=False) for chunk in chunks]
    rows: list[Row] = []
    try:
        for future in distributed.as_completed(futures):
            rows += future.result()
            report(len(rows), total)
    except BaseException:  # Ctrl-C included: stop the chunks still queued or running
        client.cancel(futures)
        raise
    return rows


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError as error:
        feature = "a sweep on a Dask cluster"
        raise MissingExtraError(feature, "dask[distributed]", "sweeps") from error
    return distributed
