"""The verdicts first: per family (or robot) and preset, which solver is fastest, on two clocks.

Two verdicts, on the same candidates and the same scenarios:

- **called from Python** (:data:`PYTHON`): the *outside clock*, the harness's own clock around
  ``Solver.solve`` (``step_time_*``), the same boundary for every solver: what a user's Python
  controller pays;
- **the solver's kernel** (:data:`KERNEL`): the solver's own report (``backend_time_*``; E47: its
  kernel timed per QP), only for solvers whose own clock is present and unflagged
  (``own_clock_flag`` blank) on every run: what a compiled controller pays. A solver's report
  never enters the first verdict.

A *candidate* passes both accuracy rules on every run of the group (``success``, the ε-KKT
verdict, and ``accurate``, within the preset's δ of the exact optimum,
:data:`statadj.qp.presets.DISTANCE`) and ran every scenario of it; "of N" counts the solvers
that ran every scenario. Fastest: the lowest geometric mean over the scenarios of each scenario's
geometric mean of its repeats' medians, the measure whose ratio between two solvers is the
statistic of :func:`benchmarks.intervals.paired_ratio` (so the ranking and the interval never
disagree). The runner-up ÷ winner ratio carries the hierarchical, paired bootstrap interval
(scenarios, then the A, B repeat pairs); with fewer than 3 scenarios, each scenario's ratio with
its repeat interval instead. A verdict needs ≥ 3 runs of each of the two per scenario, else it
says *too few repeats*. Where a scenario's interval lies wholly on the other side of 1 the
verdict *depends on the scenario* and names the winners; *tied* only when the interval holds 1
and no scenario turns.

Beside them, the real-time verdict (:mod:`benchmarks.realtime`), on the same candidates.

Rows with a ``slice`` (a short labelled part of a run) and the compiled engine's row are never
ranked: the report shows them apart (:func:`slice_rows`, :data:`NOT_RANKED`).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from benchmarks.bench_entries import ClockScope, default_start, entry, known
from benchmarks.cells import finite, task, text, true
from benchmarks.intervals import (
    MIN_REPEATS,
    MIN_SCENARIOS,
    RESAMPLES,
    SEED,
    Interval,
    paired_ratio,
    scenario_ratios,
)
from benchmarks.noise import flag_noise, noise_of
from benchmarks.results import Results
from benchmarks.scenarios import FAMILIES
from statadj.qp.presets import DISTANCE, PRESETS

__all__ = [
    "KERNEL",
    "NOT_RANKED",
    "PYTHON",
    "Clock",
    "Standing",
    "Verdict",
    "candidates_of",
    "flat_runs",
    "group_order",
    "groups",
    "ranked",
    "runs_by_solver",
    "slice_rows",
    "verdict_rows",
    "verdicts",
]

#: Rows that are no candidates, and why (:attr:`~benchmarks.bench_entries.BenchEntry.unranked`).
NOT_RANKED = {e.name: e.unranked for e in known() if not e.ranks}


@dataclass(frozen=True)
class Clock:
    """One verdict's clock: its name, what it is, its (median, p99, worst) columns."""

    name: str
    what: str
    columns: tuple[str, str, str]


PYTHON = Clock(
    "called from Python",
    "the outside clock around `Solver.solve` (`step_time_*`), what a Python controller pays",
    ("step_time_median_us", "step_time_p99_us", "step_time_max_us"),
)
KERNEL = Clock(
    "the solver's kernel",
    "the solver's own clock (`backend_time_*`; E47: its kernel per QP), what a compiled "
    "controller pays",
    ("backend_time_median_us", "backend_time_p99_us", "backend_time_max_us"),
)


@dataclass
class Standing:
    """One candidate's place on one clock: the geometric mean over scenarios (µs), its
    (median, p99, worst) over its runs (medians of the first two, the largest worst step; None
    where not kept), its fewest runs of a scenario, and its noise."""

    solver: str
    gm_us: float
    stats: tuple
    runs: int
    noise: str = "not measured"


@dataclass
class Verdict:
    """One group's (family or robot) verdict on one clock at one preset.

    ``solvers`` counts the solvers that ran every scenario of the group; ``passing`` those of
    them passing every run on ``success``, on ``accurate`` and on both. ``ranking``: the
    candidates, fastest first. ``ratio``: runner-up ÷ winner with its interval (NaN ends with
    fewer than 3 scenarios); ``per_scenario``: each scenario's ratio with its repeat interval;
    ``winners``: each scenario's fastest where the verdict depends on the scenario; ``status``:
    "" or why there is no verdict ("not measured", "too few repeats", "none passes").
    """

    group: str
    preset: str
    clock: Clock
    solvers: int
    scenarios: list
    passing: dict[str, int]
    ranking: list[Standing] = field(default_factory=list)
    ratio: Interval | None = None
    per_scenario: list[Interval] = field(default_factory=list)
    winners: dict[str, list[str]] = field(default_factory=dict)
    status: str = ""
    reference: float | None = None  # the compiled engine's median step time, µs
    excluded: dict[str, str] = field(default_factory=dict)  # solver → why it is not ranked
    runs: dict[str, list[dict]] = field(default_factory=dict, repr=False)  # solver → its rows

    @property
    def winner(self) -> str | None:
        return self.ranking[0].solver if self.ranking else None

    @property
    def runner_up(self) -> str | None:
        return self.ranking[1].solver if len(self.ranking) > 1 else None

    @property
    def repeats(self) -> int:
        """The fewest runs of a scenario of the winner and the runner-up (0 without a winner)."""
        return min((st.runs for st in self.ranking[:2]), default=0)

    @property
    def depends(self) -> bool:
        """The winner changes between scenarios: some scenario's interval lies below 1."""
        return bool(self.winners)

    @property
    def tied(self) -> bool:
        """Neither is shown faster and no scenario turns: the interval holds 1 (or, with fewer
        than 3 scenarios, no scenario's interval lies above 1)."""
        if self.depends or self.ratio is None or self.status:
            return False
        if self.ratio.has_interval:
            return self.ratio.contains_one
        return bool(self.per_scenario) and not all(p.above_one for p in self.per_scenario)


def groups(rows: list[dict]) -> dict[tuple[str, str], list[dict]]:
    """The rows by (group, preset): the family, or "family / robot" where it has several."""
    robots: dict[str, set] = defaultdict(set)
    for r in rows:
        robots[r["family"] or "paper"].add(r.get("robot") or "")
    out: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        family = r["family"] or "paper"
        many = len(robots[family]) > 1
        out[(f"{family} / {r.get('robot')}" if many else family, r["preset"])].append(r)
    return out


def runs_by_solver(rows: list[dict]) -> dict[str, dict[tuple, list[dict]]]:
    """Per solver, per task (:func:`task`), its runs (the repeats)."""
    runs: dict[str, dict[tuple, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        runs[r["solver"]][task(r)].append(r)
    return runs


def flat_runs(by_task: dict) -> list[dict]:
    """One solver's runs of :func:`runs_by_solver`, every task's in one list."""
    return [r for v in by_task.values() for r in v]


def _has_clock(runs: list[dict], clock: Clock) -> bool:
    """Every run has ``clock``'s median, and (own clock) no flag on it."""
    if any(finite(r.get(clock.columns[0])) is None for r in runs):
        return False
    return clock is PYTHON or not any(text(r.get("own_clock_flag")) for r in runs)


def _stats(runs: list[dict], columns: tuple[str, str, str]) -> tuple:
    """(median of medians, median of p99s, largest worst step) over ``runs``; None if not kept."""
    cells = [[v for r in runs if (v := finite(r.get(c))) is not None] for c in columns]
    return tuple(
        (float(reduce(v)) if v else None)
        for v, reduce in zip(cells, (np.median, np.median, max), strict=True)
    )


def _by_repeat(runs: list[dict], column: str) -> dict[int, float]:
    return {
        int(r.get("repeat") or 0): t
        for r in runs
        if (t := finite(r.get(column))) is not None and t > 0
    }


def _gm(values) -> float:
    return float(np.exp(np.mean(np.log(values))))


def _pairs(a: dict, b: dict, tasks: list, column: str) -> tuple[list, list]:
    """Per task, B's and A's times of the repeats both have (repeat r with repeat r)."""
    num, den = [], []
    for t in tasks:
        ta, tb = _by_repeat(a[t], column), _by_repeat(b[t], column)
        common = sorted(set(ta) & set(tb))
        num.append([tb[k] for k in common])
        den.append([ta[k] for k in common])
    return num, den


def candidates_of(runs: dict, tasks: list, clock: Clock) -> tuple[set, dict, set]:
    """The solvers that ran every task; how many of them pass each accuracy rule; and the
    candidates: those passing both with ``clock`` on every run."""
    every = {s for s, by in runs.items() if set(by) >= set(tasks)}
    ok = {s for s in every if all(true(r.get("success")) for r in flat_runs(runs[s]))}
    accurate = {s for s in every if all(true(r.get("accurate")) for r in flat_runs(runs[s]))}
    both = {s for s in ok & accurate if _has_clock(flat_runs(runs[s]), clock)}
    return every, {"success": len(ok), "accurate": len(accurate), "both": len(ok & accurate)}, both


def _why_not(by_task: dict, tasks: list, clock: Clock) -> str:
    """Why a solver is no candidate of its group on ``clock``."""
    flat = flat_runs(by_task)
    if not set(by_task) >= set(tasks):
        return f"ran {len(set(by_task) & set(tasks))} of {len(tasks)} scenarios"
    if not all(true(r.get("success")) for r in flat):
        return "failed a run (ε-KKT)"
    if not all(true(r.get("accurate")) for r in flat):
        return "a run off the optimum by more than δ"
    if any(text(r.get("own_clock_flag")) for r in flat) and clock is KERNEL:
        flags = sorted({text(r.get("own_clock_flag")) for r in flat} - {""})
        return "own clock flagged: " + "; ".join(flags)
    return "no such clock"


def _standings(runs: dict, tasks: list, solvers: set, clock: Clock) -> list[Standing]:
    out = []
    for s in solvers:
        per_task = [_by_repeat(runs[s][t], clock.columns[0]) for t in tasks]
        if any(not v for v in per_task):
            continue
        gm = _gm([_gm(list(v.values())) for v in per_task])
        flat = flat_runs(runs[s])
        out.append(
            Standing(s, gm, _stats(flat, clock.columns), min(map(len, per_task)), noise_of(flat))
        )
    return sorted(out, key=lambda st: (st.gm_us, st.solver))


def _scenario_winners(runs: dict, tasks: list, ranking: list[Standing], clock: Clock) -> dict:
    """Per candidate, the scenarios it is fastest on (geometric mean of its repeats)."""
    winners: dict[str, list[str]] = defaultdict(list)
    for t in tasks:
        best = min(
            ranking,
            key=lambda st: _gm(list(_by_repeat(runs[st.solver][t], clock.columns[0]).values())),
        )
        winners[best.solver].append(t[0])
    return dict(winners)


def _verdict(group: str, preset: str, rows: list[dict], clock: Clock, engine) -> Verdict:
    """The verdict of one group at one preset on ``clock`` (candidate rows at default starts)."""
    tasks = sorted({task(r) for r in rows})
    runs = runs_by_solver(rows)
    every, passing, both = candidates_of(runs, tasks, clock)
    v = Verdict(group, preset, clock, len(every), tasks, passing, reference=engine)
    v.ranking = _standings(runs, tasks, both, clock)
    v.excluded = {s: _why_not(runs[s], tasks, clock) for s in sorted(set(runs) - both)}
    ranked_ = {st.solver for st in v.ranking}
    v.excluded |= {s: "a time of zero on a scenario" for s in sorted(both - ranked_)}
    v.runs = {s: flat_runs(by) for s, by in runs.items()}
    if not v.ranking:
        measured = any(_has_clock(flat_runs(runs[s]), clock) for s in every)
        v.status = "none passes every run" if measured else "not measured"
        return v
    if len(v.ranking) < 2:
        return v
    a, b = runs[v.ranking[0].solver], runs[v.ranking[1].solver]
    num, den = _pairs(a, b, tasks, clock.columns[0])
    if min(len(n) for n in num) < MIN_REPEATS:
        v.status = "too few repeats"
        v.ratio = paired_ratio(num, den) if all(num) else None
        return v
    v.ratio = paired_ratio(num, den)
    v.per_scenario = scenario_ratios(num, den)
    if any(p.below_one for p in v.per_scenario):
        v.winners = _scenario_winners(runs, tasks, v.ranking, clock)
    return v


def _engine_reference(rows: list[dict]) -> float | None:
    times = [
        t
        for r in rows
        if entry(r["solver"], maybe_plugin=True).scope is ClockScope.RUN
        if (t := finite(r.get("step_time_median_us")))
    ]
    return float(np.median(times)) if times else None


def slice_rows(rows: Iterable[dict]) -> list[dict]:
    """The rows of a labelled slice (``slice`` set): reported on their own, never ranked."""
    return [r for r in rows if text(r.get("slice"))]


def _all_rows(results_or_rows) -> list[dict]:
    rows = results_or_rows
    if isinstance(rows, Results):
        rows = rows.records() + rows.arms + rows.repeats
    return [dict(r) for r in rows]


def verdict_rows(results_or_rows) -> list[dict]:
    """The rows every verdict and profile reads: the full runs at their solver's default start
    (slices apart), noise flagged afresh (on copies: stored rows are not rewritten)."""
    rows = [
        r
        for r in _all_rows(results_or_rows)
        if (r.get("start") or default_start(r["solver"])) == default_start(r["solver"])
        and not text(r.get("slice"))
    ]
    return flag_noise(rows)


def group_order(presets: list):
    """The sort key of a (group, preset): families in :data:`FAMILIES` order, then ``presets``'."""
    order = {f: i for i, f in enumerate(FAMILIES)}

    def place(key: tuple[str, str]) -> tuple:
        family = key[0].split(" / ")[0]
        return (order.get(family, len(order)), key[0], presets.index(key[1]))

    return place


def verdicts(results_or_rows, clocks: tuple[Clock, ...] = (PYTHON,)) -> list[Verdict]:
    """Every group's :class:`Verdict` per preset and clock of ``clocks`` (default: called from
    Python; the report asks for both), in family, preset, clock order: from a
    :class:`~benchmarks.results.Results` or bench.csv rows (a robot report's own)."""
    rows = verdict_rows(results_or_rows)
    by_group = groups(rows)
    out = []
    for key in sorted(by_group, key=group_order(list(PRESETS))):
        mine = by_group[key]
        engine = _engine_reference(mine)
        candidates = [r for r in mine if r["solver"] not in NOT_RANKED]
        if not candidates:
            continue
        for clock in clocks:
            v = _verdict(*key, candidates, clock, engine)
            for r in mine:  # the oracle and the engine: shown, never ranked
                if r["solver"] in NOT_RANKED:
                    v.excluded[r["solver"]] = NOT_RANKED[r["solver"]]
                    v.runs.setdefault(r["solver"], []).append(r)
            out.append(v)
    return out


def ranked(rows: list[dict], clock: Clock = PYTHON) -> list[str]:
    """The candidates of one group's rows at one preset on ``clock``, fastest first
    (:mod:`benchmarks.confirm` repeats the first two of each verdict's clock)."""
    rows = [r for r in verdict_rows(rows) if r["solver"] not in NOT_RANKED]
    if not rows:
        return []
    g, p = rows[0]["family"] or "paper", rows[0]["preset"]
    return [st.solver for st in _verdict(g, p, rows, clock, None).ranking]


#: The bootstrap's description, for the report and the docs.
BOOTSTRAP_NOTE = (
    f"a hierarchical, paired bootstrap ({RESAMPLES} resamples, seed {SEED}): the scenarios with "
    "replacement, then within each its A, B repeat pairs; 95 % expanded-percentile interval; "
    f"fewer than {MIN_SCENARIOS} scenarios: each scenario's ratio with its repeat interval"
)

DELTAS = ", ".join(f"1e{math.log10(d):.0f} at `{p}`" for p, d in DISTANCE.items())
