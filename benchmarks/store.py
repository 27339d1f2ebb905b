"""Benchmark results on disk: bench.csv rewritten atomically after every finished run.

One row per (solver, preset, scenario, n_steps), the latest run of that key, stamped with its
run id; an invocation skips the keys bench.csv holds (all of them again with ``rerun``), and an
interrupted one leaves a marker that the next run of the same matrix resumes from. Traces live in
``traces/``, failed QPs in ``failures/``; the folder is locked while in use (:class:`FolderLock`),
and a damaged or foreign file is refused in one line (:class:`StoreError`).
"""

from __future__ import annotations

import csv
import datetime as dt
import io
import json
import os
import re
from pathlib import Path

import numpy as np

from benchmarks.measure import COLUMN_TYPES, COLUMNS
from statadj import SolverError
from statadj.atomic import atomic_write, atomic_write_text

__all__ = [
    "Store",
    "StoreError",
    "FolderLock",
    "failure_path",
    "read_rows",
    "write_rows",
]

#: The columns that identify a row; they may not be blank.
KEY = ("solver", "preset", "scenario", "n_steps")
#: The type of each column (measure.COLUMN_TYPES; blank allowed but in REQUIRED). A column
#: missing there (one another harness change adds) is read as a float when it parses as one,
#: else as text.
REQUIRED = frozenset({*KEY, "success", "run_id"})
#: How floats are written: 6 significant digits, enough for every metric the report compares.
FLOAT_FORMAT = ".6g"
_RUN_ID = re.compile(r"\d{8}T\d{6}\.\d{6}Z\Z")


class StoreError(Exception):
    """A results file that cannot be used; the message names it and says how to recover."""


def _key(row: dict) -> tuple[str, str, str, int]:
    return (row["solver"], row["preset"], row["scenario"], int(row["n_steps"]))


def failure_path(out_dir: Path, key: tuple) -> Path:
    """Where the failed run ``key``'s QP is saved: ``failures/solver@preset@scenario@N.npz``."""
    return Path(out_dir) / "failures" / ("@".join(map(str, key)) + ".npz")


def _parse(column: str, text: str):
    """One cell of bench.csv as its type; ValueError with the reason if it is not one."""
    if text == "":
        if column in REQUIRED:
            raise ValueError(f"{column} is blank")
        return ""
    kind = COLUMN_TYPES.get(column)
    if kind is str:
        if column == "run_id" and not _RUN_ID.match(text):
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


def _format(value) -> str:
    if value is None:  # a measure the run does not have: a blank cell
        return ""
    if isinstance(value, bool) or not isinstance(value, (float, np.floating)):
        return str(value)
    return format(float(value), FLOAT_FORMAT)


def read_rows(path: Path) -> dict[tuple, dict]:
    """The rows of bench.csv at ``path``, typed, by key; :class:`StoreError` if it is damaged."""
    with path.open(encoding="utf-8", newline="") as f:
        text = f.read()
    recover = (
        f"restore it (e.g. git checkout {path}) or move it away to start afresh; "
        "nothing was changed"
    )
    if text and not text.endswith("\n"):
        raise StoreError(f"{path} is truncated (its last line is cut short): {recover}")
    lines = csv.reader(io.StringIO(text, newline=""))
    header = next(lines, [])
    unknown = [c for c in header if c not in COLUMNS]
    if not header or unknown or not REQUIRED <= set(header):
        raise StoreError(
            f"{path} is not a bench.csv of this benchmark (columns {', '.join(header[:4])}, …"
            f"{'; unknown: ' + ', '.join(unknown[:3]) if unknown else ''}): move it away or "
            "choose another --out"
        )
    rows: dict[tuple, dict] = {}
    for cells in lines:
        line = lines.line_num
        if len(cells) != len(header):
            raise StoreError(
                f"{path} line {line} has {len(cells)} fields, the header {len(header)}: {recover}"
            )
        try:
            typed = {c: _parse(c, v) for c, v in zip(header, cells, strict=True)}
        except ValueError as exc:
            raise StoreError(f"{path} line {line}: {exc}: {recover}") from None
        rows[_key(typed)] = {c: typed.get(c, "") for c in COLUMNS}
    return rows


def write_rows(path: Path, rows) -> None:
    """Write ``rows`` to ``path`` as bench.csv, sorted by key, atomically (:func:`read_rows`'s
    inverse for rows it read)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in sorted(rows, key=_key):
        writer.writerow({c: _format(row.get(c, "")) for c in COLUMNS})
    atomic_write_text(path, buf.getvalue(), newline="")


class FolderLock:
    """An exclusive lock on a results folder (``.bench.lock``), released when the process ends.

    Parameters
    ----------
    out_dir : path
        The folder (it must exist).
    wait : bool
        Wait for the holder to finish (default); False raises :class:`StoreError` at once.
    on_wait : callable, optional
        Called with a one-line message before waiting.
    """

    def __init__(self, out_dir: Path, wait: bool = True, on_wait=None):
        self.path = Path(out_dir) / ".bench.lock"
        self.wait = wait
        self.on_wait = on_wait
        self._fd: int | None = None

    def __enter__(self) -> FolderLock:
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            if not _try_lock(fd):
                os.lseek(fd, 0, os.SEEK_SET)
                holder = os.read(fd, 200).decode(errors="replace").strip() or "pid unknown"
                message = (
                    f"{self.path.parent} is in use by another benchmark run ({holder}); "
                    "it never overwrites that run's rows"
                )
                if not self.wait:
                    raise StoreError(f"{message}: wait for it, or choose another --out")
                if self.on_wait is not None:
                    self.on_wait(f"waiting: {message}")
                _lock(fd)
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, f"pid {os.getpid()}".encode())
        except BaseException:
            os.close(fd)
            raise
        self._fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.ftruncate(self._fd, 0)
            os.close(self._fd)  # closing releases the lock
            self._fd = None


def _try_lock(fd: int) -> bool:
    """Take the lock without waiting; False if another process holds it."""
    try:
        import fcntl  # POSIX; imported here so that the module loads everywhere
    except ImportError:  # pragma: no cover - Windows
        import msvcrt

        os.lseek(fd, 0, os.SEEK_SET)  # msvcrt locks bytes from the current position
        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
            return True
        except OSError:
            return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except BlockingIOError:
        return False


def _lock(fd: int) -> None:
    """Take the lock, waiting as long as it takes."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        import msvcrt
        import time

        while True:
            os.lseek(fd, 0, os.SEEK_SET)
            try:
                msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
                return
            except OSError:
                time.sleep(0.5)
    fcntl.flock(fd, fcntl.LOCK_EX)


class Store:
    """The rows of ``out_dir/bench.csv``, the traces in ``traces/``, the failures in ``failures/``.

    Parameters
    ----------
    out_dir : path
        Output folder; must exist (the caller holds its :class:`FolderLock`).
    matrix : dict
        What the run covers (solvers, presets, scenarios, step cap): a run takes over an
        interrupted one's id only if the two matrices are equal.
    rerun : bool
        Run every key again, even those bench.csv already holds (default False: skip them).

    Raises
    ------
    StoreError
        bench.csv or the marker is damaged or foreign.
    """

    def __init__(self, out_dir: str | Path, matrix: dict | None = None, rerun: bool = False):
        self.out_dir = Path(out_dir)
        self.csv_path = self.out_dir / "bench.csv"
        self.trace_dir = self.out_dir / "traces"
        self.marker = self.out_dir / ".bench-run.json"
        self.rerun = rerun
        self.rows: dict[tuple, dict] = read_rows(self.csv_path) if self.csv_path.exists() else {}
        matrix = matrix or {}
        previous = self._read_marker()
        self.resumed = previous.get("matrix") == matrix
        self.run_id = (
            previous["run_id"]
            if self.resumed
            else dt.datetime.now(dt.timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")
        )
        atomic_write_text(self.marker, json.dumps({"run_id": self.run_id, "matrix": matrix}))

    def _read_marker(self) -> dict:
        if not self.marker.exists():
            return {}
        try:
            previous = json.loads(self.marker.read_text())
            if not (isinstance(previous, dict) and _RUN_ID.match(previous["run_id"])):
                raise ValueError("no run id")
            return previous
        except (ValueError, KeyError, TypeError) as exc:
            raise StoreError(
                f"{self.marker} is corrupt ({exc}): delete it to start afresh (the finished "
                "rows in bench.csv are kept)"
            ) from None

    def finished(self, key: tuple) -> bool:
        """True when ``key`` needs no run: bench.csv has it (from this run, with ``rerun``)."""
        row = self.rows.get(key)
        return row is not None and (not self.rerun or row["run_id"] == self.run_id)

    def add(self, row: dict, trace: dict | None = None) -> None:
        """Record one finished run and rewrite bench.csv atomically.

        A row carrying the run's :class:`~statadj.SolverError` under ``"error"`` has that QP saved
        at :func:`failure_path` (``statadj replay`` re-solves it); a successful run removes the
        key's earlier failure file.
        """
        row = dict(row)
        error = row.pop("error", None)
        key = _key(row)
        failed = failure_path(self.out_dir, key)
        if isinstance(error, SolverError) and error.qp is not None:
            failed.parent.mkdir(exist_ok=True)
            error.save(failed, preset=row["preset"], scenario=row["scenario"])
        else:
            failed.unlink(missing_ok=True)
        if trace:
            self.trace_dir.mkdir(exist_ok=True)
            path = self.trace_dir / f"{row['solver']}@{row['preset']}.npz"
            arrays = {k: np.asarray(v, dtype=np.float32) for k, v in trace.items()}
            with atomic_write(path, "wb") as f:  # its temporary file is outside traces()'s glob
                np.savez_compressed(f, run_id=np.array(self.run_id), **arrays)
        # What is kept in memory is what bench.csv holds: the same rounding, the same types.
        row["run_id"] = self.run_id
        self.rows[key] = {c: _parse(c, _format(row.get(c, ""))) for c in COLUMNS}
        self._write()

    def run_rows(self) -> list[dict]:
        """The rows this run wrote (with those of the interrupted run it took over)."""
        return [r for r in self.rows.values() if r["run_id"] == self.run_id]

    def matrix_rows(self, keys) -> list[dict]:
        """The rows of ``keys`` that bench.csv holds, whichever run wrote them: the report's."""
        return [self.rows[k] for k in keys if k in self.rows]

    def complete(self) -> None:
        """Mark the run finished: the next run gets a new id."""
        self.marker.unlink(missing_ok=True)

    def _write(self) -> None:
        write_rows(self.csv_path, self.rows.values())

    def traces(self, rows: list[dict]) -> dict[tuple[str, str], dict[str, np.ndarray]]:
        """The traces of ``rows`` (the traced scenario's), by (solver, preset).

        A trace is taken only if the run that wrote it is the one that wrote its row, so that
        figures and bench.csv agree.
        """
        wanted = {(r["solver"], r["preset"]): r["run_id"] for r in rows}
        out = {}
        for path in sorted(self.trace_dir.glob("*@*.npz")) if self.trace_dir.exists() else []:
            solver, preset = path.stem.split("@")
            with np.load(path) as data:
                run_id = str(data["run_id"]) if "run_id" in data.files else None
                if run_id is not None and wanted.get((solver, preset)) == run_id:
                    out[(solver, preset)] = {k: data[k] for k in data.files if k != "run_id"}
        return out
