"""Where a sweep's chunks run: in-process, on a local Dask cluster of processes, or on a running
Dask scheduler. Dask (the ``sweeps`` extra) is imported only when a cluster is asked for."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from passive_arm._numbers import callback
from passive_arm.exceptions import (
    InvalidSweepError,
    MissingExtraError,
    SchedulerUnreachableError,
)

Case = TypeVar("Case")
Setup = TypeVar("Setup")
Row = TypeVar("Row")

Progress = Callable[[int, int], None]
"""Called with (cases done, cases in all) as chunks come back."""

DEFAULT_TIMEOUT = 10.0  # [s] to reach a scheduler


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
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size <= 0:
        raise InvalidSweepError("the chunk size", chunk_size, "a positive whole number")
    if not cases:
        raise InvalidSweepError("the cases", "none", "at least one case")
    callback("progress", progress, "(cases done, cases in all)")
    if sum(x is not None for x in (client, workers, scheduler)) > 1:
        raise InvalidSweepError(
            "the place to run", "more than one", "one of client, workers or scheduler"
        )
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers <= 0
    ):
        raise InvalidSweepError("the number of workers", workers, "a positive whole number")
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
    try:
        remote = distributed.Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError) as error:
        raise SchedulerUnreachableError(str(scheduler), timeout, str(error)) from None
    with remote:
        yield remote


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
