"""Defects 1 and 6 of issue 20 (the benchmark's folder): a link planted at any name
`python -m benchmarks` writes leaves its target alone, and a folder state it cannot use (a link, a
folder, a FIFO or a binary file where a file must be; a read-only ``traces/``) is one line and exit
status 2, or a warning and a kept row where the run can go on."""

import json
import os
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from benchmarks.__main__ import main
from benchmarks.bench_csv import read_rows
from benchmarks.bench_row import BenchRow
from benchmarks.measure import COLUMNS, RunResult
from benchmarks.run_keys import RunKey
from benchmarks.store import Store

#: Each test here starts processes: the integration tier (tests/tiers.py).
pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]
RUN = ["--solvers", "exact", "--scenarios", "situation-2", "--presets", "high"]
RUN += ["--max-steps", "20", "--replay-repeats", "0", "--repeats", "1"]
KEY = RunKey("exact", "high", "situation-2", 20, "cold")
HEADER = ",".join(COLUMNS) + "\n"  # an empty bench.csv: one that a run would read and use
MARKER = json.dumps({"run_id": "20261214T011209.722151Z", "matrix": {}})


@pytest.fixture
def victim(tmp_path):
    """A file outside --out, which no run may change."""
    path = tmp_path / "victim.txt"
    path.write_text("precious\n")
    return path


def _refused(out: Path, capsys) -> str:
    """Run the benchmark into ``out``: it must exit 2 with one line, which is returned."""
    capsys.readouterr()
    with pytest.raises(SystemExit) as info:
        main([*RUN, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert info.value.code == 2 and len(err.splitlines()) == 1, err
    assert err.startswith("benchmarks: error: ") and "Traceback" not in err
    return err


def _plant(path: Path, kind: str, victim: Path, text: str = "") -> None:
    if kind == "link":
        victim.write_text(text or victim.read_text())
        path.symlink_to(victim)
    elif kind == "hard link":
        os.link(victim, path)
    elif kind == "folder":
        path.mkdir()
        (path / "inside").write_text("kept\n")
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "binary":
        path.write_bytes(bytes(range(256)) * 4)


@pytest.mark.parametrize(
    "name, kind, says",
    [
        (".bench.lock", "link", "is a symbolic link (statadj never writes or reads through one)"),
        (".bench.lock", "hard link", "has other hard links (it would change them too)"),
        (".bench.lock", "folder", "is a folder, not a file"),
        (".bench.lock", "fifo", "is a FIFO, socket or device, not a regular file"),
        (".bench-run.json", "link", "is a symbolic link"),
        (".bench-run.json", "folder", "is a folder, not a file"),
        ("bench.csv", "link", "is a symbolic link"),
        ("bench.csv", "folder", "is a folder, not a file"),
        ("bench.csv", "binary", "is binary, not a bench.csv (CSV text)"),
    ],
)
def test_defect_1_and_6_a_file_the_benchmark_needs_that_is_no_file_is_one_line(
    name, kind, says, tmp_path, victim, capsys
):
    out = tmp_path / "out"
    out.mkdir()
    # The victim holds what the run would read there (a marker, an empty bench.csv): it is
    # refused for what it is, not for what it holds.
    text = {".bench-run.json": MARKER, "bench.csv": HEADER}.get(name, "")
    _plant(out / name, kind, victim, text)
    before = victim.read_bytes()
    err = _refused(out, capsys)
    assert f"{out / name} {says}" in err and (
        "choose another --out" in err or "move it away" in err
    )
    assert victim.read_bytes() == before
    assert sorted(p.name for p in out.iterdir()) <= sorted([name, ".bench.lock"])
    if kind == "folder":
        assert (out / name / "inside").read_text() == "kept\n"


def _holds(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_defect_1_and_6_a_run_writes_nothing_through_links_and_keeps_its_row_without_traces(
    tmp_path,
):
    """One real run, as root without the powers that ignore permissions: ``traces/`` read-only,
    ``failures/`` a link to another folder holding a file of the run's name, the report and a
    figure links to files outside."""
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (elsewhere / "exact@high@situation-2@20.npz").write_bytes(b"someone else's")
    (elsewhere / "exact@high.npz").write_bytes(b"someone else's trace")
    victims = {name: tmp_path / f"victim-{name}" for name in ("bench.md", "bench_clocks.png")}
    for name, target in victims.items():
        target.write_text("precious\n")
        (out / name).symlink_to(target)
    (out / "failures").symlink_to(elsewhere, target_is_directory=True)
    (out / "traces").mkdir(mode=0o555)
    kept = _holds(elsewhere)
    powerless = ["setpriv", "--bounding-set=-dac_override,-dac_read_search,-fowner"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [*powerless, sys.executable, "-m", "benchmarks", *RUN, "--out", str(out)]
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    # Each warning on a line of its own, after whatever the progress bar redrew.
    lines = [
        line[line.index("warning: ") :] for line in done.stderr.splitlines() if "warning: " in line
    ]
    assert "Traceback" not in done.stderr
    assert lines == [
        f"warning: {out / 'failures'} is a symbolic link (statadj never writes or reads through "
        "one): exact@high@situation-2@20's failure file left as it was (row kept)",
        f"warning: {out / 'traces' / 'exact@high.npz'} Permission denied: "
        "exact@high@situation-2@20's trace is not saved (row kept)",
    ]
    assert read_rows(out / "bench.csv")[KEY]["success"] is True  # the row is kept
    assert _holds(elsewhere) == kept and list((out / "traces").iterdir()) == []
    for name, target in victims.items():
        assert target.read_text() == "precious\n" and not (out / name).is_symlink()
    assert (out / "bench.md").read_text().startswith("#")


def _trace():
    return {"t": np.arange(3.0), "solve_time": np.ones(3)}


def _row() -> BenchRow:
    return BenchRow(**KEY._asdict(), success=True)


@pytest.mark.parametrize("kind", ["link to another folder", "file"])
def test_defect_1_and_6_traces_that_is_no_real_folder_keeps_the_row(tmp_path, kind):
    out, elsewhere = tmp_path / "out", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (elsewhere / "exact@high.npz").write_bytes(b"someone else's trace")
    if kind == "file":  # a file where a folder must be stops root too
        (out / "traces").write_text("not a folder\n")
    else:
        (out / "traces").symlink_to(elsewhere, target_is_directory=True)
    warnings = []
    store = Store(out, {}, warn=warnings.append)
    store.add(RunResult(_row(), _trace()))
    assert read_rows(out / "bench.csv")[KEY]["success"] is True
    says = {
        "file": "is a file, not a folder",
        "link to another folder": "is a symbolic link (statadj never writes or reads through one)",
    }[kind]
    assert warnings == [
        f"warning: {out / 'traces'} {says}: exact@high@situation-2@20's trace is not saved "
        "(row kept)"
    ]
    assert (elsewhere / "exact@high.npz").read_bytes() == b"someone else's trace"


def test_defect_1_a_name_that_would_leave_the_folder_is_not_written(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    warnings = []
    store = Store(out, {}, warn=warnings.append)
    store.add(RunResult(replace(_row(), preset="../../escaped"), _trace()))
    assert not (tmp_path / "escaped.npz").exists() and not list(tmp_path.glob("*.npz"))
    assert len(warnings) == 1 and "is not a plain file name" in warnings[0]
    assert KEY._replace(preset="../../escaped") in read_rows(out / "bench.csv")


def test_defect_6_a_damaged_or_foreign_trace_is_skipped(tmp_path):
    out = tmp_path / "out"
    (out / "traces").mkdir(parents=True)
    (out / "traces" / "exact@high@extra.npz").write_bytes(b"x")  # a name of no trace
    os.mkfifo(out / "traces" / "other@high.npz")  # np.load would wait for a writer for ever
    warnings = []
    store = Store(out, {}, warn=warnings.append)
    store.add(RunResult(_row(), _trace()))
    shutil.copy(out / "traces" / "exact@high.npz", tmp_path / "good.npz")
    (out / "traces" / "exact@high.npz").write_bytes(b"PK\x03\x04 damaged")
    rows = store.run_rows() + [{**_row().cells(), "solver": "other", "run_id": store.run_id}]
    assert store.traces(rows) == {}
    assert warnings == [
        f"warning: {out / 'traces' / 'exact@high.npz'} is unreadable (BadZipFile): not plotted"
    ]
    shutil.copy(tmp_path / "good.npz", out / "traces" / "exact@high.npz")
    assert list(store.traces(rows)) == [("exact", "high")]


def test_defect_6_a_report_that_cannot_be_written_is_one_line_and_keeps_the_rows(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "bench.md").mkdir(parents=True)
    with pytest.raises(SystemExit) as info:
        main([*RUN, "--out", str(out)])
    err = capsys.readouterr().err
    assert info.value.code == 2 and "Traceback" not in err
    assert err.splitlines()[-1] == (  # after the progress bar
        f"benchmarks: error: {out / 'bench.md'} is a folder, not a file: the report is not "
        f"written (the finished runs are in {out / 'bench.csv'}); make it writable, or choose "
        "another --out"
    )
    assert read_rows(out / "bench.csv")[KEY]["success"] is True


def test_defect_1_a_link_at_a_trace_or_failure_name_is_replaced_not_followed(tmp_path, victim):
    from statadj import BoundQP, SolverError

    out = tmp_path / "out"
    for folder in ("traces", "failures"):
        (out / folder).mkdir(parents=True)
    trace = out / "traces" / "exact@high.npz"
    failure = out / "failures" / "exact@high@situation-2@20.npz"
    for link in (trace, failure):
        link.symlink_to(victim)
    qp = BoundQP(np.eye(2), np.array([1.0, -1.0]), -np.ones(2), np.ones(2))
    error = SolverError("returned status 'max_iter'", solver="exact", step=3, qp=qp)
    warnings = []
    store = Store(out, {}, warn=warnings.append)
    store.add(RunResult(replace(_row(), success=False, failure=str(error)), _trace(), error))
    assert victim.read_text() == "precious\n" and warnings == []
    for path in (trace, failure):  # the run's own files, where the links were
        assert not path.is_symlink() and path.read_bytes()[:2] == b"PK"
