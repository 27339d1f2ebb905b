"""Benchmark results on disk: bench.csv rewritten atomically after every finished run.

One row per :class:`~benchmarks.run_keys.RunKey` (solver, preset, scenario, n_steps, start,
repeat), the latest run of that key, stamped with its run id (bench.csv is read and written by
:mod:`benchmarks.bench_csv`, which refuses an older benchmark's file: its rows cannot be resumed
as this one's); an invocation skips the keys bench.csv holds (all of them again with ``rerun``),
and an interrupted one leaves a marker that the next run of the same matrix resumes from.
Traces live in ``traces/``, failed QPs in ``failures/``; the folder is locked while in use
(:class:`FolderLock`), and a damaged or foreign file is refused in one line
(:class:`~benchmarks.bench_csv.StoreError`).

Nothing here writes through a symbolic link or outside the folder (issue 20): bench.csv, the
marker, the traces and the failures are replaced atomically (a link at their name is replaced,
never followed: :mod:`statadj.atomic`), the lock is opened with ``O_NOFOLLOW``, ``traces/`` and
``failures/`` must be real folders, and a file name made of solver, preset and scenario names must
be a plain name. A link, a folder or a binary file where a file must be is refused in one line; a
trace or a failure QP that cannot be written is a warning, never a lost row.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import json
import os
import re
import stat
import sys
from pathlib import Path

import numpy as np

from benchmarks.bench_csv import (
    RUN_ID,
    StoreError,
    format_cell,
    parse_cell,
    read_rows,
    unusable,
    write_rows,
)
from benchmarks.measure import COLUMNS, RunResult
from benchmarks.run_keys import RunKey
from statadj import SolverError
from statadj.atomic import (
    FileLock,
    atomic_write,
    atomic_write_text,
    child,
    read_regular,
    real_folder,
)
from statadj.engine.resources import MEMORY_SHARE_ENV

__all__ = ["TIMED_OUT", "FolderLock", "Store", "failure_path", "timed_out_after"]

#: The failure of a run whose worker exceeded a time limit (seconds, then the phase: "" for the
#: run itself, " warming up", " replaying"); a row that names one is run again by a later
#: invocation whose limit for that phase is larger (:class:`Store`'s ``retry``).
TIMED_OUT = "timed out after {:g} s{}"
_TIMED_OUT = re.compile(r"timed out after (\S+) s( warming up| starting| replaying)?")


def timed_out_after(failure: str) -> tuple[float, str] | None:
    """``(limit, phase)`` of a failure that is (or was skipped after) a timeout, else None."""
    match = _TIMED_OUT.search(failure or "")
    if match is None:
        return None
    try:
        return float(match.group(1)), (match.group(2) or "").strip()
    except ValueError:
        return None


def failure_path(out_dir: Path, key: RunKey) -> Path:
    """Where the failed run ``key``'s QP is saved: ``failures/solver@preset@scenario@N.npz``
    for the solver's default start, ``…@N@start.npz`` for another arm; ValueError if the names
    would put it outside ``failures/``."""
    return child(Path(out_dir) / "failures", key.name + ".npz")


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
        self._lock = FileLock(self.path)

    def __enter__(self) -> FolderLock:
        try:
            holder = self._lock.try_acquire()
        except OSError as exc:
            raise unusable(self.path, exc, "remove it (the benchmark makes its own lock)") from None
        if holder is not None:
            message = (
                f"{self.path.parent} is in use by another benchmark run ({holder}); "
                "it never overwrites that run's rows"
            )
            if not self.wait:
                self._lock.release()
                raise StoreError(f"{message}: wait for it, or choose another --out")
            if self.on_wait is not None:
                self.on_wait(f"waiting: {message}")
            try:
                self._lock.wait()
            except BaseException:  # Ctrl-C while waiting
                self._lock.release()
                raise
        return self

    def __exit__(self, *exc) -> None:
        self._lock.release()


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
    retry : callable, optional
        ``retry(limit, phase)`` for a row of another run that timed out (:func:`timed_out_after`):
        True runs it again (the runner's: when this run's limit for that phase is larger).
    warn : callable, optional
        Called with a one-line message when a trace or a failure QP cannot be written (the row
        is kept); default: print it to stderr.

    Raises
    ------
    StoreError
        bench.csv or the marker is damaged, foreign, binary or no regular file.
    """

    def __init__(
        self,
        out_dir: str | Path,
        matrix: dict | None = None,
        rerun: bool = False,
        retry=None,
        warn=None,
    ):
        self.out_dir = Path(out_dir)
        self.csv_path = self.out_dir / "bench.csv"
        self.trace_dir = self.out_dir / "traces"
        self.marker = self.out_dir / ".bench-run.json"
        self.rerun = rerun
        self.retry = retry
        self.warn = warn or (lambda message: print(message, file=sys.stderr))
        self.rows: dict[RunKey, dict] = (
            read_rows(self.csv_path) if os.path.lexists(self.csv_path) else {}
        )
        matrix = matrix or {}
        previous = self._read_marker()
        self.resumed = previous.get("matrix") == matrix
        self.run_id = (
            previous["run_id"]
            if self.resumed
            else dt.datetime.now(dt.timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")
        )
        self._save(self.marker, lambda: json.dumps({"run_id": self.run_id, "matrix": matrix}))

    def _save(self, path: Path, text) -> None:
        """Write ``text()`` to ``path`` atomically; StoreError in one line if it cannot be."""
        try:
            atomic_write_text(path, text(), newline="")
        except OSError as exc:
            raise unusable(path, exc, "make it writable") from None

    def _read_marker(self) -> dict:
        if not os.path.lexists(self.marker):
            return {}
        try:
            data = read_regular(self.marker)
        except OSError as exc:
            raise unusable(self.marker, exc, "remove it") from None
        try:
            previous = json.loads(data)
            if not (isinstance(previous, dict) and RUN_ID.match(previous["run_id"])):
                raise ValueError("no run id")
            return previous
        except (ValueError, KeyError, TypeError) as exc:
            raise StoreError(
                f"{self.marker} is corrupt ({exc}): delete it to start afresh (the finished "
                "rows in bench.csv are kept)"
            ) from None

    def finished(self, key: RunKey) -> bool:
        """True when ``key`` needs no run: bench.csv has it (from this run, with ``rerun``), it
        is no failure that an older benchmark recorded for a bad ``STATADJ_MEMORY_SHARE`` (an
        error of the environment, now refused before any run), and no timeout of another run
        that ``retry`` runs again."""
        row = self.rows.get(key)
        if row is None or (self.rerun and row["run_id"] != self.run_id):
            return False
        if f"{MEMORY_SHARE_ENV} = " in str(row["failure"]):  # the environment's error: run again
            return False
        limit = timed_out_after(row["failure"]) if not row["success"] else None
        return (
            limit is None or row["run_id"] == self.run_id or not (self.retry and self.retry(*limit))
        )

    def add(self, run: RunResult) -> None:
        """Record one finished run and rewrite bench.csv atomically.

        A run failed on a QP (``run.failure``, a :class:`~statadj.SolverError` carrying it) has
        that QP saved at :func:`failure_path` (``statadj replay`` re-solves it); a successful run
        removes the key's earlier failure file. The row is written first: a trace or a failure QP
        that cannot be written (a read-only ``traces/``, say) is a warning.
        """
        row, trace, error = run.row.cells(), run.trace, run.failure
        key = RunKey.of(row)
        # What is kept in memory is what bench.csv holds: the same rounding, the same types.
        row["run_id"] = self.run_id
        self.rows[key] = {c: parse_cell(c, format_cell(row.get(c, ""))) for c in COLUMNS}
        self._write()
        run = key.name
        try:
            self._save_failure(key, error, row)
        except (OSError, ValueError) as exc:
            self.warn(f"warning: {_why(exc)}: {run}'s failure file left as it was (row kept)")
        if trace:
            try:
                self._save_trace(row, trace)
            except (OSError, ValueError) as exc:
                self.warn(f"warning: {_why(exc)}: {run}'s trace is not saved (row kept)")

    def _save_failure(self, key: RunKey, error: SolverError | None, row: dict) -> None:
        saving = error is not None and error.qp is not None
        if not (saving or os.path.lexists(self.out_dir / "failures")):
            return
        failed = failure_path(self.out_dir, key)
        real_folder(failed.parent, create=saving)  # no link to another folder
        if saving:
            error.save(failed, preset=row["preset"], scenario=row["scenario"])
        else:
            failed.unlink(missing_ok=True)

    def _save_trace(self, row: dict, trace: dict) -> None:
        path = child(
            real_folder(self.trace_dir, create=True), f"{row['solver']}@{row['preset']}.npz"
        )
        arrays = {k: np.asarray(v, dtype=np.float32) for k, v in trace.items()}
        with atomic_write(path, "wb") as f:  # its temporary file is outside traces()'s glob
            np.savez_compressed(f, run_id=np.array(self.run_id), **arrays)

    def failure_files(self, rows: list[dict]) -> list[Path]:
        """The saved QPs (:func:`failure_path`) of the failed ``rows`` that are there, regular
        files: what ``statadj replay`` can re-solve; a failure that could not be saved (a
        warning said so) or that had no QP is not among them."""
        found = []
        for row in rows:
            if row["success"]:
                continue
            with contextlib.suppress(OSError, ValueError):
                path = failure_path(self.out_dir, RunKey.of(row))
                if stat.S_ISREG(os.lstat(path).st_mode):
                    found.append(path)
        return found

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
        try:
            write_rows(self.csv_path, self.rows.values())
        except OSError as exc:
            raise unusable(self.csv_path, exc, "make it writable") from None

    def traces(self, rows: list[dict]) -> dict[tuple[str, str], dict[str, np.ndarray]]:
        """The traces of ``rows`` (the traced scenario's), by (solver, preset).

        A trace is taken only if the run that wrote it is the one that wrote its row, so that
        figures and bench.csv agree; a link, a FIFO, a foreign name or an unreadable file is
        skipped.
        """
        wanted = {(r["solver"], r["preset"]): r["run_id"] for r in rows}
        out = {}
        try:
            paths = sorted(real_folder(self.trace_dir).glob("*@*.npz"))
        except OSError:  # absent, or no real folder: no traces
            paths = []
        for path in paths:
            names = tuple(path.stem.split("@"))
            regular = path.is_file() and not path.is_symlink()  # a FIFO would block np.load
            if len(names) != 2 or not regular or wanted.get(names) is None:
                continue
            try:
                with np.load(path) as data:
                    run_id = str(data["run_id"]) if "run_id" in data.files else None
                    if wanted[names] == run_id:
                        out[names] = {k: data[k] for k in data.files if k != "run_id"}
            except Exception as exc:  # numpy raises several types for a damaged file
                self.warn(f"warning: {path} is unreadable ({type(exc).__name__}): not plotted")
        return out


def _why(exc: Exception) -> str:
    """An OSError or ValueError in a few words: ``PATH: reason``."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename} {exc.strerror or exc}"
    return str(exc)
