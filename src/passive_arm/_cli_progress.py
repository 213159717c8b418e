"""Progress of a long command on stderr, with the time left: a bar redrawn in place on a
terminal, a line every tenth of the work elsewhere (a log, a pipe)."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

WIDTH = 20
"""Characters of the bar."""


class ProgressBar:
    """Shows ``done`` of ``total`` ``unit`` (e.g. runs) under ``label`` each time it is called,
    with an estimate of the time left from the rate so far (``clock`` [s], monotonic)."""

    def __init__(
        self,
        label: str,
        total: float,
        unit: str = "",
        stream: TextIO | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.label = label
        self.total = total
        self.unit = unit
        self.stream = stream
        self.clock = clock
        self.started = clock()
        self.tenths = -1

    def __call__(self, done: float, total: float | None = None) -> None:
        total = self.total if total is None else total
        fraction = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
        stream = self.stream or sys.stderr
        count = f" {done:g}/{total:g} {self.unit}" if self.unit else ""
        text = f"{self.label} [{'#' * int(WIDTH * fraction):<{WIDTH}}] {100 * fraction:3.0f}%"
        text += f"{count}{self._left(fraction)}"
        if stream.isatty():
            end = "\n" if fraction >= 1.0 else ""
            print(f"\r{text}\033[K", end=end, file=stream, flush=True)
        elif int(10 * fraction) > self.tenths:
            self.tenths = int(10 * fraction)
            print(text, file=stream, flush=True)

    def _left(self, fraction: float) -> str:
        """', about 1 min 20 s left' once some work is done; the time taken once all is."""
        elapsed = self.clock() - self.started
        if fraction >= 1.0:
            return f", took {duration_text(elapsed)}"
        if fraction <= 0.0 or elapsed <= 0.0:
            return ""
        return f", about {duration_text(elapsed * (1.0 - fraction) / fraction)} left"


def fraction_bar(label: str) -> Callable[[float], None]:
    """A progress callback that takes the fraction done, as :func:`~passive_arm.tracking.track`
    and :func:`~passive_arm.export.stream_plan_csv` call it."""
    bar = ProgressBar(label, 1.0)
    return lambda fraction: bar(fraction)


def plural(count: int, noun: str) -> str:
    """'1 run', '27 runs'."""
    return f"{count} {noun}{'' if count == 1 else 's'}"


def duration_text(seconds: float) -> str:
    """A duration for people: 'less than 1 s', '4.2 s', '42 s', '3 min 5 s', '2 h 10 min'."""
    seconds = max(seconds, 0.0)
    if seconds < 1.0:
        return "less than 1 s"
    if seconds < 9.95:
        return f"{seconds:.1f} s"
    if seconds < 60.0:
        return f"{seconds:.0f} s"
    minutes, rest = divmod(round(seconds), 60)
    if minutes < 60:
        return f"{minutes} min {rest} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes} min"
