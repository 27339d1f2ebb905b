"""statadj.sweep.store: a sweep's folder, its manifest and its chunk files."""

import pytest

from statadj import InputError
from statadj.sweep.run import sweep
from statadj.sweep.store import read_sweep

pytest.importorskip("pyarrow")

#: 2 λ × 1 τ × 2 κ × 3 pairs = 12 rows, 3 chunks of 4.
GRID = dict(n=3, lam=[1.0, 2.0], tau=[1.0], kappa=[2.0, 4.0])


def test_foreign_or_corrupt_folders_give_one_line_errors(tmp_path):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not a statadj sweep folder"):
        sweep(foreign, chunk=4, **GRID)

    out = tmp_path / "s"
    sweep(out, chunk=4, **GRID)
    with pytest.raises(InputError, match=r"holds another sweep \(n 3 \(now 4\)\)"):
        sweep(out, chunk=4, **{**GRID, "n": 4})
    other = tmp_path / "other"
    sweep(other, chunk=4, **{**GRID, "seed": 1})
    good = (out / "chunk-000001.parquet").read_bytes()
    (out / "chunk-000001.parquet").write_bytes((other / "chunk-000001.parquet").read_bytes())
    with pytest.raises(InputError, match="chunk-000001.parquet is corrupt .it is not a chunk of"):
        sweep(out, chunk=4, **GRID)
    (out / "chunk-000001.parquet").write_bytes(good[: len(good) // 2])
    with pytest.raises(InputError, match="not a readable Parquet file.*delete it and rerun"):
        sweep(out, chunk=4, **GRID)
    (out / "chunk-000001.parquet").unlink()
    (out / "sweep.json").write_text("{not json")
    with pytest.raises(InputError, match="sweep.json is corrupt"):
        sweep(out, chunk=4, **GRID)


def test_read_sweep_reads_some_columns_or_says_there_is_nothing(tmp_path):
    sweep(tmp_path / "s", chunk=5, **GRID)
    rows = read_sweep(tmp_path / "s", columns=["final_error"])
    assert list(rows.columns) == ["row", "final_error"] and rows["row"].tolist() == list(range(12))
    with pytest.raises(InputError, match="holds no sweep chunks"):
        read_sweep(tmp_path)
