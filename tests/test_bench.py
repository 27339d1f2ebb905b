"""The benchmark harness: smoke run, crash isolation, timeouts and resume (issue 4)."""

import csv
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from benchmarks.__main__ import main
from benchmarks.bench_csv import write_rows
from benchmarks.bench_entries import E47_CLOCK, E47_ENGINE, E47_ENGINE_CLOCK, default_start
from benchmarks.matrix import REPLAY_REPEATS, Matrix
from benchmarks.measure import COLUMNS
from benchmarks.results import Results
from tests.inline import run_inline

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ["--scenarios", "situation-2", "--max-steps", "50", "--presets", "high", "--repeats", "1"]


def _rows(out):
    """bench.csv's header and its rows, typed ("" for a blank cell)."""
    with (out / "bench.csv").open() as f:
        header = f.readline().rstrip("\n").split(",")
    return header, Results.read(out / "bench.csv").records()


@pytest.mark.integration
def test_smoke_run_writes_csv_and_report(tmp_path):
    assert main(["--solvers", "e47,exact", *SMOKE, "--out", str(tmp_path)]) == 0
    fields, rows = _rows(tmp_path)
    assert fields == COLUMNS
    assert sorted(r["solver"] for r in rows) == ["e47", "exact"]
    for r in rows:
        assert r["success"] is True and r["n_steps"] == 50, r
        assert r["max_dev_exact"] < 1e-8
        assert r["step_time_median_us"] > 0
        assert r["replay_repeats"] == REPLAY_REPEATS and r["replay_wall_median_us"] > 0
    report = (tmp_path / "bench.md").read_text()
    assert "`e47`" in report and "`exact`" in report
    assert "## Machine" in report and "## Ranking at `high`" in report
    assert (tmp_path / "bench_time.png").stat().st_size > 0
    assert (tmp_path / "bench_accuracy.png").stat().st_size > 0
    assert (tmp_path / "bench_clocks.png").stat().st_size > 0
    assert "## Where the time goes (at `high`)" in report and "![bench_clocks.png]" in report


@pytest.mark.integration
def test_crashing_solver_is_a_failure_and_others_are_kept(tmp_path):
    args = [
        "--plugin",
        "tests.bench_plugin",
        "--solvers",
        "crash,e47",
        "--scenarios",
        "situation-2,situation-3",
        "--max-steps",
        "20",
        "--presets",
        "high",
        "--out",
        str(tmp_path),
    ]
    assert main(args) == 0
    _, rows = _rows(tmp_path)
    crash = [r for r in rows if r["solver"] == "crash"]
    e47 = [r for r in rows if r["solver"] == "e47"]
    assert len(crash) == 2 and not any(r["success"] for r in crash)
    assert all("worker process died (exit code 70)" in r["failure"] for r in crash)
    assert len(e47) == 2 and all(r["success"] is True for r in e47)
    assert "worker process died" in (tmp_path / "bench.md").read_text()


@pytest.mark.integration
def test_hanging_solver_times_out_once_and_its_other_runs_are_skipped(tmp_path):
    args = [
        "--plugin",
        "tests.bench_plugin",
        "--solvers",
        "hang,e47",
        "--scenarios",
        "situation-2,situation-3",
        "--max-steps",
        "5",
        "--presets",
        "high",
        "--timeout",
        "10",
        # hang hangs in its warm-up; e47's worker must start, warm up and compile its kernel loop
        # (not cached on disk: benchmarks.sequence_replay) within it on a loaded machine too
        "--setup-timeout",
        "10",
        "--out",
        str(tmp_path),
    ]
    t0 = time.monotonic()
    assert main(args) == 0
    assert time.monotonic() - t0 < 60  # one timeout of 10 s, not one per run
    _, rows = _rows(tmp_path)
    hang = {r["scenario"]: r["failure"] for r in rows if r["solver"] == "hang"}
    assert hang == {
        "situation-2": "timed out after 10 s warming up",
        "situation-3": "skipped: hang hung on high:situation-2 (timed out after 10 s warming up)",
    }
    assert all(r["success"] is True for r in rows if r["solver"] == "e47")


@pytest.mark.integration
def test_report_and_figures_cover_this_run_only(tmp_path, inline_runner):
    assert main(["--solvers", "e47,daqp", *SMOKE, "--out", str(tmp_path)]) == 0
    assert main(["--solvers", "exact", *SMOKE, "--out", str(tmp_path)]) == 0
    _, rows = _rows(tmp_path)
    assert sorted(r["solver"] for r in rows) == ["daqp", "e47", "exact"]  # nothing is lost
    report = (tmp_path / "bench.md").read_text()
    assert "`exact`" in report and "`e47`" not in report and "`daqp`" not in report


@pytest.mark.integration
def test_interrupted_run_resumes_without_recomputing(tmp_path):
    # A real interruption: the run is killed (with its workers) while `hang` holds it up.
    args = [
        sys.executable,
        "-m",
        "benchmarks",
        "--plugin",
        "tests.bench_plugin",
        "--solvers",
        "e47,hang",
        *SMOKE,
        "--out",
        str(tmp_path),
    ]
    proc = subprocess.Popen(
        [*args, "--timeout", "600"],
        cwd=ROOT,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while not (tmp_path / "bench.csv").exists():
            assert time.monotonic() < deadline and proc.poll() is None
            time.sleep(0.1)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    fields, rows = _rows(tmp_path)
    assert [r["solver"] for r in rows] == ["e47"]
    assert fields == COLUMNS
    rows[0]["step_time_median_us"] = 123456.0  # a marker no real run produces
    write_rows(tmp_path / "bench.csv", rows)

    # hang hangs in its warm-up; the worker's start-up, under the same limit, must fit in it on a
    # loaded machine too (at 3 s, CI's 2-core machine timed out starting)
    limits = ["--timeout", "3", "--setup-timeout", "10"]
    done = subprocess.run([*args, *limits], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "resuming the interrupted run" in done.stderr
    _, rows = _rows(tmp_path)
    by_solver = {r["solver"]: r for r in rows}
    assert by_solver["e47"]["step_time_median_us"] == 123456.0
    assert by_solver["hang"]["failure"] == "timed out after 10 s warming up"
    assert not (tmp_path / ".bench-run.json").exists()


def test_completed_run_is_skipped_unless_rerun(tmp_path, capsys, inline_runner, no_figures):
    assert main(["--solvers", "e47", *SMOKE, "--out", str(tmp_path)]) == 0
    (first,) = _rows(tmp_path)[1]
    assert main(["--solvers", "e47", *SMOKE, "--out", str(tmp_path)]) == 0
    assert "2 of 2 runs are already in" in capsys.readouterr().err  # its default and cold arm
    (same,) = _rows(tmp_path)[1]
    assert same == first
    assert main(["--solvers", "e47", *SMOKE, "--rerun", "--out", str(tmp_path)]) == 0
    (second,) = _rows(tmp_path)[1]
    assert second["run_id"] > first["run_id"]


def _bad_out_dir(tmp_path):
    """A folder this process cannot create: under a file (writable or not, even for root)."""
    (tmp_path / "file").write_text("x")
    return str(tmp_path / "file" / "sub")


@pytest.mark.parametrize(
    ("bad", "says"),
    [
        (["--solvers", "nosuch"], "unknown solver 'nosuch'"),
        (["--solvers", "daqp.engine"], "unknown solver 'daqp.engine'"),  # E47's engine only
        (["--presets", "ultra"], "unknown preset 'ultra'"),
        (["--scenarios", "situation-9"], "unknown scenario 'situation-9'"),
        (["--max-steps", "0"], "--max-steps: must be >= 1"),
        (["--seed", "-1"], "--seed: must be >= 0"),
        (["--random", "-2"], "--random: must be >= 0"),
        (["--timeout", "0"], "--timeout: must be a finite number of seconds > 0"),
        (["--timeout", "nan"], "--timeout: must be a finite number of seconds > 0"),
        (["--timeout", "-5"], "--timeout: must be a finite number of seconds > 0"),
        (["--solvers", ""], "--solvers: is empty"),
        (["--presets", ","], "--presets: is empty"),
        (["--out", "README.md"], "'README.md' is a file"),
        (["--out", "FILE/sub"], "is a file, so"),
        (
            ["--plugin", "statadj_no_such_plugin"],
            "--plugin: cannot import 'statadj_no_such_plugin'",
        ),
        (["--families", "paper,nosuch"], "unknown family 'nosuch'"),
        (["--urdf-pairs", "-1"], "--urdf-pairs: must be >= 0"),
        (["--replay-repeats", "-1"], "--replay-repeats: must be >= 0"),
    ],
)
def test_bad_options_exit_2(bad, says, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    bad = [_bad_out_dir(tmp_path) if a == "FILE/sub" else a for a in bad]
    if "--out" not in bad:
        bad += ["--out", str(tmp_path / "out")]
    with pytest.raises(SystemExit) as info:
        main(bad)
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("benchmarks: error: ") and len(err.splitlines()) == 1, err
    assert says in err
    assert not (tmp_path / "out").exists()  # nothing is written for a bad command


def test_unwritable_out_is_one_line(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    target = locked if not os.access(locked, os.W_OK) else Path("/proc/1/statadj-bench")
    with pytest.raises(SystemExit) as info:  # root may write anywhere: /proc/1 it may not
        main(["--out", str(target)])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "permission denied" in err and len(err.splitlines()) == 1


@pytest.fixture(scope="module")
def good_csv(tmp_path_factory):
    """The bench.csv of one e47 smoke run (computed once for the tests that damage it)."""
    out = tmp_path_factory.mktemp("good")
    with pytest.MonkeyPatch.context() as monkeypatch:
        run_inline(monkeypatch)
        assert main(["--solvers", "e47", *SMOKE, "--out", str(out)]) == 0
    return (out / "bench.csv").read_text()


@pytest.mark.parametrize(
    ("damage", "says"),
    [
        (lambda t: t[: t.rindex(",") + 5], "is truncated"),  # cut inside the last field
        (lambda t: t[: t.index(",True,") + 6] + "\n", "fields, the header"),  # a row cut short
        (lambda t: t.replace(",True,", ",Tru,"), "is 'Tru', not True or False"),
        (lambda t: t.replace(",50,", ",5x,"), "invalid literal"),
        (lambda t: "a,b,c\n1,2,3\n", "is not a bench.csv of this benchmark"),
    ],
)
def test_damaged_bench_csv_is_refused_in_one_line(damage, says, good_csv, tmp_path, capsys):
    text = good_csv
    (tmp_path / "bench.csv").write_text(damage(text))
    capsys.readouterr()
    with pytest.raises(SystemExit) as info:
        main(["--solvers", "e47", *SMOKE, "--out", str(tmp_path)])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(tmp_path / "bench.csv") in err, err
    assert says in err
    assert "move it away" in err or "restore it" in err
    assert (tmp_path / "bench.csv").read_text() == damage(text)  # left as it was


def test_the_row_dataclass_is_the_schema(tmp_path):
    """BenchRow's fields are bench.csv's columns and their types; a cell no column names is an
    error where the row is built, and a row goes to disk and back as its cells."""
    import dataclasses

    from benchmarks.bench_csv import read_rows, write_rows
    from benchmarks.bench_row import COLUMN_TYPES, COLUMNS, BenchRow
    from benchmarks.run_keys import KEY, RunKey

    assert [f.name for f in dataclasses.fields(BenchRow)] == COLUMNS
    assert COLUMN_TYPES["n_steps"] is int and COLUMN_TYPES["final_error"] is float
    assert COLUMN_TYPES["success"] is bool and COLUMN_TYPES["failure"] is str
    assert COLUMNS[: len(KEY)] != list(KEY)  # family and robot sit between scenario and n_steps
    with pytest.raises(TypeError, match="final_eror"):
        BenchRow(solver="e47", preset="high", scenario="s", n_steps=5, start="warm", final_eror=1)
    row = BenchRow(
        solver="e47", preset="high", scenario="s", n_steps=5, start="warm", success=True,
        final_error=1.25e-7, failure="", run_id="20261221T000000.000000Z",
    )  # fmt: skip
    write_rows(tmp_path / "bench.csv", [row.cells()])
    back = read_rows(tmp_path / "bench.csv")[RunKey.of(row.cells())]
    assert back["final_error"] == 1.25e-7 and back["success"] is True
    assert back["max_dev_exact"] == "" and back["repeat"] == 0  # a blank measure, the first run


def test_typed_rows_and_float_format(good_csv, tmp_path):
    from benchmarks.bench_csv import read_rows

    text = good_csv
    (tmp_path / "bench.csv").write_text(text)
    rows = read_rows(tmp_path / "bench.csv")  # e47 at its default start, and its cold arm
    assert sorted(k.start for k in rows) == ["cold", "warm"]
    row = rows[("e47", "high", "situation-2", 50, "warm", 0)]
    assert row["success"] is True and row["n_steps"] == 50
    assert isinstance(row["step_time_median_us"], float)
    header, *lines = csv.reader(text.splitlines())  # quoted cells (machine) hold commas
    (cells,) = [c for c in lines if c[header.index("start")] == "warm"]
    floats = {c: v for c, v in zip(header, cells, strict=True) if isinstance(row[c], float)}
    assert len(floats) >= 8 and floats["final_error"] != ""
    assert all(v == format(float(v), ".6g") for v in floats.values()), floats  # 6 digits


def test_corrupt_marker_is_refused_in_one_line(tmp_path, capsys):
    (tmp_path / ".bench-run.json").write_text("{not json")
    with pytest.raises(SystemExit) as info:
        main(["--solvers", "e47", *SMOKE, "--out", str(tmp_path)])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ".bench-run.json is corrupt" in err
    assert "delete it" in err


@pytest.mark.integration
def test_two_concurrent_runs_lose_no_row(tmp_path):
    """Two runs of different solver sets into one folder at once: every row of both is kept."""
    common = [sys.executable, "-m", "benchmarks", *SMOKE, "--out", str(tmp_path)]
    # The first holds the folder for at least the 4 s that `hang` takes to time out (it hangs in
    # its warm-up, which --setup-timeout bounds: at its 120 s default this test took 130 s).
    hold = ["--plugin", "tests.bench_plugin", "--solvers", "e47,hang", "--timeout", "4"]
    hold += ["--setup-timeout", "4"]
    first = subprocess.Popen([*common, *hold], cwd=ROOT, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not (tmp_path / ".bench-run.json").exists():  # the first holds the folder
        assert time.monotonic() < deadline and first.poll() is None
        time.sleep(0.05)
    second = subprocess.run(
        [*common, "--solvers", "exact"], cwd=ROOT, capture_output=True, text=True
    )
    first.wait(timeout=300)
    assert first.returncode == 0 and second.returncode == 0, second.stderr
    assert "waiting: " in second.stderr and "in use by another benchmark run" in second.stderr
    _, rows = _rows(tmp_path)
    assert sorted(r["solver"] for r in rows) == ["e47", "exact", "hang"]
    refused = subprocess.run([*common, "--solvers", "e47", "--no-wait"], cwd=ROOT, text=True)
    assert refused.returncode == 0  # nobody holds the folder now


@pytest.mark.integration
def test_no_wait_refuses_a_busy_folder_in_one_line(tmp_path, capsys):
    from benchmarks.store import FolderLock

    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time; from pathlib import Path; from benchmarks.store import FolderLock\n"
            f"with FolderLock(Path({str(tmp_path)!r})):\n"
            "    print('held', flush=True); time.sleep(60)",
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(SystemExit) as info:
            main(["--solvers", "e47", *SMOKE, "--no-wait", "--out", str(tmp_path)])
        assert info.value.code == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "in use by another benchmark run (pid" in err
        assert not (tmp_path / "bench.csv").exists()
    finally:
        holder.kill()
        holder.wait()
    with FolderLock(tmp_path, wait=False):  # released when its holder died
        pass


@pytest.mark.integration
def test_failed_run_saves_its_qp_for_replay(tmp_path):
    from statadj.cli import main as statadj_main
    from statadj.io.replay import load_failure

    args = ["--plugin", "tests.bench_plugin", "--solvers", "wrong,e47", *SMOKE]
    assert main([*args, "--out", str(tmp_path)]) == 0
    _, rows = _rows(tmp_path)
    (wrong,) = [r for r in rows if r["solver"] == "wrong"]
    assert wrong["success"] is False and wrong["failed_step"] == 1
    saved = tmp_path / "failures" / "wrong@high@situation-2@50.npz"
    assert sorted(p.name for p in (tmp_path / "failures").iterdir()) == [saved.name]
    err = load_failure(saved)
    assert (err.solver, err.step, err.status) == ("wrong", 1, "invalid")
    assert err.details["preset"] == "high" and err.details["scenario"] == "situation-2"
    assert statadj_main(["replay", str(saved), "--solver", "e47"]) == 0  # at the saved preset


def test_replay_repeats_zero_skips_the_replay(tmp_path, inline_runner, no_figures):
    assert main(["--solvers", "e47", *SMOKE, "--replay-repeats", "0", "--out", str(tmp_path)]) == 0
    (row,) = Results.read(tmp_path / "bench.csv").df.to_dict("records")
    assert row["replay_repeats"] is None and math.isnan(row["replay_wall_median_us"])
    assert row["backend_time_median_us"] > 0  # E47's own clock does not need the replay


def test_random_scenarios_and_quick(tmp_path, inline_runner, no_figures):
    common = ["--solvers", "e47", "--presets", "high", "--max-steps", "10"]
    argv = [*common, "--families", "paper", "--random", "2", "--seed", "5"]
    assert main([*argv, "--out", str(tmp_path / "r")]) == 0
    _, rows = _rows(tmp_path / "r")
    assert {r["family"] for r in rows} == {"paper"}
    names = sorted(r["scenario"] for r in rows)
    assert len(names) == 8 and names.count("random-5-000") == 1 and "random-5-001" in names
    assert main(["--quick", "--solvers", "e47", "--presets", "high", "--out", str(tmp_path)]) == 0
    _, rows = _rows(tmp_path)
    assert sorted(r["scenario"] for r in rows) == ["random-0-000", "random-0-001", "situation-2"]
    assert {r["n_steps"] for r in rows} == {100}


@pytest.mark.integration
def test_both_e47_rows_in_a_quick_runs_csv_and_report(tmp_path, inline_runner, no_figures):
    from benchmarks.options import default_solvers

    solvers = default_solvers()
    assert solvers[solvers.index("e47") + 1] == E47_ENGINE  # the default matrix has both rows
    argv = ["--quick", "--solvers", f"e47,{E47_ENGINE},daqp.native", "--presets", "high"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    _, rows = _rows(tmp_path)
    by = {(r["solver"], r["scenario"]): r for r in rows}
    for scenario in ("situation-2", "random-0-000", "random-0-001"):
        call, engine = by[("e47", scenario)], by[(E47_ENGINE, scenario)]
        assert call["success"] is True and engine["success"] is True
        assert call["clock"] == E47_CLOCK and engine["clock"] == E47_ENGINE_CLOCK
        assert call["backend_time_median_us"] > 0 and engine["backend_time_median_us"] > 0
        assert call["backend_time_median_us"] <= call["step_time_median_us"]  # inside the call
        assert call["step_time_p99_us"] > call["step_time_median_us"]  # one time per call
        assert engine["step_time_p99_us"] == engine["step_time_median_us"]  # one share per run
        assert engine["replay_repeats"] == ""  # the engine has no per-QP call to replay
    assert by[("e47", "situation-2")]["replay_repeats"] == REPLAY_REPEATS
    report = (tmp_path / "bench.md").read_text()
    for line in (
        "- `e47` (E47 through `Solver.solve`) vs the fastest native adapter (`daqp.native`",
        f"- `{E47_ENGINE}` (E47 in the compiled engine) vs the fastest native adapter",
        f"| `{E47_ENGINE}` | ",
        "| `e47` | ",
    ):
        assert line in report, line
    times = report.split("## Where the time goes")[1].split("## ")[0]
    assert f"`{E47_ENGINE}`" in times and "whole-run wall time / steps" in times
    assert "called from Python" in report and "the solver's kernel" in report  # issue 29


def _row(solver, scenario, family, step_us, iterations=None):
    """A successful bench.csv row with the columns the report reads (the others blank)."""
    return {
        "solver": solver,
        "preset": "high",
        "scenario": scenario,
        "family": family,
        "n_steps": 100,
        "package": "p",
        "version": "1",
        "warm_starts": False,
        "success": True,
        "accurate": True,
        "final_error": 1e-5,
        "max_dev_exact": 1e-12,
        "step_time_median_us": step_us,
        "step_time_p99_us": step_us,
        "deadline_misses": 0,
        "run_time_s": 0.1,
        "iterations_mean": iterations,
        "iterations_max": iterations,
    }


def test_report_ranks_each_family_separately(tmp_path):
    from benchmarks.report import write_report

    rows = [
        _row("e47", "situation-2", "paper", 1.0),
        _row("daqp", "situation-2", "paper", 10.0),
        _row("e47", "cond-1e6", "conditioned", 50.0),
        _row("daqp", "cond-1e6", "conditioned", 10.0),
    ]
    rows.append({**_row("exact", "situation-2", "", 2.0)})  # a row from before families: paper
    write_report(Results.from_rows(rows), tmp_path / "bench.md")
    text = (tmp_path / "bench.md").read_text()
    paper = text.split("## Ranking at `high`, family `paper`")[1].split("## ")[0]
    cond = text.split("## Ranking at `high`, family `conditioned`")[1].split("## ")[0]
    assert "family `weighted`" not in text and "in 2 families" in text
    # each family ranked on its own: E47 first in paper, daqp first in conditioned
    assert paper.index("`e47`") < paper.index("`daqp`") and "`exact`" in paper
    assert cond.index("`daqp`") < cond.index("`e47`") and "`exact`" not in cond


def test_conditioning_figure(tmp_path):
    from benchmarks.plots import plot_conditioning

    conds = {"cond-1e1": 10.0, "cond-1e3": 1e3}
    rows = [_row("e47", "cond-1e1", "conditioned", 5.0, 12), _row("e47", "cond-1e3", "c", 9, 40)]
    assert plot_conditioning(Results.from_rows(rows), tmp_path / "c.png", conds)
    assert (tmp_path / "c.png").stat().st_size > 0
    daqp = Results.from_rows([_row("daqp", "cond-1e1", "c", 5.0)])
    assert not plot_conditioning(daqp, tmp_path / "d.png", conds)
    assert not (tmp_path / "d.png").exists()


@pytest.mark.integration
def test_weighted_conditioned_and_urdf_families_run(tmp_path):
    pytest.importorskip("pinocchio")
    argv = [
        "--solvers",
        "exact,daqp",
        "--presets",
        "high",
        "--max-steps",
        "30",
        "--scenarios",
        "inertia-situation-2,cond-1e6,panda-0-000,ur5-0-001",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 0
    _, rows = _rows(tmp_path)
    assert len(rows) == 8
    family = {r["scenario"]: r["family"] for r in rows}
    assert family == {
        "inertia-situation-2": "weighted",
        "cond-1e6": "conditioned",
        "panda-0-000": "urdf",
        "ur5-0-001": "urdf",
    }
    for r in rows:
        assert r["success"] is True, r
        assert r["max_dev_exact"] < 1e-8, r
    report = (tmp_path / "bench.md").read_text()
    for fam in ("weighted", "conditioned", "urdf"):
        assert f"## Ranking at `high`, family `{fam}`" in report


def test_results_read_typed_and_save_the_same_file(good_csv, tmp_path):
    (tmp_path / "bench.csv").write_text(good_csv)
    results = Results.read(tmp_path / "bench.csv")
    assert results.df["success"].tolist() == [True] and results.df["n_steps"].tolist() == [50]
    assert results.df["replay_failures"].dtype == "Int64"
    assert len(results.solved()) == 1 and len(results.failed()) == 0
    results.save(tmp_path / "again.csv")
    assert (tmp_path / "again.csv").read_text() == good_csv


@pytest.mark.parametrize(
    ("full", "resumed", "says"),
    [
        (True, 0, "run: 420 s, which meets the 10-minute bar."),
        (True, 5, "run: 420 s (5 of its runs were already in bench.csv and were not run again"),
        (False, 0, "run: 420 s (not the default matrix, so the 10-minute bar does not apply)."),
    ],
)
def test_the_wall_time_is_held_to_the_bar_only_for_a_whole_default_run(
    tmp_path, full, resumed, says
):
    from benchmarks.report import write_report

    rows = [_row("e47", "situation-2", "paper", 1.0)]
    path = tmp_path / "bench.md"
    write_report(Results.from_rows(rows), path, wall_time=420.0, full=full, resumed=resumed)
    assert f"- Wall time of this `python -m benchmarks` {says}" in path.read_text()


def test_bench_md_prints_each_trim_of_the_default_matrix_with_its_reason(tmp_path):
    from benchmarks.matrix import TRIMS
    from benchmarks.report import write_report

    rows = [_row("e47", "situation-2", "paper", 1.0), _row("e47", "random-0", "paper", 1.0)]
    path = tmp_path / "bench.md"
    write_report(Results.from_rows(rows), path, wall_time=420.0, full=True, resumed=0)
    text = path.read_text()
    assert "- the `paper` family has 1 random pairs (`--random`)." in text
    for trim in TRIMS:
        assert f"- {trim.what}: {trim.why}." in text


def test_a_warm_up_run_precedes_each_new_robot_and_kind_of_w(monkeypatch):
    # What a warm-up compiles depends on the robot and the kind of W (the engine's kernels for
    # them), not on the preset (its tolerances are arguments), so a run of a new (robot, kind of
    # W) never pays for it in its timings, and a new preset costs no second warm-up.
    from benchmarks import runner
    from benchmarks.scenarios import conditioned_scenarios, paper_scenarios, weighted_scenarios

    calls = []
    monkeypatch.setattr(runner, "run_one", lambda *args, **_: calls.append(args) or ({}, None))
    monkeypatch.setitem(sys.modules, "jax", sys.modules.get("jax"))  # the worker hides JAX
    paper, inertia, cond = paper_scenarios()[3:5], weighted_scenarios()[3], conditioned_scenarios()
    jobs = [("high", paper[0]), ("high", paper[1]), ("high", inertia), ("high", cond[0])]
    jobs += [("high", cond[1]), ("mid", paper[0]), ("mid", inertia)]
    jobs = [(p, c, "warm") for p, c in jobs]
    matrix = Matrix(("e47",), ("high", "mid"), (), replay_repeats=0)
    runner._worker("e47", jobs, matrix, type("Out", (), {"put": lambda self, item: None})())
    warm = [(a[1], a[2].name) for a in calls if a[3] == runner.WARMUP_STEPS]
    assert warm == [("high", paper[0].name), ("high", inertia.name), ("high", cond[0].name)]
    assert len(calls) == len(jobs) + len(warm)


def test_a_route_is_not_replayed(monkeypatch):
    # Its closed-loop step is one qpsolvers call already; its native and E47 are replayed.
    from benchmarks import runner
    from benchmarks.scenarios import paper_scenarios

    calls = []
    monkeypatch.setattr(runner, "run_one", lambda *args, **_: calls.append(args) or ({}, None))
    monkeypatch.setitem(sys.modules, "jax", sys.modules.get("jax"))  # the worker hides JAX
    situation = {c.name: c for c in paper_scenarios()}["situation-2"]
    out = type("Out", (), {"put": lambda self, item: None})()
    for solver, routes in (("daqp", {"daqp"}), ("daqp.native", {"daqp"}), ("daqp", set())):
        calls.clear()
        matrix = Matrix((solver,), ("high",), (situation,), routes=frozenset(routes))
        runner._worker(solver, [("high", situation, default_start(solver))], matrix, out)
        replays = calls[-1][5]  # run_one(solver, preset, scenario, steps, trace, replays, ...)
        assert replays == (0 if solver in routes else REPLAY_REPEATS), (solver, routes)


def test_the_default_matrix_runs_a_qpsolvers_route_at_high_only():
    """The qpsolvers route of a backend with a native adapter, a backend that says why, and the
    compiled engine's row run at ROUTE_PRESET on ROUTE_SCENARIOS in the default matrix (a slow
    one that says why, jaxopt_osqp, runs its labelled slice there); every native everywhere;
    --all-presets, --presets or --solvers lift the trim."""
    from benchmarks import __main__ as bench
    from benchmarks.matrix import ROUTE_PRESET, ROUTE_SCENARIOS, routes
    from benchmarks.options import default_solvers, parser
    from benchmarks.scenarios import paper_scenarios

    solvers = ["clarabel", "clarabel.native", "cvxopt", "jaxopt_osqp", "e47", E47_ENGINE, "daqp"]
    assert routes(solvers) == {"clarabel", "cvxopt", "jaxopt_osqp", E47_ENGINE, "daqp"}
    presets = ("default", "high", "mid", "low")
    scenarios = tuple(paper_scenarios())
    matrix = Matrix(("daqp", "daqp.native"), presets, scenarios, arms=False)
    trimmed = type(matrix)(**{**matrix.__dict__, "routes": frozenset({"daqp"})})
    assert {p for p, _, _ in trimmed.runs("daqp")} == {ROUTE_PRESET}
    assert {c.name for _, c, _ in trimmed.runs("daqp")} == set(ROUTE_SCENARIOS)
    assert {p for p, _, _ in trimmed.runs("daqp.native")} == set(presets)
    assert {c.name for _, c, _ in trimmed.runs("daqp.native")} == {c.name for c in scenarios}
    assert trimmed.describe()["routes"] == ["daqp"]

    p = parser()
    default = bench._matrix(p, p.parse_args(["--families", "paper"]))
    assert default.routes == routes(default_solvers()) and default.routes
    for lifted in (["--all-presets"], ["--presets", "high,low"], ["--solvers", "daqp"]):
        args = p.parse_args(["--families", "paper", *lifted])
        assert bench._matrix(p, args).routes == frozenset(), lifted
        assert not bench._is_default(args)


def test_bench_md_names_the_solvers_run_at_one_preset():
    from benchmarks.report import _one_preset_note

    class Rows:
        def __init__(self, pairs):
            self.pairs = set(pairs)

        def distinct(self, *columns):
            assert columns == ("solver", "preset")
            return self.pairs

    presets = ["default", "high", "mid", "low"]
    full = [("daqp.native", p) for p in presets]
    note = _one_preset_note(Rows([*full, ("daqp", "high"), ("osqp", "high")]), presets)
    assert note.startswith(", but `daqp`, `osqp` at `high` on Situations 1–3 only (`daqp`,")
    assert "--all-presets" in note
    assert _one_preset_note(Rows(full), presets) == ""
    assert _one_preset_note(Rows([("daqp", "high")]), ["high"]) == ""
