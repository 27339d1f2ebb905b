"""bench.md's tables after the rankings: where the time goes, the other clocks' rankings, the
worst case per family, the correct rate per preset and the failures with their findings."""

from __future__ import annotations

import re
from collections import defaultdict

import numpy as np

from benchmarks.findings import failure_finding
from benchmarks.results import Results
from benchmarks.summary import CLOCKS, correct_rates, families_in, rank_by_clock, time_shares
from statadj.io.render import md_table
from statadj.model.paper import H

__all__ = [
    "PRESET_ORDER",
    "RANK_HEAD",
    "RANK_ALIGN",
    "fmt",
    "cell",
    "rank_cells",
    "failure_kind",
    "time_table",
    "clock_rankings",
    "worst_case",
    "correct_rate",
    "failures",
]

PRESET_ORDER = ["default", "high", "mid", "low"]


def fmt(x: float, spec: str = ".3g") -> str:
    """``x`` formatted by ``spec``; a dash for NaN (not measured)."""
    return "—" if x != x else format(x, spec)


def cell(text: str) -> str:
    """A failure message fit for one Markdown table cell."""
    return text.replace("|", "/").replace("\n", " ")


def time_table(results: Results, preset: str = "high") -> list[str]:
    """Where the time goes at ``preset``: the three clocks per solver row, and the replay's."""
    shares = time_shares(results, preset)
    if not shares:
        return []
    lines = [
        f"## Where the time goes (at `{preset}`)",
        "",
        "Per solver row, medians over its solved runs of each run's median per-step time: the"
        " step time (statadj's interface wall time, the whole `Solver.solve` call; for E47 in"
        " the compiled engine, its whole run's wall time over its steps, not a per-call time),"
        " the solver's own clock (which one in the last column; E47's is the kernel the engine"
        " runs for the run's W in a compiled loop over the run's QPs, a mean per QP), the"
        " overhead share (the part of the step time outside the own clock, from each run's"
        " totals: for E47 through `Solver.solve`, what its `E47Solver.solve` call costs beyond"
        " that kernel; for E47 in the compiled engine, the rest of the engine's step: the bounds,"
        " z, the check of every answer, the Euler step), qpsolvers' own build_time and"
        " solve_time for the qpsolvers rows, and the replay's per-QP minima (paper scenarios,"
        " warm-started in order; the engine has no per-QP call to replay). Fastest own clock"
        " first; solvers without an own clock last.",
        "",
    ]
    header = ["solver", "step time (µs)", "own clock (µs)", "overhead", "qpsolvers build (µs)"]
    header += ["qpsolvers solve (µs)", "replay interface (µs)", "replay own (µs)", "own clock"]
    cells = [
        [f"`{t.solver}`", fmt(t.wall_us), fmt(t.own_us)]
        + [fmt(100 * t.overhead, ".0f") + ("" if t.overhead != t.overhead else " %")]
        + [fmt(t.build_us), fmt(t.qps_solve_us), fmt(t.replay_wall_us), fmt(t.replay_own_us)]
        + [cell(t.clock) or "none"]
        for t in shares
    ]
    return lines + md_table(header, cells, "lrrrrrrrl") + [""]


#: The header of a ranking table before its time columns, and its alignment.
RANK_HEAD, RANK_ALIGN = ["#", "solver", "success", "sgm ratio"], "rlrr"


def rank_cells(i: int, r) -> list[str]:
    """The cells of :data:`RANK_HEAD` for the ``i``-th :class:`~.summary.Ranking` ``r``."""
    return [str(i), f"`{r.solver}`", f"{r.successes}/{r.runs}", fmt(r.ratio, ".2f")]


def clock_rankings(results: Results, preset: str = "high") -> list[str]:
    """A ranking at ``preset`` on each clock but the interface's (which the per-family rankings
    have)."""
    lines = []
    for clock, what in CLOCKS.items():
        if clock == "step_time_median_us":
            continue
        ranking = rank_by_clock(results, preset, clock)
        if not ranking:
            continue
        over = (
            " The replay's rankings count the replayed scenarios only (those some solver's run"
            " was replayed on): a run elsewhere has no replay to fail."
            if clock.startswith("replay_")
            else ""
        )
        lines += [
            f"## Ranking at `{preset}` by {what}",
            "",
            "As the rankings above, on this clock; only solvers that have it." + over,
            "",
        ]
        cells = [rank_cells(i, r) + [fmt(r.median_us)] for i, r in enumerate(ranking, start=1)]
        lines += md_table(RANK_HEAD + ["median (µs)"], cells, RANK_ALIGN + "r") + [""]
    return lines


def _worst_rows(runs: Results) -> list[list[str]]:
    """One row per solver of ``runs``: its worst steps over its solved runs, fewest first."""
    rows = []
    for solver, mine in runs.by_solver():
        ok = mine.solved()
        if not len(ok):
            rows.append((np.inf, [f"`{solver}`", f"0/{len(mine)}", "—", "—", "—", "—"]))
            continue
        worst = float(np.max(ok.values("step_time_max_us")))
        p999 = np.array(ok.values("step_time_p999_us"), dtype=float)
        misses, steps = int(sum(ok.values("deadline_misses"))), int(sum(ok.values("n_steps")))
        rows.append(
            (
                worst,
                [f"`{solver}`", f"{len(ok)}/{len(mine)}"]
                + [fmt(float(np.nanmedian(p999)) if np.isfinite(p999).any() else np.nan)]
                + [fmt(float(np.nanmax(p999)) if np.isfinite(p999).any() else np.nan)]
                + [fmt(worst), f"{misses}/{steps}"],
            )
        )
    return [r for _, r in sorted(rows, key=lambda r: r[0])]


def worst_case(results: Results, preset: str = "high") -> list[str]:
    """Per family, the worst per-step interface times of each solver at ``preset``."""
    at = results.at(preset)
    fams = families_in(at)
    if not fams:
        return []
    lines = [
        f"## Worst case per family (at `{preset}`)",
        "",
        "Per solver, over its solved runs of the family: the p99.9 of each run's per-step"
        " interface times (median over the runs, and the worst run), the largest step of any run,"
        f" and the steps that missed the deadline h = {H * 1e3:g} ms out of all steps; least"
        " worst step first, solvers with no solved run last. For `e47.engine` every step is the"
        " run's mean (the compiled engine keeps no clock per step), so its p99.9 and max are that"
        " mean. `bench_hist_<family>.png` draws the distributions.",
        "",
    ]
    header = ["solver", "solved", "p99.9 step, median run (µs)", "p99.9 step, worst run (µs)"]
    header += ["max step (µs)", "deadline misses / steps"]
    for fam in fams:
        lines += [f"Family `{fam}`:", ""]
        lines += md_table(header, _worst_rows(at.of_family(fam)), "lrrrrr") + [""]
    return lines


def correct_rate(results: Results) -> list[str]:
    """qpbenchmark's correct rate, per preset over each solver's problems (scenarios)."""
    rates = correct_rates(results)
    presets = [p for p in PRESET_ORDER if any(r.preset == p for r in rates)]
    lines = [
        "## Correct rate",
        "",
        "qpbenchmark's correct rate, per preset (each column on its own, never pooled) over the"
        " scenarios a solver ran: a scenario is answered correctly unless the solver reported an"
        " answer as solved that statadj's checks then rejected; a failure it admitted (a failed"
        " status, the iteration cap, a crash) counts as correct, as in qpbenchmark. Cells: the"
        " rate (rejected claims, admitted failures, of scenarios).",
        "",
    ]
    wrong = sorted({r.solver for r in rates if r.incorrect})
    if not wrong:
        return lines + ["No solver claimed an answer that the checks rejected: 100 % for all.", ""]
    by = {(r.solver, r.preset): r for r in rates}
    cells = []
    for solver in wrong:
        row = [f"`{solver}`"]
        for p in presets:
            r = by.get((solver, p))
            row.append(
                "—"
                if r is None
                else f"{100 * r.rate:.0f} % ({r.incorrect}, {r.admitted}, of {r.problems})"
            )
        cells.append(row)
    rest = len({r.solver for r in rates}) - len(wrong)
    lines += md_table(["solver", *(f"`{p}`" for p in presets)], cells, "l" + "r" * len(presets))
    return lines + ["", f"The other {rest} solvers: 100 % at every preset they ran.", ""]


def failure_kind(message: str) -> str:
    """The message without the solver, step and numbers: what kind of failure it was."""
    body = re.sub(r"^solver '[^']*'( at step \d+)?: ", "", message)
    return re.sub(r"-?\d+(\.\d+)?(e[-+]?\d+)?", "#", body)


def failures(results: Results) -> list[str]:
    """The failed runs grouped by solver and kind, then the measured finding behind each."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in results.failed().records():
        groups[(r["solver"], failure_kind(r["failure"]))].append(r)
    if not groups:
        return ["## Failures", "", "None: every run solved and validated every step.", ""]
    lines = [
        "## Failures",
        "",
        "Failed runs grouped by solver and kind of failure (numbers elided as #), with how many"
        " runs each preset lost that way and one example; bench.csv has every message.",
        "",
    ]
    cells = []
    for (solver, kind), rs in sorted(groups.items()):
        counts = defaultdict(int)
        for r in rs:
            counts[r["preset"]] += 1
        lost = ", ".join(f"{p} {counts[p]}" for p in PRESET_ORDER if counts[p])
        ex = rs[0]
        example = f"{ex['preset']}:{ex['scenario']}: {ex['failure']}"
        cells.append([f"`{solver}`", cell(kind), lost, cell(example)])
    lines += md_table(["solver", "failure", "runs lost", "example"], cells) + [""]
    found = [(s, failure_finding(s)) for s in sorted({s for s, _ in groups})]
    found = [(s, f) for s, f in found if f]
    if found:
        lines += ["What was measured behind them (`benchmarks/findings.py`):", ""]
        lines += [f"- `{s}`: {f.rstrip(';')}." for s, f in found] + [""]
    return lines
