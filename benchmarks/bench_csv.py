"""bench.csv as a file: its rows read, typed and validated (a damaged, binary, truncated,
foreign or older file refused in one line, :class:`StoreError`), and written back sorted by key,
atomically.

:class:`benchmarks.store.Store` keeps a run's rows in it.
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

import numpy as np

from benchmarks.bench_row import COLUMN_TYPES, COLUMNS
from benchmarks.run_keys import KEY, RunKey
from statadj.atomic import atomic_write_text, read_regular

__all__ = [
    "FLOAT_FORMAT",
    "REQUIRED",
    "RUN_ID",
    "StoreError",
    "format_cell",
    "parse_cell",
    "read_rows",
    "unusable",
    "write_rows",
]

#: The columns that may not be blank (each column's type is its
#: :class:`~benchmarks.bench_row.BenchRow` field's). A column missing there (one another harness
#: change adds) is read as a float when it parses as one, else as text.
REQUIRED = frozenset({*KEY, "success", "run_id"})
#: How floats are written: 6 significant digits, enough for every metric the report compares.
FLOAT_FORMAT = ".6g"
#: A run id: the UTC time the run began, to the microsecond.
RUN_ID = re.compile(r"\d{8}T\d{6}\.\d{6}Z\Z")


class StoreError(Exception):
    """A results file that cannot be used; the message names it and says how to recover."""


def unusable(path: Path, exc: OSError, fix: str = "move it away") -> StoreError:
    """A one-line StoreError for a file that cannot be opened as it must be."""
    return StoreError(f"{path} {exc.strerror or exc}: {fix}, or choose another --out")


def parse_cell(column: str, text: str):
    """One cell of bench.csv as its type; ValueError with the reason if it is not one."""
    if text == "":
        if column in REQUIRED:
            raise ValueError(f"{column} is blank")
        return ""
    kind = COLUMN_TYPES.get(column)
    if kind is str:
        if column == "run_id" and not RUN_ID.match(text):
            raise ValueError(f"run_id {text!r} is not a run id such as 20261214T011209.722151Z")
        return text
    if kind is bool:
        if text not in ("True", "False"):
            raise ValueError(f"{column} is {text!r}, not True or False")
        return text == "True"
    if kind is not None:
        return kind(text)
    try:
        return float(text)
    except ValueError:
        return text


def format_cell(value) -> str:
    """One cell of bench.csv as its text: blank for None, a float at :data:`FLOAT_FORMAT`."""
    if value is None:  # a measure the run does not have: a blank cell
        return ""
    if isinstance(value, bool) or not isinstance(value, (float, np.floating)):
        return str(value)
    return format(float(value), FLOAT_FORMAT)


def read_rows(path: Path) -> dict[RunKey, dict]:
    """The rows of bench.csv at ``path``, typed, by key; :class:`StoreError` if it is damaged,
    binary, no regular file (a link, a folder), or of another benchmark or an older one (whose
    columns differ: its rows would resume as runs they were not)."""
    try:
        data = read_regular(path)
    except OSError as exc:
        raise unusable(path, exc) from None
    recover = (
        f"restore it (e.g. git checkout {path}) or move it away to start afresh; "
        "nothing was changed"
    )
    try:
        text = data.decode("utf-8")
        if "\0" in text:
            raise ValueError("a NUL byte")
    except ValueError:
        raise StoreError(f"{path} is binary, not a bench.csv (CSV text): {recover}") from None
    if text and not text.endswith("\n"):
        raise StoreError(f"{path} is truncated (its last line is cut short): {recover}")
    lines = csv.reader(io.StringIO(text, newline=""))
    header = next(lines, [])
    if not header or set(header) != set(COLUMNS):
        unknown = [c for c in header if c not in COLUMNS]
        missing = [c for c in COLUMNS if c not in header]
        raise StoreError(
            f"{path} is not a bench.csv of this benchmark (columns {', '.join(header[:4])}, …"
            f"{'; unknown: ' + ', '.join(unknown[:3]) if unknown else ''}"
            f"{'; missing: ' + ', '.join(missing[:3]) if missing else ''}): an older benchmark's"
            " cannot be resumed; move it away (or remove it) and run again, or choose another"
            " --out"
        )
    rows: dict[RunKey, dict] = {}
    for cells in lines:
        line = lines.line_num
        if len(cells) != len(header):
            raise StoreError(
                f"{path} line {line} has {len(cells)} fields, the header {len(header)}: {recover}"
            )
        try:
            typed = {c: parse_cell(c, v) for c, v in zip(header, cells, strict=True)}
        except ValueError as exc:
            raise StoreError(f"{path} line {line}: {exc}: {recover}") from None
        rows[RunKey.of(typed)] = {c: typed[c] for c in COLUMNS}
    return rows


def write_rows(path: Path, rows) -> None:
    """Write ``rows`` to ``path`` as bench.csv, sorted by key, atomically (:func:`read_rows`'s
    inverse for rows it read)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in sorted(rows, key=RunKey.of):
        writer.writerow({c: format_cell(row.get(c, "")) for c in COLUMNS})
    atomic_write_text(path, buf.getvalue(), newline="")
