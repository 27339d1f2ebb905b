"""bench.md's tables after the rankings: where the time goes, the other clocks' rankings, the
worst case per family, the correct rate per preset and the failures with their findings."""

from __future__ import annotations

import math
import re
from collections import defaultdict

import numpy as np

from benchmarks.findings import failure_finding
from benchmarks.results import Results
from benchmarks.summary import correct_rates, time_shares
from benchmarks.verdict import KERNEL
from statadj.io.render import md_table

__all__ = [
    "PRESET_ORDER",
    "fmt",
    "cell",
    "failure_kind",
    "time_table",
    "group_heading",
    "kernel_rankings",
    "ranking_table",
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


def _drop_blank(header: list[str], cells: list[list[str]], align: str) -> tuple:
    """The table without its columns that are "—" in every row (a run that measured none)."""
    keep = [i for i in range(len(header)) if i == 0 or any(row[i] != "—" for row in cells)]
    return (
        [header[i] for i in keep],
        [[row[i] for i in keep] for row in cells],
        "".join(align[i] for i in keep),
    )


def _pair(a: float, b: float) -> str:
    return "—" if a != a and b != b else f"{fmt(a)} / {fmt(b)}"


def _factor(value: float) -> str:
    return "—" if value != value else f"{value:.2f}×"


def time_table(results: Results, preset: str = "high") -> list[str]:
    """Where the time goes at ``preset``: per solver row the outside clock, its own report, the
    binding floor and the adapter's overhead, qpsolvers' clocks, and the replay's."""
    shares = time_shares(results, preset)
    if not shares:
        return []
    lines = [
        f"## Where the time goes (at `{preset}`)",
        "",
        "Per solver row, medians over its solved runs of each run's median per-step time: the"
        " outside clock (the harness's own, around `Solver.solve`, the same boundary for every"
        " solver; for E47 in the compiled engine, its whole run's wall time over its steps); the"
        " solver's own report (E47: its kernel timed per QP; never a ranking input); the binding"
        " floor (the backend's own binding, update, solve and read-back, in a bare loop over"
        " the same QPs) and the adapter's overhead (outside clock − floor); qpsolvers' build_time"
        " and solve_time for the qpsolvers rows; the replay's per-QP minima (a hot loop over each"
        " run's own QPs, nothing but the solver between two calls: what a user's own loop over"
        " the same calls measures) and, per replayed run, its closed loop's median call over its"
        " replay's (what the loop's own work between calls adds to each: a controller's step"
        " does such work too). Fastest outside clock first; a column no run measured is left"
        " out.",
        "",
    ]
    header = ["solver", "outside clock (µs)", "own clock (µs)", "floor / overhead (µs)"]
    header += ["qpsolvers build / solve (µs)", "replay outside / own (µs)", "closed ÷ replay"]
    header += ["own clock"]
    cells = [
        [f"`{t.solver}`", fmt(t.wall_us), fmt(t.own_us), _pair(t.floor_us, t.overhead_us)]
        + [_pair(t.build_us, t.qps_solve_us), _pair(t.replay_wall_us, t.replay_own_us)]
        + [_factor(t.loop_factor), cell(t.clock) or "—"]
        for t in shares
    ]
    header, cells, align = _drop_blank(header, cells, "lrrrrrrl")
    return lines + md_table(header, cells, align) + [""]


def group_heading(group: str) -> str:
    """A verdict group as a heading names it: "family `urdf`, robot `panda`"."""
    family, _, robot = group.partition(" / ")
    return f"family `{family}`" + (f", robot `{robot}`" if robot else "")


def ranking_table(v) -> list[str]:
    """The ranking of one :class:`~benchmarks.verdict.Verdict`: its candidates by its rules,
    fastest first, then the solvers it does not rank and why (the table cannot disagree with
    the verdict: it is the verdict's own order)."""
    header = ["#", "solver", "runs", "÷ winner", "median / p99 / worst (µs)"]
    header += ["deadline misses", "max ‖x − x*‖∞"]
    best = v.ranking[0].gm_us if v.ranking else math.nan
    cells = []
    for i, st in enumerate(v.ranking, start=1):
        runs = v.runs[st.solver]
        cells.append(
            [str(i), f"`{st.solver}`", str(len(runs)), fmt(st.gm_us / best, ".2f")]
            + [" / ".join("—" if x is None else format(x, ".3g") for x in st.stats)]
            + [_misses(runs), fmt(_largest(runs, "max_dev_exact"), ".1e")]
        )
    for solver, why in v.excluded.items():
        runs = v.runs[solver]
        cells.append(
            ["—", f"`{solver}`", str(len(runs)), f"not ranked: {why}", "—", _misses(runs)]
            + [fmt(_largest(runs, "max_dev_exact"), ".1e")]
        )
    header, cells, align = _drop_blank(header, cells, "rlrrrrr")
    return md_table(header, cells, align)


def _numbers(runs: list[dict], column: str) -> list[float]:
    return [
        float(x)
        for r in runs
        if isinstance(x := r.get(column), (int, float)) and not isinstance(x, bool) and x == x
    ]


def _largest(runs: list[dict], column: str) -> float:
    values = _numbers(runs, column)
    return max(values) if values else math.nan


def _misses(runs: list[dict]) -> str:
    values = _numbers(runs, "deadline_misses")
    return str(int(sum(values))) if values else "—"


def kernel_rankings(table: list) -> list[str]:
    """A ranking per group and preset on the solver's kernel (the second verdict's rules and
    scenarios), where some candidate has an own clock."""
    lines = []
    for v in table:
        if v.clock is not KERNEL or not v.ranking:
            continue
        lines += [
            f"## Ranking at `{v.preset}`, {group_heading(v.group)}, on the solver's kernel",
            "",
            "The second verdict's ranking: the solver's own clock (`backend_time_*`; E47: its"
            " kernel per QP), over the candidates whose own clock is present and unflagged on"
            " every run; the same accuracy rules and scenarios as the outside clock's.",
            "",
            *ranking_table(v),
            "",
        ]
    return lines


def _worst_cells(solver: str, runs: list[dict], why: str = "") -> tuple[float, list[str]]:
    """(its worst step, its cells) over a solver's solved runs."""
    ok = [r for r in runs if r.get("success") is True]
    name = f"`{solver}`" + (f" (not ranked: {why})" if why else "")
    if not ok:
        return math.inf, [name, f"0/{len(runs)}", "—", "—", "—", "—"]
    worst = _largest(ok, "step_time_max_us")
    p999 = _numbers(ok, "step_time_p999_us")
    misses = int(sum(_numbers(ok, "deadline_misses")))
    steps = int(sum(_numbers(ok, "n_steps")))
    return worst, [
        name,
        f"{len(ok)}/{len(runs)}",
        fmt(float(np.median(p999)) if p999 else math.nan),
        fmt(max(p999) if p999 else math.nan),
        fmt(worst),
        f"{misses}/{steps}",
    ]


def worst_case(table: list, preset: str = "high") -> list[str]:
    """Per group at ``preset``, the worst per-step outside-clock times: the verdict's candidates
    by their worst step (the real-time verdict's order), then the solvers it does not rank."""
    mine = [v for v in table if v.preset == preset and v.clock is not KERNEL]
    if not mine:
        return []
    lines = [
        f"## Worst case per group (at `{preset}`)",
        "",
        "Per solver, over its solved runs of the group: the p99.9 of each run's per-step"
        " outside-clock times (median over the runs, and the worst run), the largest step of any"
        " run, and the steps that missed the deadline out of all steps; the verdict's candidates"
        " by least worst step first, then the solvers it does not rank."
        " `bench_hist_<family>.png` draws the distributions.",
        "",
    ]
    header = ["solver", "solved", "p99.9 step, median run (µs)", "p99.9 step, worst run (µs)"]
    header += ["max step (µs)", "deadline misses / steps"]
    for v in mine:
        ranked = sorted(
            (_worst_cells(st.solver, v.runs[st.solver]) for st in v.ranking),
            key=lambda wc: wc[0],
        )
        rest = [_worst_cells(s, v.runs[s], why) for s, why in v.excluded.items()]
        lines += [f"{v.group}:", ""]
        lines += md_table(header, [c for _, c in ranked + rest], "lrrrrr") + [""]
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
