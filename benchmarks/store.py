"""Benchmark results on disk: bench.csv rewritten atomically after every finished run.

A run that is interrupted keeps every row already written; the next run reads them back and skips
their (solver, preset, scenario, n_steps) keys. Traces for the figures live beside, one file per
(solver, preset).
"""

from __future__ import annotations

import csv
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
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _key(row: dict) -> tuple[str, str, str, int]:
    return (row["solver"], row["preset"], row["scenario"], int(row["n_steps"]))


class Store:
    """The rows of ``out_dir/bench.csv`` and the traces in ``out_dir/traces/``."""

    def __init__(self, out_dir: str | Path) -> None:
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.csv_path = self.out_dir / "bench.csv"
        self.trace_dir = self.out_dir / "traces"
        self.rows: dict[tuple, dict] = {}
        if self.csv_path.exists():
            with self.csv_path.open(newline="") as f:
                for row in csv.DictReader(f):
                    self.rows[_key(row)] = row

    def __contains__(self, key: tuple) -> bool:
        return key in self.rows

    def add(self, row: dict, trace: dict | None = None) -> None:
        """Record one finished run and rewrite bench.csv atomically."""
        if trace:
            self.trace_dir.mkdir(exist_ok=True)
            path = self.trace_dir / f"{row['solver']}@{row['preset']}.npz"
            tmp = path.with_suffix(".tmp.npz")
            np.savez_compressed(
                tmp, **{k: np.asarray(v, dtype=np.float32) for k, v in trace.items()}
            )
            os.replace(tmp, path)
        self.rows[_key(row)] = row
        self._write()

    def _write(self) -> None:
        import io

        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        for row in sorted(self.rows.values(), key=lambda r: _key(r)):
            writer.writerow(row)
        atomic_write_text(self.csv_path, buf.getvalue())

    def traces(self) -> dict[tuple[str, str], dict[str, np.ndarray]]:
        """Every stored trace, by (solver, preset)."""
        out = {}
        for path in sorted(self.trace_dir.glob("*@*.npz")) if self.trace_dir.exists() else []:
            solver, preset = path.stem.split("@")
            with np.load(path) as data:
                out[(solver, preset)] = {k: data[k] for k in data.files}
        return out
