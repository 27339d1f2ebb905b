"""Benchmark results on disk: bench.csv rewritten atomically after every finished run.

Each run has an id, stamped on its rows and traces, and leaves a marker file (``.bench-run.json``,
holding the id and the run's matrix) until it completes. A new run replaces older rows one by one
as its own finish, so bench.csv always holds every finished result, and the report and figures are
made from the current run's rows and traces alone. When a run is interrupted, the marker stays;
the next run of the same matrix takes over its id and skips the rows it already finished. Traces
for the figures live beside, one file per (solver, preset).
"""

from __future__ import annotations

import csv
import datetime as dt
import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from benchmarks.measure import COLUMNS

__all__ = ["Store", "atomic_write_text"]


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename: never half a file."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would hide the results from other users
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _key(row: dict) -> tuple[str, str, str, int]:
    return (row["solver"], row["preset"], row["scenario"], int(row["n_steps"]))


class Store:
    """The rows of ``out_dir/bench.csv`` and the traces in ``out_dir/traces/``.

    Parameters
    ----------
    out_dir : path
        Output folder, created if missing.
    matrix : dict
        What the run covers (solvers, presets, scenarios, step cap): a run resumes an interrupted
        one only if the two matrices are equal.
    resume : bool
        Take over an interrupted run of the same matrix (default); False starts afresh.
    """

    def __init__(self, out_dir: str | Path, matrix: dict | None = None, resume: bool = True):
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.csv_path = self.out_dir / "bench.csv"
        self.trace_dir = self.out_dir / "traces"
        self.marker = self.out_dir / ".bench-run.json"
        self.rows: dict[tuple, dict] = {}
        if self.csv_path.exists():
            with self.csv_path.open(newline="") as f:
                for row in csv.DictReader(f):
                    self.rows[_key(row)] = row
        matrix = matrix or {}
        previous = json.loads(self.marker.read_text()) if self.marker.exists() else {}
        self.resumed = resume and previous.get("matrix") == matrix
        self.run_id = (
            previous["run_id"]
            if self.resumed
            else dt.datetime.now(dt.timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")
        )
        atomic_write_text(self.marker, json.dumps({"run_id": self.run_id, "matrix": matrix}))

    def finished(self, key: tuple) -> bool:
        """True when this run (or the interrupted one it resumes) already has ``key``."""
        row = self.rows.get(key)
        return row is not None and row.get("run_id") == self.run_id

    def add(self, row: dict, trace: dict | None = None) -> None:
        """Record one finished run and rewrite bench.csv atomically."""
        if trace:
            self.trace_dir.mkdir(exist_ok=True)
            path = self.trace_dir / f"{row['solver']}@{row['preset']}.npz"
            tmp = self.trace_dir / f".{path.name}.tmp"  # outside traces()'s glob until renamed
            arrays = {k: np.asarray(v, dtype=np.float32) for k, v in trace.items()}
            with tmp.open("wb") as f:
                np.savez_compressed(f, run_id=np.array(self.run_id), **arrays)
            os.replace(tmp, path)
        self.rows[_key(row)] = {**row, "run_id": self.run_id}
        self._write()

    def run_rows(self) -> list[dict]:
        """The rows of this run (with those of the interrupted run it resumes): the report's."""
        return [r for r in self.rows.values() if r.get("run_id") == self.run_id]

    def complete(self) -> None:
        """Mark the run finished: the next run starts afresh."""
        self.marker.unlink(missing_ok=True)

    def _write(self) -> None:
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        for row in sorted(self.rows.values(), key=_key):
            writer.writerow(row)
        atomic_write_text(self.csv_path, buf.getvalue())

    def traces(self) -> dict[tuple[str, str], dict[str, np.ndarray]]:
        """This run's traces, by (solver, preset); those of earlier runs are left out."""
        out = {}
        for path in sorted(self.trace_dir.glob("*@*.npz")) if self.trace_dir.exists() else []:
            solver, preset = path.stem.split("@")
            with np.load(path) as data:
                if "run_id" in data.files and str(data["run_id"]) == self.run_id:
                    out[(solver, preset)] = {k: data[k] for k in data.files if k != "run_id"}
        return out
