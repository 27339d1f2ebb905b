"""The confirmation pass (benchmarks.confirm) and the repeat in bench.csv's key."""

from __future__ import annotations

import csv

import pytest

from benchmarks.__main__ import main
from benchmarks.bench_csv import StoreError, read_rows, write_rows
from benchmarks.bench_entries import default_start
from benchmarks.confirm import (
    CANDIDATES,
    DEFAULT_REPEATS,
    REPEAT_PRESETS,
    candidate_jobs,
    run_repeats,
)
from benchmarks.matrix import Matrix
from benchmarks.results import Results
from benchmarks.run_keys import KEY, RunKey
from benchmarks.scenarios import paper_scenarios
from benchmarks.verdict import verdicts

SCENARIOS = tuple(paper_scenarios()[:2])


def _row(solver, scenario, median, success=True, preset="high", **extra):
    return {
        "solver": solver,
        "preset": preset,
        "scenario": scenario,
        "family": "paper",
        "n_steps": 10,
        "start": default_start(solver),
        "repeat": 0,
        "success": success,
        "step_time_median_us": median,
        "accurate": True,
        **extra,
    }


def _rows(times: dict[str, float], failing=()):
    return [
        _row(s, c.name, t, success=not (s in failing and c is SCENARIOS[1]))
        for s, t in times.items()
        for c in SCENARIOS
    ]


def test_a_solver_that_fails_a_run_or_misses_the_optimum_is_no_candidate():
    matrix = Matrix(("e47", "daqp", "osqp", "scs"), ("high",), SCENARIOS)
    rows = _rows({"daqp": 5.0, "osqp": 50.0, "e47": 1.0, "scs": 2.0}, failing=("scs",))
    next(r for r in rows if r["solver"] == "e47")["accurate"] = False
    assert list(candidate_jobs(rows, matrix)) == ["daqp", "osqp"]


def test_the_candidates_are_the_fastest_passers_of_each_group_and_preset():
    matrix = Matrix(("e47", "daqp", "osqp", "scs"), ("high", "low"), SCENARIOS)
    rows = _rows({"daqp": 5.0, "osqp": 50.0, "e47": 1.0, "scs": 2.0}, failing=("scs",))
    low = [{**r, "preset": "low"} for r in _rows({"osqp": 1.0, "daqp": 2.0, "e47": 3.0})]
    jobs = candidate_jobs(rows + low, matrix)
    assert CANDIDATES == 3 and "low" in REPEAT_PRESETS  # every preset the verdicts report
    assert {s: sorted({p for p, _, _ in j}) for s, j in jobs.items()} == {
        "e47": ["high", "low"],
        "daqp": ["high", "low"],
        "osqp": ["high", "low"],  # scs failed a run: no candidate
    }
    assert list(jobs) == ["e47", "daqp", "osqp"]  # the matrix's order: the pass's order
    assert all(len(j) == len(SCENARIOS) * len({p for p, _, _ in j}) for j in jobs.values())


def test_the_repeats_are_passes_over_the_candidates_in_order():
    calls = []

    def runner(store, matrix, progress=None):
        calls.append((matrix.repeat, matrix.solvers, matrix.jobs, matrix.replay_repeats))
        return len(matrix.jobs)

    matrix = Matrix(("e47", "daqp"), ("high",), SCENARIOS)
    jobs = {s: [("high", SCENARIOS[0], default_start(s))] for s in ("e47", "daqp")}
    assert run_repeats(None, matrix, jobs, 3, runner) == 4
    assert [(r, s) for r, s, _, _ in calls] == [
        (1, ("e47",)),
        (1, ("daqp",)),
        (2, ("e47",)),
        (2, ("daqp",)),
    ]
    assert {replays for *_, replays in calls} == {0}  # a repeat is never replayed
    assert run_repeats(None, matrix, jobs, 1, runner) == 0


def test_the_key_ends_with_the_repeat_and_names_a_run():
    assert KEY[-1] == "repeat"
    first = RunKey("e47", "high", "situation-2", 20, "warm")
    assert first.repeat == 0 and first.name == "e47@high@situation-2@20"
    again = first._replace(repeat=1)
    assert again.name == "e47@high@situation-2@20@warm@1" and again.first() == first
    assert RunKey("e47", "high", "situation-2", 20, "cold").name == "e47@high@situation-2@20@cold"
    row = {"solver": "e47", "preset": "high", "scenario": "situation-2", "n_steps": "20"}
    assert RunKey.of({**row, "start": "warm", "repeat": 1}) == again  # n_steps as an int
    with pytest.raises(KeyError, match="start"):
        RunKey.of(row)


def test_a_bench_csv_without_the_repeat_column_is_refused_not_resumed(tmp_path):
    path = tmp_path / "bench.csv"
    write_rows(path, [{**_row("e47", "situation-2", 1.0), "run_id": "20261221T000000.000000Z"}])
    with open(path, newline="") as f:
        lines = list(csv.reader(f))
    at = lines[0].index("repeat")
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows([[c for i, c in enumerate(line) if i != at] for line in lines])
    with pytest.raises(StoreError, match="missing: repeat") as info:
        read_rows(path)
    assert "an older benchmark's cannot be resumed; move it away (or remove it)" in str(info.value)


@pytest.mark.parametrize(
    "option, message",
    [
        (["--repeats", "0"], "--repeats must be a whole number >= 1, got '0'"),
        (["--repeats", "two"], "--repeats must be a whole number >= 1"),
        (["--pin", "4096"], "--pin must be a CPU this process may run on"),
    ],
)
def test_bad_timing_options_are_one_line(option, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([*option, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and message in err and "Traceback" not in err


def test_a_bench_run_repeats_its_candidates_pinned(tmp_path, inline_runner, no_figures):
    out = tmp_path / "out"
    args = ["--solvers", "e47,daqp.native,quadprog.native", "--presets", "high"]
    args += ["--scenarios", "situation-2", "--max-steps", "30", "--no-arms", "--pin", "0"]
    assert main([*args, "--out", str(out), "--replay-repeats", "0"]) == 0
    rows = read_rows(out / "bench.csv")
    again = sorted(k[0] for k in rows if k[-1] == 1)
    assert again == ["daqp.native", "e47", "quadprog.native"]  # CANDIDATES: all three pass
    assert len(rows) == 3 * DEFAULT_REPEATS
    # The repeats' spread is the report's (its noise column), never written into bench.csv.
    assert not any("repeat_spread" in r or "noisy" in r for r in rows.values())
    assert "repeat_spread" not in (out / "bench.csv").read_text().splitlines()[0]
    report = (out / "bench.md").read_text()
    assert "## Verdict" in report and ("noisy" in report or "quiet" in report)


def test_the_repeats_are_the_verdicts_only():
    rows = _rows({"daqp": 5.0, "e47": 1.0})
    again = [{**r, "repeat": 1, "step_time_median_us": 2 * r["step_time_median_us"]} for r in rows]
    results = Results.from_rows(rows + again)
    assert len(results) == len(rows) and len(results.repeats) == len(again)
    (high,) = verdicts(results)
    assert high.winner == "e47" and high.repeats == 2


def test_every_candidate_has_three_runs_per_scenario_at_every_verdict_preset():
    """A small matrix's verdict groups: each candidate runs ≥ 3 times per scenario at each
    preset the verdict reports, the repeats interleaved A, B, A, B."""
    presets = ("default", "high", "low")
    matrix = Matrix(("e47", "daqp", "osqp", "scs"), presets, SCENARIOS)
    times = {"e47": 1.0, "daqp": 5.0, "osqp": 9.0, "scs": 20.0}
    rows = [{**r, "preset": p} for p in presets for r in _rows(times)]
    runs = {(r["solver"], r["preset"], r["scenario"]): 1 for r in rows}
    order = []

    def runner(store, again, progress=None):
        for preset, scenario, _ in again.jobs:
            runs[(again.solvers[0], preset, scenario.name)] += 1
        order.append((again.repeat, again.solvers[0]))
        return len(again.jobs)

    jobs = candidate_jobs(rows, matrix)
    run_repeats(None, matrix, jobs, DEFAULT_REPEATS, runner)
    assert DEFAULT_REPEATS >= 3 and set(presets) <= set(REPEAT_PRESETS)
    for preset in REPEAT_PRESETS:
        for solver in ("e47", "daqp", "osqp"):  # the three candidates
            for c in SCENARIOS:
                assert runs[(solver, preset, c.name)] >= 3
    assert runs[("scs", "high", SCENARIOS[0].name)] == 1  # no candidate: one run
    assert order == [(1, "e47"), (1, "daqp"), (1, "osqp"), (2, "e47"), (2, "daqp"), (2, "osqp")]
