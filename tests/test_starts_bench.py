"""The start arms in the benchmark (issue 21, part 3): the ``start`` column and key, an older
bench.csv resumed without redoing its rows, the trimmed arm matrix, the payoff table."""

from __future__ import annotations

import csv
import io

import pytest

from benchmarks.__main__ import main
from benchmarks.bench_csv import StoreError, read_rows, write_rows
from benchmarks.bench_entries import default_start, entry
from benchmarks.matrix import Matrix
from benchmarks.measure import COLUMN_TYPES, COLUMNS
from benchmarks.results import Results
from benchmarks.run_keys import KEY
from benchmarks.scenarios import paper_scenarios
from benchmarks.starts import (
    ARM_PRESET,
    ARM_SCENARIOS,
    arm_jobs,
    bootstrap_ratio,
    payoff_rows,
)
from benchmarks.starts_report import payoff_section
from benchmarks.store import Store

SITUATION_2 = [s for s in paper_scenarios() if s.name == "situation-2"]


def test_the_start_column_is_typed_and_in_the_key():
    assert COLUMN_TYPES["start"] is str and "start" in KEY
    assert COLUMNS.index("start") == COLUMNS.index("n_steps") + 1


def test_default_starts_are_each_solvers_own():
    assert default_start("e47") == "warm" and entry("e47").starts == ("warm", "cold")
    assert entry("e47.engine").starts == ("warm",)
    assert default_start("exact") == "cold"
    assert entry("osqp.native").starts == ("hot", "cold", "warm")
    assert default_start("not-registered") == "cold"  # a stored row of a plugin not imported


def test_an_older_bench_csv_without_start_is_refused_not_resumed(tmp_path):
    # Its rows would resume as runs at some start they may not have run: refused in one line.
    rows = [
        {
            "solver": solver,
            "preset": "high",
            "scenario": "situation-2",
            "family": "paper",
            "n_steps": 20,
            "start": default_start(solver),
            "repeat": 0,
            "success": True,
            "run_id": "20261214T011209.722151Z",
        }
        for solver in ("e47", "exact")
    ]
    write_rows(tmp_path / "bench.csv", rows)
    text = (tmp_path / "bench.csv").read_text()
    old = list(csv.reader(io.StringIO(text)))
    at = old[0].index("start")
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows([r[:at] + r[at + 1 :] for r in old])
    (tmp_path / "bench.csv").write_text(buf.getvalue())  # as an older harness wrote it
    older = (tmp_path / "bench.csv").read_text()
    with pytest.raises(StoreError) as info:
        Store(tmp_path, {})
    message = str(info.value)
    assert "\n" not in message and "missing: start" in message
    assert "cannot be resumed; move it away (or remove it) and run again" in message
    assert (tmp_path / "bench.csv").read_text() == older  # left as it was


def test_the_arms_run_on_the_trimmed_matrix_only():
    scenarios = paper_scenarios()
    jobs = arm_jobs("osqp.native", ("default", "high"), scenarios)
    assert {(p, a) for p, _, a in jobs} == {(ARM_PRESET, "cold"), (ARM_PRESET, "warm")}
    assert {c.name for _, c, _ in jobs} == {c.name for c in scenarios if c.name in ARM_SCENARIOS}
    assert arm_jobs("osqp.native", ("default",), scenarios) == []
    assert arm_jobs("quadprog.native", ("high",), scenarios) == []  # cold only: no arm
    matrix = Matrix(("e47",), ("high",), tuple(SITUATION_2))
    assert [k.start for k in matrix.keys()] == ["warm", "cold"]
    assert [k.start for k in matrix.main_keys()] == ["warm"]


def test_bootstrap_ratio_on_a_hand_checked_input():
    # num = (1, 3), den = (2, 2): the ratio of medians is 2/2 = 1; a resample of the two pairs
    # is (1, 1) → 0.5, (3, 3) → 1.5 (each with probability 1/4) or mixed → 1: the 95 % interval
    # is [0.5, 1.5].
    assert bootstrap_ratio([1.0, 3.0], [2.0, 2.0]) == (1.0, 0.5, 1.5)
    assert bootstrap_ratio([2.0, 2.0], [4.0, 4.0]) == (0.5, 0.5, 0.5)
    # Seeded: the same interval every call; and narrower draws give the same for any count.
    assert bootstrap_ratio([1, 2, 5], [2, 2, 3]) == bootstrap_ratio([1, 2, 5], [2, 2, 3])
    assert all(map(lambda v: v != v, bootstrap_ratio([], [])))  # NaN without pairs


def _arm_row(solver, scenario, start, iterations, own_us, success=True):
    return {
        "solver": solver,
        "preset": ARM_PRESET,
        "scenario": scenario,
        "family": "paper",
        "start": start,
        "repeat": 0,
        "success": success,
        "iterations_mean": iterations,
        "backend_time_median_us": own_us,
        "step_time_median_us": own_us,
        "run_time_s": 0.5,
    }


def test_the_payoff_table_says_plainly_where_a_start_does_not_pay():
    rows = [
        _arm_row("osqp.native", "situation-2", "hot", 10.0, 5.0),
        _arm_row("osqp.native", "random-0-000", "hot", 10.0, 5.0),
        _arm_row("osqp.native", "situation-2", "cold", 20.0, 10.0),
        _arm_row("osqp.native", "random-0-000", "cold", 20.0, 10.0),
        _arm_row("osqp.native", "situation-2", "warm", 20.0, 12.0),
        _arm_row("osqp.native", "random-0-000", "warm", 20.0, 12.0),
        _arm_row("qtqp.native", "situation-2", "warm", 5.0, ""),
        _arm_row("qtqp.native", "situation-2", "cold", 10.0, ""),
        _arm_row("qtqp.native", "random-0-000", "warm", 5.0, "", success=False),
        _arm_row("qtqp.native", "random-0-000", "cold", 10.0, ""),
        {**_arm_row("osqp.native", "cond-1e2", "cold", 1.0, 1.0, False), "failure": "boom"},
    ]
    table = {(e["solver"], e["arm"]): e for e in payoff_rows(rows)}
    hot = table[("osqp.native", "hot (default)")]
    assert hot["scenarios"] == 2 and hot["iterations"] == (0.5, 0.5, 0.5)
    assert table[("osqp.native", "warm")]["own_time"] == (1.2, 1.2, 1.2)
    qtqp = table[("qtqp.native", "warm (default)")]
    assert qtqp["scenarios"] == 1 and qtqp["own_time"] is None  # the failed pair left out
    assert qtqp["own_time_why"] == "keeps no own clock"
    text = "\n".join(payoff_section(rows))
    warm = "| `osqp.native` | paper | warm | 2 | 1 [1, 1] | 1.2 [1.2, 1.2] | 1.2 [1.2, 1.2] |"
    assert warm + " **does not pay** (own clock ratio ≥ 1) |" in text
    hot = "| hot (default) | 2 | 0.5 [0.5, 0.5] | 0.5 [0.5, 0.5] | 0.5 [0.5, 0.5] | pays (own"
    assert hot + " clock) |" in text
    # No own clock and no step time: nothing to compare, said so.
    assert "— (keeps no own clock) | — (no step time) | nothing to compare |" in text
    assert "2000 resamples, seed 0" in text
    assert "- `osqp.native` cold on cond-1e2: boom" in text
    assert payoff_section([r for r in rows if r["start"] == default_start(r["solver"])]) == []


def test_results_keep_the_arms_apart_and_save_them_too(tmp_path):
    run_id = "20261214T011209.722151Z"
    rows = [
        {**_arm_row("osqp.native", "situation-2", a, 1.0, 1.0), "n_steps": 10, "run_id": run_id}
        for a in ("hot", "cold")
    ]
    results = Results.from_rows(rows)
    assert len(results) == 1 and [r["start"] for r in results.arms] == ["cold"]
    results.save(tmp_path / "bench.csv")
    assert {k.start for k in read_rows(tmp_path / "bench.csv")} == {"hot", "cold"}


def test_a_quick_run_has_cold_and_warm_rows_and_the_payoff_table(
    tmp_path, inline_runner, no_figures
):
    args = [
        "--quick",
        "--solvers",
        "e47,osqp.native",
        "--presets",
        "high",
        "--max-steps",
        "30",
        "--repeats",
        "1",
    ]
    assert main([*args, "--scenarios", "situation-2", "--out", str(tmp_path)]) == 0
    starts = {(k.solver, k.start) for k in read_rows(tmp_path / "bench.csv")}
    assert starts == {("e47", "warm"), ("e47", "cold"), ("osqp.native", "hot"),
                      ("osqp.native", "cold"), ("osqp.native", "warm")}  # fmt: skip
    report = (tmp_path / "bench.md").read_text()
    assert "## Cold, warm and hot starts" in report
    assert "| `osqp.native` | paper | hot (default) | 1 |" in report
