"""bench.md's summaries: clocks, where the time goes, E47 per clock, the correct rate (issue 10)."""

import math

import pytest

from benchmarks.bench_entries import E47_ENGINE
from benchmarks.report import write_report
from benchmarks.results import Results
from benchmarks.summary import (
    CLOCKS,
    clock_values,
    correct_rates,
    e47_bars,
    e47_ratios,
    kind,
    rank,
    rank_by_clock,
    time_shares,
)


def _row(
    solver, scenario, wall, own=None, *, replay=None, replay_own=None, floor=None, overhead=None
):
    return {
        "solver": solver,
        "preset": "high",
        "scenario": scenario,
        "n_steps": 10,
        "package": "p",
        "version": "1",
        "warm_starts": True,
        "success": True,
        "accurate": True,
        "failure": "",
        "final_error": 1e-5,
        "max_dev_exact": 1e-10,
        "step_time_median_us": wall,
        "step_time_p99_us": wall,
        "run_time_s": 0.1,
        "deadline_misses": 0,
        "clock": "c" if own is not None else "",
        "backend_time_median_us": own,
        "floor_median_us": floor,
        "adapter_overhead_us": overhead,
        "replay_wall_median_us": replay,
        "replay_backend_median_us": replay_own,
        "claimed_but_invalid": False,
    }


@pytest.fixture
def rows():
    out = []
    for sc in ("situation-2", "experiment"):
        out += [
            _row("e47", sc, 1.6, 0.8, replay=1.5, replay_own=0.8, floor=1.2, overhead=0.4),
            # E47 in the compiled engine: its whole run's time per step, the same kernel.
            _row(E47_ENGINE, sc, 1.0, 0.8),
            _row("daqp.native", sc, 4.4, 0.2, replay=4.2, replay_own=0.16, floor=3.9, overhead=0.5),
            _row("daqp", sc, 14.0),
            _row("osqp", sc, 300.0, 18.0),
        ]
    bad = _row("scs", "situation-2", 400.0, 100.0)
    bad.update(success=False, failure="invalid answer", claimed_but_invalid=True)
    refused = _row("scs", "experiment", 400.0, 100.0)
    refused.update(success=False, failure="returned status 'failed'")
    return Results.from_rows(out + [bad, refused, _row("scs", "random-0-000", 400.0, 100.0)])


def test_results_have_the_column_types(rows):
    assert rows.df["success"].dtype == "boolean" and rows.df["n_steps"].dtype == "Int64"
    assert rows.df["final_error"].dtype == "float64"
    assert rows.df["backend_time_median_us"].isna().sum() == 2  # qpsolvers' daqp: blank, NaN


def test_every_own_clock_is_its_backend_time_e47s_included(rows):
    own = clock_values(rows, "backend_time_median_us")
    replay = clock_values(rows, "replay_backend_median_us")
    assert own[0] == 0.8 and replay[0] == 0.8  # rows[0]: e47 on situation-2, per QP
    assert own[1] == 0.8 and math.isnan(replay[1])  # the engine row: no replay
    assert math.isnan(own[3])  # qpsolvers' daqp: no clock kept
    assert clock_values(rows, "no_such_column").isna().all()


def test_e47_ratio_per_clock_against_the_fastest_on_that_clock(rows):
    ratios = e47_ratios(rows)
    assert set(ratios) == set(CLOCKS)
    wall = ratios["step_time_median_us"]
    # E47 per call against the fastest other: the engine row is neither E47's value nor a rival.
    assert wall.rival == "daqp.native" and wall.ratio == pytest.approx(1.6 / 4.4)
    own = ratios["backend_time_median_us"]
    assert own.rival == "daqp.native" and own.ratio == pytest.approx(0.8 / 0.2)
    assert ratios["replay_backend_median_us"].ratio == pytest.approx(0.8 / 0.16)


def test_rank_by_clock_leaves_out_solvers_without_it(rows):
    names = [r.solver for r in rank_by_clock(rows, "high", "backend_time_median_us")]
    assert names[:4] == ["daqp.native", "e47", E47_ENGINE, "osqp"] and "daqp" not in names
    replayed = [r.solver for r in rank_by_clock(rows, "high", "replay_backend_median_us")]
    assert "e47" in replayed and E47_ENGINE not in replayed
    assert names[-1] == "scs"  # 1 of 3 solved: ranked by success rate first


def test_where_the_time_goes_floor_and_overhead_as_measured(rows):
    shares = {t.solver: t for t in time_shares(rows, "high")}
    assert shares["daqp.native"].floor_us == 3.9 and shares["daqp.native"].overhead_us == 0.5
    assert shares["e47"].overhead_us == 0.4
    assert math.isnan(shares["daqp"].own_us) and math.isnan(shares["daqp"].floor_us)
    assert list(shares)[0] == E47_ENGINE and list(shares)[-1] == "scs"  # outside clock order


def test_the_loop_factor_pairs_each_replayed_runs_closed_loop_with_its_own_replay(rows):
    base = next(r for r in rows.records() if r["solver"] == "daqp.native")
    runs = [
        {**base, "scenario": "a", "step_time_median_us": 11.0, "replay_wall_median_us": 10.0},
        {**base, "scenario": "b", "step_time_median_us": 26.0, "replay_wall_median_us": 20.0},
        {**base, "scenario": "c", "step_time_median_us": 99.0, "replay_wall_median_us": None},
    ]
    (share,) = time_shares(Results.from_rows(runs), "high")
    assert share.loop_factor == pytest.approx(1.2)  # median of 1.1 and 1.3; c has no replay
    assert share.replay_wall_us == 15.0 and share.wall_us == 26.0


def test_both_e47_rows_are_ranked_and_barred_as_core_rows(rows):
    assert kind("e47") == kind(E47_ENGINE) == kind("exact") == "core"
    ranked = [r.solver for r in rank(rows, "high")]
    assert ranked[:2] == [E47_ENGINE, "e47"]  # the interface ranking has both rows
    per_call = e47_bars(rows, "high")["native"]
    engine = e47_bars(rows, "high", E47_ENGINE)["native"]
    assert per_call.rival == engine.rival == "daqp.native"
    assert per_call.step_ratio == pytest.approx(1.6 / 4.4)
    assert engine.step_ratio == pytest.approx(1.0 / 4.4)


def test_correct_rate_counts_claimed_but_rejected_runs(rows):
    rates = {r.solver: r for r in correct_rates(rows)}
    # One rejected claim, one admitted failure (counted correct, as qpbenchmark does), one solved.
    scs = rates["scs"]
    assert (scs.problems, scs.incorrect, scs.admitted) == (3, 1, 1)
    assert scs.rate == pytest.approx(2 / 3)
    assert rates["e47"].rate == 1.0 and rates["e47"].problems == 2


def test_report_has_every_clock_section(rows, tmp_path):
    path = tmp_path / "bench.md"
    # Every solver but scs runs random-0-000 too (E47 slower there): the verdict has candidates.
    more = [
        {**r, "scenario": "random-0-000", "step_time_median_us": 3 * r["step_time_median_us"]}
        for r in rows.records()
        if r["scenario"] == "experiment" and r["solver"] != "scs"
    ]
    rows = Results.from_rows(rows.records() + more)
    write_report(rows, path)
    text = path.read_text()
    assert "## Where the time goes (at `high`)" in text
    # qpsolvers' build and solve: blank in every row, so the column is left out.
    assert "| `daqp.native` | 4.4 | 0.2 | 3.9 / 0.5 | 4.2 / 0.16 | 1.05× | c |" in text
    # scs failed a run; qpsolvers' daqp keeps no own clock: neither is a kernel candidate.
    assert "## Ranking at `high`, family `paper`, on the solver's kernel" in text
    kernel = text.split("on the solver's kernel")[-1]
    assert "| — | `daqp` |" in kernel and "| — | `scs` |" in kernel
    assert "E47's kernel time per QP against the fastest other own clock (`daqp.native`)" in text
    assert "4× slower" in text
    for e47, how in (("e47", "through `Solver.solve`"), (E47_ENGINE, "in the compiled engine")):
        assert f"- `{e47}` (E47 {how}) vs the fastest native adapter (`daqp.native`" in text
    assert "called from Python" in text and "the solver's kernel" in text
    assert "| `scs` | 67 % (1, 1, of 3) |" in text
