"""The table a sweep gathers: rows sorted by case index, written as CSV; the chunk size."""

from __future__ import annotations

import csv
import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Generic, TypeVar

import numpy as np

from passive_arm.exceptions import InvalidTypeError, UnknownChoiceError
from passive_arm.export import atomic_write

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

DEFAULT_CHUNK_SIZE = 100
"""Cases per chunk: a batch's cost per step has a fixed part, so larger chunks run more cases per
second (benchmarks/README.md, "Sweeps": chunk 100 within about 10 % of chunk 250, Dask's round
trip well under 1 % of a chunk), while 1000 cases still make ten chunks to share out."""

Row = TypeVar("Row", bound="DataclassInstance")
"""A sweep's row type: a frozen dataclass (RobustnessRow, WorkspaceRow)."""


@dataclass(frozen=True)
class SweepTable(Generic[Row]):
    """The rows of a sweep, one per case, sorted by case index."""

    rows: tuple[Row, ...]

    @property
    def columns(self) -> tuple[str, ...]:
        """The CSV columns: each row's fields, a field that is itself a dataclass (a row's case)
        spelled out as its own fields."""
        return tuple(name for name, _ in flat_fields(self.rows[0])) if self.rows else ()

    def column(self, name: str) -> np.ndarray:
        """One column as an array (N,)."""
        if name not in self.columns:
            raise UnknownChoiceError("column", name, self.columns)
        return np.array([dict(flat_fields(row))[name] for row in self.rows])

    def write_csv(self, path: str | Path) -> Path:
        """Write the table as CSV, floats in full double precision, through a temporary file
        renamed into place (:func:`~passive_arm.export.atomic_write`: never half-written)."""
        with atomic_write(path) as stream:
            writer = csv.writer(stream)
            writer.writerow(self.columns)
            for row in self.rows:
                writer.writerow([_cell(v) for _, v in flat_fields(row)])
        return Path(path)


def flat_fields(row: object) -> list[tuple[str, object]]:
    """(name, value) of a dataclass's fields in order, a dataclass-valued field spelled out."""
    out: list[tuple[str, object]] = []
    for f in dataclasses.fields(row):  # type: ignore[arg-type]
        value = getattr(row, f.name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            out += flat_fields(value)
        else:
            out.append((f.name, value))
    return out


def _cell(value: object) -> object:
    return repr(value) if isinstance(value, float) else value


def check_cases(cases: object, kind: type, maker: str) -> None:
    """Refuse cases that are not a sequence of ``kind`` (what a case's run would only find out
    in each chunk, as one error row per case)."""
    if not isinstance(cases, Sequence) or not all(isinstance(c, kind) for c in cases):
        raise InvalidTypeError(
            "cases", cases, f"a sequence of {kind.__name__}", f"make them with {maker}"
        )
