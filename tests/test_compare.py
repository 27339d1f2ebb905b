"""``python -m benchmarks compare BASE NEW``, in process, on hand-built bench.csv pairs and on the
committed results/bench.csv."""

import csv
import re
from pathlib import Path

import numpy as np
import pytest

from benchmarks.__main__ import main as benchmarks_main
from benchmarks.bench_csv import write_rows
from benchmarks.compare import main
from benchmarks.machine import machine_id
from benchmarks.run_keys import RunKey

from .test_comparison import row

COMMITTED = Path(__file__).resolve().parents[1] / "results" / "bench.csv"
RUN_ID = "20261221T192612.975822Z"


def write(path: Path, rows) -> Path:
    """A bench.csv of ``rows`` as the harness writes it (every column, the others blank)."""
    write_rows(path, [{**r, "run_id": RUN_ID} for r in rows])
    return path


def rewrite(path: Path, change) -> Path:
    """A copy of the committed bench.csv with ``change(row)`` applied to each of its rows."""
    with open(COMMITTED, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        change(r)
    with open(path, "w", newline="") as f:
        out = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        out.writeheader()
        out.writerows(rows)
    return path


def compare(capsys, *args) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of the command."""
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def regressed_runs(report: str) -> list[str]:
    """The run names of the report's regression lines."""
    section = report.split("## Regressions", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^- \*\*\w+\*\* `([^`]+)`", section, re.M)


def test_identical_hand_built_runs_exit_0(tmp_path, capsys):
    base = write(tmp_path / "base.csv", [row(), row("daqp")])
    code, out, err = compare(capsys, base, base)
    assert (code, err) == (0, "") and "No regressions." in out


@pytest.mark.parametrize(
    "cells,kind",
    [
        ({"success": False, "failure": "osqp: step 7 not solved", "accurate": ""}, "correctness"),
        ({"accurate": False}, "correctness"),
        ({"final_error": 1e-4}, "correctness"),
        ({"iterations_max": 25}, "iterations"),
        ({"step_time_median_us": 150.0}, "timing"),
        ({"step_time_p999_us": 450.0}, "timing"),
    ],
)
def test_each_kind_of_regression_exits_1(tmp_path, capsys, cells, kind):
    base = write(tmp_path / "base.csv", [row(), row("daqp")])
    new = write(tmp_path / "new.csv", [row(**cells), row("daqp")])
    code, out, err = compare(capsys, base, new)
    assert (code, err) == (1, "")
    assert regressed_runs(out) == ["osqp@default@situation-2@1000"]
    assert f"- **{kind}** `osqp@default@situation-2@1000`" in out
    assert "| `osqp` | paper |" in out  # the table per solver and family


def test_noise_inside_the_repeats_spread_exits_0(tmp_path, capsys):
    base = [row(repeat=0), row(repeat=1, step_time_median_us=140.0)]
    new = [row(repeat=0, step_time_median_us=130.0), row(repeat=1, step_time_median_us=138.0)]
    code, out, _ = compare(capsys, write(tmp_path / "b.csv", base), write(tmp_path / "n.csv", new))
    assert code == 0 and "No regressions." in out


def test_different_machines_skip_timings_and_say_so(tmp_path, capsys):
    base = write(tmp_path / "b.csv", [row()])
    new = write(tmp_path / "n.csv", [row(machine="another CPU", step_time_median_us=900.0)])
    code, out, _ = compare(capsys, base, new)
    assert code == 0
    assert "**timings not compared** (machine BASE `M`, NEW `another CPU`)" in out


def test_version_changes_are_named_beside_the_regression(tmp_path, capsys):
    base = write(tmp_path / "b.csv", [row()])
    new = write(tmp_path / "n.csv", [row(version="1.2.0", accurate=False)])
    code, out, _ = compare(capsys, base, new)
    assert code == 1
    assert "accurate, no longer · osqp 1.0.0 → osqp 1.2.0" in out
    assert "## Version changes" in out


def test_keys_in_one_run_only_are_listed(tmp_path, capsys):
    base = write(tmp_path / "b.csv", [row(), row("daqp")])
    new = write(tmp_path / "n.csv", [row(), row("osqp", preset="high")])
    code, out, _ = compare(capsys, base, new)
    assert code == 0
    assert "## Only in BASE (1, not compared)\n\n- `daqp@default@situation-2@1000`" in out
    assert "## Only in NEW (1, not compared)\n\n- `osqp@high@situation-2@1000`" in out


def test_folders_and_out_file(tmp_path, capsys):
    for side in ("base", "new"):
        (tmp_path / side).mkdir()
    write(tmp_path / "base" / "bench.csv", [row()])
    write(tmp_path / "new" / "bench.csv", [row(step_time_median_us=200.0)])
    report = tmp_path / "report.md"
    code, out, err = compare(capsys, tmp_path / "base", tmp_path / "new", "--out", report)
    assert (code, out, err) == (1, "", "")
    assert regressed_runs(report.read_text()) == ["osqp@default@situation-2@1000"]


def test_thresholds_are_options(tmp_path, capsys):
    base = write(tmp_path / "b.csv", [row()])
    new = write(tmp_path / "n.csv", [row(step_time_median_us=150.0, iterations_mean=10.8)])
    assert compare(capsys, base, new)[0] == 1
    loose = ("--time-threshold", "0.6", "--iterations-threshold", "0.1")
    assert compare(capsys, base, new, *loose)[0] == 0
    assert compare(capsys, base, new, *loose, "--time-threshold", "0.6")[0] == 0
    assert (
        compare(capsys, base, new, "--iterations-threshold", "0.1", "--time-floor-us", "60")[0] == 0
    )


def test_the_benchmarks_command_dispatches_compare(tmp_path, capsys):
    base = write(tmp_path / "b.csv", [row()])
    assert benchmarks_main(["compare", str(base), str(base)]) == 0
    assert "No regressions." in capsys.readouterr().out


def _missing_column(tmp_path):
    rows = [{k: v for k, v in row().items() if k != "iterations_max"}]
    path = tmp_path / "m.csv"
    with open(path, "w", newline="") as f:
        out = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        out.writeheader()
        out.writerows(rows)
    return path


BAD = {
    "a file not found": lambda p: [p / "nowhere.csv"],
    "a folder without bench.csv": lambda p: [p],
    "a binary file": lambda p: [_bytes(p / "x.csv", b"\xff\xfe\x00binary")],
    "an empty file": lambda p: [_bytes(p / "e.csv", b"")],
    "a column missing": lambda p: [_missing_column(p)],
    "a bad cell": lambda p: [_bytes(p / "c.csv", _cell(p, "True", "maybe"))],
    "a short line": lambda p: [_bytes(p / "s.csv", _cell(p, ",warm,0,", ",warm,"))],
    "no common key": lambda p: [write(p / "o.csv", [row(preset="high")])],
    "a key twice": lambda p: [_bytes(p / "d.csv", _twice(p / "b.csv"))],
    "a negative threshold": lambda p: [p / "b.csv", "--time-threshold", "-0.1"],
    "a threshold not a number": lambda p: [p / "b.csv", "--iterations-threshold", "five"],
    "an infinite floor": lambda p: [p / "b.csv", "--time-floor-us", "inf"],
    "a NaN threshold": lambda p: [p / "b.csv", "--time-threshold", "nan"],
    "an --out in no folder": lambda p: [p / "b.csv", "--out", p / "no" / "such" / "r.md"],
}


def _bytes(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


def _twice(path: Path) -> bytes:
    header, line = path.read_text().splitlines()
    return f"{header}\n{line}\n{line}\n".encode()


def _cell(p: Path, old: str, new: str) -> bytes:
    text = (p / "b.csv").read_text()
    return text.replace(old, new, 1).encode()


@pytest.mark.parametrize("case", BAD)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, case):
    write(tmp_path / "b.csv", [row()])
    new, *options = BAD[case](tmp_path)
    code, out, err = compare(capsys, tmp_path / "b.csv", new, *options)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("benchmarks compare: error:"), err
    assert "Traceback" not in err


def test_committed_bench_csv_with_itself_reports_nothing(capsys):
    code, out, err = compare(capsys, COMMITTED, COMMITTED.parent)
    assert (code, err) == (0, "")
    assert "No regressions." in out
    assert "## Improvements" not in out and "## Only in" not in out and "## Version" not in out


def _solver_with_slow_medians(rows) -> str:
    """A solver of the committed bench.csv whose every median is above 2 µs (× 1.5 > the floor)."""
    medians: dict[str, list[float]] = {}
    for r in rows:
        if r["step_time_median_us"]:
            medians.setdefault(r["solver"], []).append(float(r["step_time_median_us"]))
    return next(s for s, m in sorted(medians.items()) if min(m) > 2.0 and len(m) > 4)


def test_committed_copy_with_one_solvers_medians_slower_names_exactly_it(tmp_path, capsys):
    with open(COMMITTED, newline="") as f:
        solver = _solver_with_slow_medians(csv.DictReader(f))

    def slower(r):
        if r["solver"] == solver and r["step_time_median_us"]:
            r["step_time_median_us"] = repr(1.5 * float(r["step_time_median_us"]))

    code, out, _ = compare(capsys, COMMITTED, rewrite(tmp_path / "slow.csv", slower))
    assert code == 1
    runs = regressed_runs(out)
    assert runs and {r.split("@")[0] for r in runs} == {solver}
    assert "## Improvements" not in out


def test_committed_copy_with_one_accurate_false_names_that_run(tmp_path, capsys):
    changed = []

    def inaccurate(r):
        if not changed and r["accurate"] == "True":
            r["accurate"] = "False"
            changed.append(RunKey.of(r).name)

    code, out, _ = compare(capsys, COMMITTED, rewrite(tmp_path / "acc.csv", inaccurate))
    assert code == 1 and regressed_runs(out) == changed


def test_committed_copy_with_a_tiny_change_exits_0(tmp_path, capsys):
    rng = np.random.default_rng(33)

    def jitter(r):
        for column in ("step_time_median_us", "step_time_p999_us"):
            if r[column]:
                r[column] = repr(float(r[column]) * rng.uniform(0.97, 1.03))

    code, out, _ = compare(capsys, COMMITTED, rewrite(tmp_path / "tiny.csv", jitter))
    assert code == 0 and "No regressions." in out


def test_machine_id_is_one_short_line_of_cpu_cores_and_versions():
    import platform

    text = machine_id()
    assert "\n" not in text and len(text) < 200
    assert f"Python {platform.python_version()}; numpy {np.__version__}; numba " in text
    assert re.search(r"; \d+ cores; ", text)


@pytest.mark.integration  # a real run: compiling E47's kernel takes seconds
def test_a_benchmark_row_carries_the_machine_and_bench_csv_keeps_it(tmp_path):
    from benchmarks.bench_csv import read_rows
    from benchmarks.measure import run_one
    from benchmarks.scenarios import paper_scenarios

    situation_2 = next(s for s in paper_scenarios() if s.name == "situation-2")
    measured = run_one("e47", "default", situation_2, 5).row.cells()
    assert measured["machine"] == machine_id()
    [kept] = read_rows(write(tmp_path / "bench.csv", [measured])).values()
    assert kept["machine"] == machine_id()
