"""The verdicts (issue 29): two clocks, the paired bootstrap's use, too few repeats, "depends on
the scenario", the real-time verdict, slices and the engine apart, the noise flag, the distance
columns of a run, and a report whose tables agree with its verdict."""

from __future__ import annotations

import numpy as np
import pytest

import benchmarks.measure as measure
from benchmarks.intervals import paired_ratio
from benchmarks.measure import COLUMN_TYPES, run_one
from benchmarks.noise import NOISE_SPREAD, flag_noise, noise_of
from benchmarks.realtime import real_time
from benchmarks.report import write_report
from benchmarks.results import Results
from benchmarks.scenarios import paper_scenarios
from benchmarks.starts import bootstrap_ratio
from benchmarks.verdict import (
    KERNEL,
    PYTHON,
    ranked,
    verdicts,
)
from benchmarks.verdict_report import E47_NOTE, detail_table, verdict_line, verdict_section
from statadj.model.paper import H
from statadj.qp.presets import DISTANCE, PRESETS, acceptance, distance
from statadj.solvers import make_solver

PAPER = {s.name: s for s in paper_scenarios()}
SITUATION_2 = PAPER["situation-2"]
BOTH = (PYTHON, KERNEL)


def _row(solver, scenario, t, *, repeat=0, success=True, accurate=True, **extra):
    """A bench.csv row of a run with outside-clock median ``t`` µs (p99 1.5 t, p99.9 2 t, worst
    3 t) and an own clock of half that."""
    timed = isinstance(t, (int, float))
    return {
        "solver": solver,
        "preset": "high",
        "scenario": scenario,
        "family": "paper",
        "n_steps": 30,
        "repeat": repeat,
        "success": success,
        "accurate": accurate,
        "step_time_median_us": t,
        "step_time_p99_us": 1.5 * t if timed else "",
        "step_time_p999_us": 2 * t if timed else "",
        "step_time_max_us": 3 * t if timed else "",
        "backend_time_median_us": t / 2 if timed else "",
        "backend_time_p99_us": 0.75 * t if timed else "",
        "backend_time_max_us": 1.5 * t if timed else "",
        "own_clock_flag": "",
        "deadline_misses": 0,
        "deadline_us": H * 1e6,
        "max_dev_exact": 0.0,
        "run_time_s": 0.1,
        **extra,
    }


def _matrix(times: dict[str, float], scenarios=6, repeats=3, seed=1, **by_solver):
    """Rows of each solver at ``times[solver]`` µs, scaled per scenario, drifting per repeat
    (both alike: the interleaving) and jittered per run."""
    rng = np.random.default_rng(seed)
    scale = rng.uniform(0.5, 2.0, scenarios)
    drift = rng.uniform(0.8, 1.2, repeats)
    return [
        _row(
            s,
            f"sc-{c}",
            t * scale[c] * drift[k] * rng.uniform(0.98, 1.02),
            repeat=k,
            **by_solver.get(s, {}),
        )
        for c in range(scenarios)
        for k in range(repeats)
        for s, t in times.items()
    ]


def _gm_of(rows, solver, column="step_time_median_us"):
    """The ranking's measure, recomputed: geometric mean over scenarios of the repeats' geometric
    mean."""
    by: dict[str, list[float]] = {}
    for r in rows:
        if r["solver"] == solver:
            by.setdefault(r["scenario"], []).append(r[column])
    return float(np.exp(np.mean([np.mean(np.log(v)) for v in by.values()])))


def test_distance_is_eps_to_the_two_thirds():
    assert DISTANCE["high"] == 1e-6  # issue 22's value
    for p in PRESETS:
        assert distance(p) == pytest.approx(acceptance(p) ** (2 / 3), rel=1e-12)


def test_the_starts_bootstrap_is_seeded_and_resamples_repeats():
    num, den = [[1.0, 1.2], [2.0, 2.6], [3.0]], [1.0, 2.0, 3.0]
    assert bootstrap_ratio(num, den) == bootstrap_ratio(num, den)
    _, low, high = bootstrap_ratio([[1.0, 2.0]], [[1.0]])
    assert (low, high) == (1.0, 2.0)


def test_two_equal_solvers_tie_and_a_three_times_faster_one_does_not():
    tie = verdicts(_matrix({"e47": 5.0, "daqp.native": 5.0}))[0]
    assert tie.tied and tie.ratio.contains_one and not tie.depends
    rows = _matrix({"daqp.native": 15.0, "e47": 5.0})
    fast = verdicts(rows)[0]
    assert (fast.winner, fast.runner_up, fast.tied, fast.status) == (
        "e47",
        "daqp.native",
        False,
        "",
    )
    assert fast.ratio.low > 2.5 and fast.ratio.above_one
    assert fast.ratio.ratio == pytest.approx(_gm_of(rows, "daqp.native") / _gm_of(rows, "e47"))
    assert fast.ranking[0].gm_us == pytest.approx(_gm_of(rows, "e47"))
    line = verdict_line(fast)
    assert E47_NOTE in line and "best deployable alternative is `daqp.native`" in line


def test_the_ratio_is_the_paired_bootstraps():
    rows = _matrix({"daqp.native": 15.0, "e47": 5.0})
    v = verdicts(rows)[0]
    by = {(r["solver"], r["scenario"], r["repeat"]): r["step_time_median_us"] for r in rows}
    sc = sorted({r["scenario"] for r in rows})
    num = [[by["daqp.native", c, k] for k in range(3)] for c in sc]
    den = [[by["e47", c, k] for k in range(3)] for c in sc]
    assert v.ratio == paired_ratio(num, den)


@pytest.mark.parametrize("fault", [{"success": False}, {"accurate": False}, {"accurate": ""}])
def test_a_solver_failing_one_run_is_not_the_winner(fault):
    rows = _matrix({"e47": 1.0, "daqp.native": 10.0, "osqp.native": 20.0})
    next(r for r in rows if r["solver"] == "e47" and r["repeat"] == 1).update(fault)
    v = verdicts(rows)[0]
    assert (v.winner, v.runner_up) == ("daqp.native", "osqp.native")
    assert v.passing == {
        "success": 3 - ("success" in fault),
        "accurate": 3 - ("accurate" in fault),
        "both": 2,
    }
    assert "e47" in v.excluded


def test_of_n_counts_only_solvers_that_ran_every_scenario_and_non_candidates_are_not_ranked():
    rows = _matrix({"e47": 1.0, "daqp.native": 10.0, "exact": 0.1, "e47.engine": 0.5})
    rows = [r for r in rows if not (r["solver"] == "e47" and r["scenario"] == "sc-0")]
    rows.append(_row("daqp.native", "sc-0", 0.01, start="cold"))  # another start: not ranked
    v = verdicts(rows)[0]
    assert (v.winner, v.runner_up, v.solvers) == ("daqp.native", None, 1)
    assert v.ratio is None and not v.tied
    assert v.excluded["e47"] == "ran 5 of 6 scenarios" and set(v.excluded) == {
        "e47",
        "exact",
        "e47.engine",
    }
    assert v.reference is not None and "Reference, not ranked: `e47.engine`" in verdict_line(v)


def test_a_family_of_several_robots_is_judged_per_robot():
    rows = _matrix({"e47": 1.0, "daqp.native": 10.0})
    for r in rows:
        r.update(family="urdf", robot="panda" if r["scenario"] < "sc-3" else "ur5")
    assert [v.group for v in verdicts(rows)] == ["urdf / panda", "urdf / ur5"]
    for r in rows:
        r.pop("robot")
    assert [v.group for v in verdicts(rows)] == ["urdf"]


def test_one_run_a_scenario_is_too_few_repeats():
    v = verdicts(_matrix({"e47": 1.0, "daqp.native": 10.0}, repeats=1))[0]
    assert v.status == "too few repeats" and not v.tied and v.winner == "e47"
    line = verdict_line(v)
    assert "too few repeats" in line and "needs 3" in line and E47_NOTE not in line


def test_a_winner_that_changes_with_the_scenario_is_no_tie():
    # The conditioned family: daqp.native ÷ e47 per scenario, one of them below 1.
    ratios = [2.14, 2.18, 3.75, 1.67, 0.47, 3.52]
    rng = np.random.default_rng(7)
    rows = []
    for c, q in enumerate(ratios):
        for k in range(3):
            e = 10.0 * rng.uniform(0.97, 1.03)
            rows += [_row("e47", f"cond-{c}", e, repeat=k)]
            rows += [_row("daqp.native", f"cond-{c}", q * e * rng.uniform(0.97, 1.03), repeat=k)]
    v = verdicts(rows)[0]
    assert v.depends and not v.tied
    assert v.winners == {
        "e47": ["cond-0", "cond-1", "cond-2", "cond-3", "cond-5"],
        "daqp.native": ["cond-4"],
    }
    line = verdict_line(v)
    assert "depends on the scenario" in line and "`daqp.native` on cond-4" in line
    assert "tied" not in line


def test_two_scenarios_give_per_scenario_intervals_only():
    v = verdicts(_matrix({"e47": 1.0, "daqp.native": 3.0}, scenarios=2))[0]
    assert not v.ratio.has_interval and len(v.per_scenario) == 2
    assert all(p.has_interval and p.above_one for p in v.per_scenario)
    assert not v.tied and "per scenario: sc-0 " in verdict_line(v)


def test_a_tie_on_two_scenarios_gives_their_own_intervals():
    """Fewer than 3 scenarios: no overall interval, so a tie states each scenario's interval."""
    v = verdicts(_matrix({"e47": 1.0, "daqp.native": 1.0}, scenarios=2, seed=2))[0]
    assert v.tied and not v.ratio.has_interval
    line = verdict_line(v)
    assert "**tied**" in line and "per scenario: sc-0 " in line and "(no interval)" not in line


def test_the_kernel_verdict_ranks_own_clocks_only_unflagged_ones():
    rows = _matrix({"e47": 4.0, "daqp.native": 5.0, "plugin": 2000.0})
    for r in rows:
        if r["solver"] == "plugin":  # sleeps 2 ms a step, reports a nanosecond
            r.update(
                backend_time_median_us=1e-3, backend_time_p99_us=1e-3, backend_time_max_us=1e-3
            )
        if r["solver"] == "daqp.native" and r["scenario"] == "sc-2":
            r["own_clock_flag"] = "above outside clock (3 steps)"
    python, kernel = verdicts(rows, clocks=BOTH)
    assert (python.clock, kernel.clock) == (PYTHON, KERNEL)
    assert [s.solver for s in python.ranking] == ["e47", "daqp.native", "plugin"]
    assert [s.solver for s in kernel.ranking] == ["plugin", "e47"]  # its report is its own
    assert kernel.excluded["daqp.native"].startswith("own clock flagged: above outside clock")
    assert kernel.ranking[1].stats == pytest.approx(
        (
            np.median([r["backend_time_median_us"] for r in rows if r["solver"] == "e47"]),
            np.median([r["backend_time_p99_us"] for r in rows if r["solver"] == "e47"]),
            max(r["backend_time_max_us"] for r in rows if r["solver"] == "e47"),
        )
    )
    assert ranked(rows) == ["e47", "daqp.native", "plugin"]  # confirm's candidates: outside clock


def test_no_own_clock_anywhere_is_not_measured():
    rows = _matrix({"e47": 4.0, "daqp": 5.0})
    for r in rows:
        r.update(backend_time_median_us="", backend_time_p99_us="", backend_time_max_us="")
    _, kernel = verdicts(rows, clocks=BOTH)
    assert kernel.status == "not measured" and verdict_line(kernel).endswith("not measured.")


def test_the_real_time_verdict_ranks_worst_steps_and_flags_the_machine():
    rows = _matrix({"e47": 4.0, "daqp.native": 5.0, "osqp.native": 50.0})
    for r in rows:
        if r["solver"] == "e47" and r["scenario"] == "sc-3" and r["repeat"] == 0:
            r.update(step_time_max_us=40_000.0, deadline_misses=2, load_1min=16.0)
        if r["solver"] == "osqp.native":
            r["accurate"] = False  # fastest worst step of none: no candidate
            r["step_time_max_us"] = 0.1
    (rt,) = real_time(rows, cores=2)
    assert [s for s, _ in rt.by_worst] == ["daqp.native", "e47"]
    assert rt.by_p999[0][0] == "e47" and rt.misses["e47"] == (2, 18 * 30)
    assert rt.machine == ["e47"] and rt.deadline_us == H * 1e6
    big = "CPU; 64 cores; Python 3.11; numpy 2; numba 0.6"  # 16 is no load for 64 cores
    assert real_time([{**r, "machine": big} for r in rows], cores=2)[0].machine == []
    for r in rows:
        r.pop("load_1min", None)
    assert real_time(rows, cores=2)[0].machine == []  # a quiet machine: the solver's own worst
    text = "\n".join(verdict_section(rows))
    assert "### Real time" in text and "by worst step `daqp.native`" in text


def test_slices_are_apart_and_never_ranked():
    rows = _matrix({"e47": 4.0, "daqp.native": 5.0})
    rows.append(_row("qpax", "sc-0", 1.5e6, slice="first 40 steps"))
    v = verdicts(rows)[0]
    assert "qpax" not in v.runs
    text = "\n".join(verdict_section(rows))
    assert "### Labelled slices" in text and "| `qpax` | `high` | sc-0 | first 40 steps |" in text


def test_flag_noise_on_synthetic_repeats():
    rows = [
        _row("e47", "a", 10.0, repeat=0),
        _row("e47", "a", 11.0, repeat=1),  # 10 % apart: quiet
        _row("e47", "b", 10.0, repeat=0),
        _row("e47", "b", 20.0, repeat=1),  # 100 % apart: noisy
        _row("e47", "b", "", repeat=2, success=False),  # a failed repeat has no time
        _row("e47", "c", 10.0),  # one repeat: no spread
        _row("e47", "a", 30.0, preset="mid"),  # another run
    ]
    flag_noise(rows)
    spread = [r["repeat_spread"] for r in rows]
    assert spread[:2] == [pytest.approx(0.1)] * 2 and spread[2:5] == [1.0] * 3
    assert spread[5:] == ["", ""]
    assert [r["noisy"] for r in rows] == [False, False, True, True, True, False, False]
    assert 0.1 < NOISE_SPREAD < 1.0
    # Computed when the report is written: bench.csv keeps neither (point 2 of issue 31).
    assert "repeat_spread" not in COLUMN_TYPES and "noisy" not in COLUMN_TYPES
    assert noise_of(rows[:2]) == "quiet" and noise_of(rows[2:4]) == "noisy"
    assert noise_of(rows[5:6]) == "not measured"


def test_noise_is_computed_when_the_report_is_written_not_read_from_the_rows():
    rows = _matrix({"e47": 1.0, "daqp.native": 10.0})
    rows[0]["step_time_median_us"] *= 2  # e47's first run: its repeats now spread
    assert not any("noisy" in r for r in rows)
    v = verdicts(rows)[0]
    assert [st.noise for st in v.ranking] == ["noisy", "quiet"]
    assert not any("noisy" in r for r in rows)  # stored rows are not rewritten
    one = verdicts(_matrix({"e47": 1.0, "daqp.native": 10.0}, repeats=1))[0]
    assert [st.noise for st in one.ranking] == ["not measured"] * 2


def test_the_detail_table_fits_the_page():
    table = verdicts(_matrix({"e47": 1.0, "daqp.native": 10.0}), clocks=BOTH)
    header = detail_table(table)[0]
    assert header.count("|") - 1 <= 7


@pytest.mark.parametrize(
    ("solver", "scenario", "preset"),
    [
        ("e47", "situation-2", "high"),
        ("daqp.native", "situation-2", "high"),
        ("e47", "no-ramp-lam2-tau10", "low"),  # ‖x*‖∞ up to 1.75 rad/s: relative there
    ],
)
def test_distance_columns_recomputed_on_a_tiny_run(solver, scenario, preset):
    task = PAPER[scenario]
    row = run_one(solver, preset, task, 30).row.cells()
    # The same deterministic run, with a solver made as run_one makes it.
    traj = task.simulate(make_solver(solver, preset=preset), 30, H, engine="stepwise")
    theta = traj.theta[:-1]
    exact = np.clip(-task.lam * (theta - traj.theta_d), traj.lower, traj.upper)  # W = I
    dev = np.abs(traj.theta_dot - exact).max(axis=1)
    rel = dev / np.maximum(1.0, np.abs(exact).max(axis=1))
    assert row["max_dev_rel"] == pytest.approx(rel.max(), rel=1e-9, abs=1e-15)
    assert row["max_dev_exact"] == pytest.approx(dev.max(), rel=1e-9, abs=1e-15)
    assert row["accuracy_delta"] == DISTANCE[preset]
    assert row["accurate"] is bool(rel.max() <= DISTANCE[preset])
    if scenario == "no-ramp-lam2-tau10":
        assert row["max_dev_rel"] < row["max_dev_exact"]


def test_a_run_farther_than_delta_is_not_accurate(monkeypatch):
    monkeypatch.setattr(measure, "distance", lambda preset: -1.0)  # no answer is that close
    row = run_one("e47", "high", SITUATION_2, 5).row.cells()
    assert row["success"] and row["accurate"] is False


def _tables(lines: list[str]) -> dict[str, list[str]]:
    """Each "## Ranking at ..." section's first ranked solver."""
    out = {}
    for i, line in enumerate(lines):
        if line.startswith("## Ranking at "):
            head = next(j for j in range(i, len(lines)) if lines[j].startswith("| "))
            cells = [c.strip() for c in lines[head + 2].strip("|").split("|")]
            out[line] = cells[1]
    return out


def test_no_ranking_table_of_the_report_disagrees_with_its_verdict(tmp_path):
    # e47 is fastest but off δ on one run; osqp.native fastest of all but missed a scenario:
    # a ranking by success and time alone would put either first.
    rows = _matrix({"e47": 1.0, "daqp.native": 10.0, "osqp.native": 0.5, "piqp.native": 20.0})
    rows = [r for r in rows if not (r["solver"] == "osqp.native" and r["scenario"] == "sc-0")]
    next(r for r in rows if r["solver"] == "e47").update(accurate=False)
    path = tmp_path / "bench.md"
    write_report(Results.from_rows(rows), path)
    lines = path.read_text().splitlines()
    assert lines[:3] == ["# statadj solver benchmark", "", "## Verdict"]
    python, kernel = verdicts(Results.from_rows(rows), clocks=BOTH)
    assert python.winner == "daqp.native" and python.solvers == 3
    tables = _tables(lines)
    assert tables["## Ranking at `high`, family `paper`"] == f"`{python.winner}`"
    assert (
        tables["## Ranking at `high`, family `paper`, on the solver's kernel"]
        == f"`{kernel.winner}`"
    )
    text = "\n".join(lines)
    assert "2 / 2 / 2 of 3" in text or "3 / 2 / 2 of 3" in text
    assert "not ranked: a run off the optimum by more than δ" in text


def test_a_robots_report_has_only_what_its_run_measured(tmp_path):
    rows = _matrix({"e47": 1.0, "daqp.native": 10.0})
    for r in rows:
        r.update(family="my-arm", robot="my-arm")
    path = tmp_path / "bench.md"
    write_report(Results.from_rows(rows), path)
    text = path.read_text()
    for paper_only in ("Situation 2", "random pairs", "## Bars", "not measured (no"):
        assert paper_only not in text
    assert "| `e47` |" in text


def test_a_report_with_slices_ranks_the_same_as_its_verdict(tmp_path):
    rows = _matrix({"e47": 1.0, "daqp.native": 10.0})
    rows.append(_row("qpax", "sc-0", 1.5e6, slice="first 40 steps"))
    results = Results.from_rows(rows)
    assert "qpax" not in results.full_runs().distinct("solver")
    assert len(results.full_runs().repeats) == len(results.repeats)
    path = tmp_path / "bench.md"
    write_report(results, path)
    lines = path.read_text().splitlines()
    assert _tables(lines)["## Ranking at `high`, family `paper`"] == "`e47`"
    assert sum("`qpax`" in line for line in lines) == 2  # the slice table and the versions


def test_the_section_reads_rows_given_once_as_an_iterator():
    rows = _matrix({"e47": 4.0, "daqp.native": 5.0})
    rows.append(_row("qpax", "sc-0", 1.5e6, slice="first 40 steps"))
    text = "\n".join(verdict_section(iter(rows)))
    assert "### Real time" in text and "### Labelled slices" in text
