"""A sweep's folder on disk: ``sweep.json`` (its settings) and one Parquet file per chunk.

Chunks are written through a temporary file and a rename, so a chunk file is either complete or
absent; each carries the sweep's key and its chunk index in its Parquet metadata, so that a rerun
can tell its own finished chunks from damaged or foreign files.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from statadj.atomic import atomic_write, atomic_write_bytes
from statadj.exceptions import DependencyError, InputError
from statadj.sweep.grid import SweepSpec

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["SweepFolder", "read_sweep", "iter_chunks", "MANIFEST", "FORMAT"]

#: Name of the settings file that marks a folder as a sweep's.
MANIFEST = "sweep.json"
#: Format tag in the manifest and in every chunk file's Parquet metadata.
FORMAT = "statadj-sweep/1"
_CHUNK_RE = re.compile(r"^chunk-(\d{6})\.parquet$")


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise DependencyError(
            "statadj sweep writes Parquet and needs pyarrow: pip install 'statadj[dask]'"
        ) from None
    return pa, pq


class SweepFolder:
    """A sweep's output folder: the manifest and one Parquet file per finished chunk."""

    def __init__(self, out: Path, spec: SweepSpec) -> None:
        self.out = out
        self.spec = spec
        self.manifest = out / MANIFEST
        self.done: set[int] = set()
        pa, self._pq = _pyarrow()
        self._pa = pa
        if self.manifest.exists():
            self._check_manifest()
        elif out.exists() and not out.is_dir():
            raise InputError(f"--out {out} is a file, not a folder")
        elif out.exists() and any(out.iterdir()):
            raise InputError(
                f"{out} is not a statadj sweep folder (it holds files but no {MANIFEST}); "
                "choose a new or empty folder"
            )
        else:
            out.mkdir(parents=True, exist_ok=True)
            record = {"format": FORMAT, "key": spec.key, "spec": spec.to_dict()}
            atomic_write_bytes(self.manifest, json.dumps(record, indent=1).encode())
        for path in sorted(out.iterdir()):
            if path.name.startswith(".chunk-") and path.name.endswith(".tmp"):
                path.unlink()  # half a write of an interrupted run: never renamed, redo it
            elif path.name.startswith("chunk-"):
                self.done.add(self._check_chunk(path))

    def _check_manifest(self) -> None:
        try:
            record = json.loads(self.manifest.read_text())
            found = SweepSpec.from_dict(record["spec"])
            ok = record["format"] == FORMAT
        except (ValueError, KeyError, TypeError, AttributeError):
            raise InputError(
                f"{self.manifest} is corrupt or not a statadj sweep's; choose a new folder"
            ) from None
        if not ok:
            raise InputError(f"{self.manifest} is of format {record['format']!r}, not {FORMAT}")
        if found != self.spec:
            mine, theirs = self.spec.to_dict(), found.to_dict()
            diff = [f"{k} {theirs[k]!r} (now {mine[k]!r})" for k in mine if mine[k] != theirs[k]]
            raise InputError(
                f"{self.out} holds another sweep ({'; '.join(diff)}); rerun with its settings to "
                "resume it, or choose a new --out"
            )

    def _check_chunk(self, path: Path) -> int:
        match = _CHUNK_RE.match(path.name)
        why = "its name is not chunk-NNNNNN.parquet"
        if match:
            c = int(match.group(1))
            try:
                meta = self._pq.read_metadata(path)
                stamp = json.loads((meta.metadata or {}).get(b"statadj.sweep", b"{}"))
            except Exception as exc:  # pyarrow raises several types for a damaged file
                why = f"it is not a readable Parquet file ({type(exc).__name__})"
            else:
                start, stop = self.spec.chunk_range(c) if c < self.spec.chunks else (0, -1)
                if stamp.get("key") != self.spec.key or stamp.get("chunk") != c:
                    why = "it is not a chunk of this sweep"
                elif meta.num_rows != stop - start:
                    why = f"it has {meta.num_rows} rows, not {stop - start}"
                else:
                    return c
        raise InputError(f"{path} is corrupt ({why}); delete it and rerun to recompute it")

    def write(self, c: int, cols: dict[str, np.ndarray]) -> None:
        """Write chunk c atomically (:func:`statadj.atomic.atomic_write`)."""
        table = self._pa.table(cols)
        stamp = json.dumps({"format": FORMAT, "key": self.spec.key, "chunk": c})
        table = table.replace_schema_metadata({"statadj.sweep": stamp})
        path = self.out / f"chunk-{c:06d}.parquet"
        with atomic_write(path, "wb") as f:
            self._pq.write_table(table, f)
        self.done.add(c)


def _chunk_files(out: Path) -> list[Path]:
    files = sorted(p for p in out.glob("chunk-*.parquet") if _CHUNK_RE.match(p.name))
    if not files:
        raise InputError(f"{out} holds no sweep chunks")
    return files


def _wanted(columns: Sequence[str] | None) -> list[str] | None:
    return None if columns is None else ["row", *(c for c in columns if c != "row")]


def read_sweep(out: str | Path, columns: Sequence[str] | None = None) -> pd.DataFrame:
    """The rows of the sweep in folder ``out`` as a pandas DataFrame sorted by ``row``.

    ``columns`` reads only those (``row`` is always read); default: every column
    (:func:`statadj.sweep.grid.columns`).
    """
    pa, pq = _pyarrow()
    files = _chunk_files(Path(out))
    table = pa.concat_tables([pq.read_table(p, columns=_wanted(columns)) for p in files])
    return table.to_pandas().sort_values("row", kind="stable").reset_index(drop=True)


def iter_chunks(out: str | Path, columns: Sequence[str] | None = None) -> Iterator[pd.DataFrame]:
    """The chunks of the sweep in ``out``, one DataFrame each, in row order (memory: one chunk).

    ``columns`` as in :func:`read_sweep`.
    """
    _, pq = _pyarrow()
    for path in _chunk_files(Path(out)):
        yield pq.read_table(path, columns=_wanted(columns)).to_pandas()
