"""The verdict first: per family (or robot) and preset, the fastest solver that passes every run.

A run passes on two verdicts: ``success`` (every step solved and validated as an ε-KKT point,
qpbenchmark's verdict) and ``accurate`` (every step within the preset's δ of the exact optimum,
:data:`statadj.qp.presets.DISTANCE`); the ranking uses both. Among the solvers that pass both on
every run of a group (every scenario, every repeat), the fastest has the lowest shifted geometric
mean (:func:`benchmarks.summary.sgm`) over the group's scenarios of each scenario's interface
median step time (``step_time_median_us``, the mean of its repeats), as the rankings have it. The
runner-up's ratio to it carries a 95 % bootstrap interval over scenarios and, within each,
repeats (:func:`benchmarks.starts.bootstrap_ratio`); the two are *tied* when the interval
contains 1. A run whose repeats disagree by more than :data:`NOISE_SPREAD` is *noisy*
(:func:`flag_noise`), and its solver is marked in the table.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from benchmarks.measure import E47_ENGINE, default_start
from benchmarks.results import Results
from benchmarks.scenarios import FAMILIES
from benchmarks.starts import BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, bootstrap_ratio
from benchmarks.summary import SHIFT_US, sgm
from statadj.io.render import md_table
from statadj.qp.presets import DISTANCE, PRESETS

__all__ = [
    "NOISE_SPREAD",
    "NOT_RANKED",
    "Verdict",
    "flag_noise",
    "groups",
    "ranked",
    "verdicts",
    "verdict_table",
    "verdict_section",
]

#: A run is noisy when its repeats' median step times spread more than this: (max − min) / min.
NOISE_SPREAD = 0.25
#: Rows that are no candidates, and why.
NOT_RANKED = {
    "exact": "the oracle every answer is measured against",
    E47_ENGINE: "its step time is its whole run's wall time over its steps, no per-call time",
}
#: The interface clock's and the own clock's (median, p99, worst) columns of a run.
INTERFACE = ("step_time_median_us", "step_time_p99_us", "step_time_max_us")
OWN = ("backend_time_median_us", "backend_time_p99_us", "backend_time_max_us")


def _finite(value) -> float | None:
    """A cell as a float; None when it is blank or not a number."""
    numeric = isinstance(value, (int, float, np.number)) and not isinstance(value, (bool, np.bool_))
    return float(value) if numeric and math.isfinite(value) else None


def _true(value) -> bool:
    """A boolean cell that is True (blank, pd.NA: False)."""
    return isinstance(value, (bool, np.bool_)) and bool(value)


def _task(row: dict) -> tuple[str, int]:
    """The task a row ran: its scenario and steps (a bench.csv may hold one at several)."""
    return row["scenario"], row.get("n_steps") or 0


def _run(row: dict) -> tuple:
    """The run a row is a repeat of: its key without the repeat."""
    start = row.get("start") or default_start(row["solver"])
    return (row.get("robot") or "", row["solver"], row["preset"], *_task(row), start)


def flag_noise(rows: list[dict]) -> list[dict]:
    """Set ``repeat_spread`` and ``noisy`` on every row (in place; returns ``rows``).

    ``repeat_spread`` is (max − min) / min of the per-repeat ``step_time_median_us`` of the run
    the row is a repeat of (blank with fewer than two timed repeats); ``noisy`` is
    ``repeat_spread`` > :data:`NOISE_SPREAD` (False when blank).
    """
    times: dict[tuple, list[float]] = defaultdict(list)
    for r in rows:
        t = _finite(r.get("step_time_median_us"))
        if t is not None:
            times[_run(r)].append(t)
    for r in rows:
        t = times.get(_run(r), [])
        spread = (max(t) - min(t)) / min(t) if len(t) > 1 and min(t) > 0 else None
        r["repeat_spread"] = "" if spread is None else spread
        r["noisy"] = spread is not None and spread > NOISE_SPREAD
    return rows


@dataclass
class Verdict:
    """One group's (family or robot) verdict at one preset.

    ``passing`` counts the candidate solvers passing every run on ``success``, on ``accurate``
    and on both; ``interface``/``own`` are the winner's (median, p99, worst step) in µs (medians
    over its runs of their median and p99, the largest step of any), None where not kept.
    ``ratio`` is runner-up / winner with its 95 % interval.
    """

    group: str
    preset: str
    solvers: int
    scenarios: int
    repeats: int
    passing: dict[str, int]
    winner: str | None = None
    sgm_us: float = math.nan
    interface: tuple = (None, None, None)
    own: tuple = (None, None, None)
    runner_up: str | None = None
    ratio: tuple[float, float, float] | None = None
    noisy: list[str] = field(default_factory=list)

    @property
    def tied(self) -> bool:
        """The tie rule: the runner-up's ratio interval contains 1."""
        return self.ratio is not None and self.ratio[1] <= 1.0 <= self.ratio[2]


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


def _sgm_axis(values: np.ndarray, axis: int = -1) -> np.ndarray:
    """:func:`~benchmarks.summary.sgm` along ``axis``, vectorised (the bootstrap's centre: a
    thousand times faster than one call per resample)."""
    return np.exp(np.mean(np.log(np.asarray(values) + SHIFT_US), axis=axis)) - SHIFT_US


def _stats(runs: list[dict], columns: tuple[str, str, str]) -> tuple:
    """(median of medians, median of p99s, largest worst step) over ``runs``; None if not kept."""
    cells = [[v for r in runs if (v := _finite(r.get(c))) is not None] for c in columns]
    return tuple(
        (float(reduce(v)) if v else None)
        for v, reduce in zip(cells, (np.median, np.median, max), strict=True)
    )


def _by_solver(rows: list[dict]) -> dict[str, dict[str, list[dict]]]:
    """Per solver, per task (:func:`_task`), its runs (the repeats)."""
    runs: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        runs[r["solver"]][_task(r)].append(r)
    return runs


def _passing(runs: dict, scenarios: list[str], test: str) -> set[str]:
    """The solvers with a run on every scenario whose every run passes ``test``."""
    return {
        s
        for s, by in runs.items()
        if len(by) == len(scenarios) and all(_true(r[test]) for v in by.values() for r in v)
    }


def _verdict(group: str, preset: str, rows: list[dict]) -> Verdict:
    """The verdict of one group at one preset (rows at default starts, candidates only)."""
    scenarios = sorted({_task(r) for r in rows})
    runs = _by_solver(rows)
    ok, accurate = _passing(runs, scenarios, "success"), _passing(runs, scenarios, "accurate")
    both = ok & accurate
    verdict = Verdict(
        group,
        preset,
        len(runs),
        len(scenarios),
        max(len(v) for by in runs.values() for v in by.values()),
        {"success": len(ok), "accurate": len(accurate), "both": len(both)},
        noisy=sorted(s for s in runs if any(_true(r.get("noisy")) for r in _flat(runs[s]))),
    )
    times, sgm_of = _times(runs, scenarios, both)
    ranked = sorted(both, key=lambda s: (sgm_of[s], s))
    if not ranked:
        return verdict
    winner = verdict.winner = ranked[0]
    verdict.sgm_us = sgm_of[winner]
    verdict.interface = _stats(_flat(runs[winner]), INTERFACE)
    verdict.own = _stats(_flat(runs[winner]), OWN)
    if len(ranked) > 1:
        verdict.runner_up = ranked[1]
        verdict.ratio = bootstrap_ratio(times[ranked[1]], times[winner], centre=_sgm_axis)
    return verdict


def _times(runs: dict, scenarios: list, solvers: set[str]) -> tuple[dict, dict]:
    """Per solver of ``solvers``, per scenario (in one order for all), its repeats' median step
    times; and the shifted geometric mean over scenarios of their means (the ranking's)."""
    times = {
        s: [[r["step_time_median_us"] for r in runs[s][c]] for c in scenarios] for s in solvers
    }
    return times, {s: sgm([np.mean(t) for t in times[s]]) for s in solvers}


def ranked(rows: list[dict]) -> list[str]:
    """The solvers of one group's rows at one preset that pass both verdicts on every run,
    fastest first (the verdict's candidates; :mod:`benchmarks.confirm` repeats the first two)."""
    rows = _rows(rows)
    scenarios = sorted({_task(r) for r in rows})
    runs = _by_solver(rows)
    both = _passing(runs, scenarios, "success") & _passing(runs, scenarios, "accurate")
    _, sgm_of = _times(runs, scenarios, both)
    return sorted(both, key=lambda s: (sgm_of[s], s))


def _flat(by_scenario: dict[str, list[dict]]) -> list[dict]:
    return [r for v in by_scenario.values() for r in v]


def _rows(results_or_rows) -> list[dict]:
    """The candidate rows at their solver's default start."""
    rows = results_or_rows
    if isinstance(rows, Results):
        rows = rows.records() + rows.arms + rows.repeats
    return [
        r
        for r in rows
        if (r.get("start") or default_start(r["solver"])) == default_start(r["solver"])
        and r["solver"] not in NOT_RANKED
    ]


def verdicts(results_or_rows: Results | Iterable[dict]) -> list[Verdict]:
    """Every group's :class:`Verdict` per preset, in family then preset order: from a
    :class:`~benchmarks.results.Results` or bench.csv rows (a robot report's own)."""
    by_group = groups(_rows(results_or_rows))
    order = {f: i for i, f in enumerate(FAMILIES)}
    presets = list(PRESETS)

    def place(key: tuple[str, str]) -> tuple:
        family = key[0].split(" / ")[0]
        return (order.get(family, len(order)), key[0], presets.index(key[1]))

    return [_verdict(g, p, by_group[(g, p)]) for g, p in sorted(by_group, key=place)]


def _us(value: float | None) -> str:
    return "—" if value is None else f"{value:.3g}"


def _name(solver: str | None, verdict: Verdict) -> str:
    """A solver's cell, marked when one of its runs in the group is noisy."""
    if solver is None:
        return "—"
    return f"`{solver}`" + (" (noisy)" if solver in verdict.noisy else "")


def _cells(v: Verdict) -> list[str]:
    ratio = "—" if v.ratio is None else "{:.3g} [{:.3g}, {:.3g}]".format(*v.ratio)
    passing = (
        f"{v.passing['success']} / {v.passing['accurate']} / {v.passing['both']} of {v.solvers}"
    )
    return [
        v.group,
        v.preset,
        f"{v.scenarios} × {v.repeats}",
        passing,
        _name(v.winner, v) if v.winner else "none passes every run",
        _us(v.sgm_us) if v.winner else "—",
        " / ".join(map(_us, v.interface)),
        " / ".join(map(_us, v.own)),
        _name(v.runner_up, v),
        ratio,
        "—" if v.ratio is None else ("**tied**" if v.tied else "no"),
        ", ".join(f"`{s}`" for s in v.noisy) or "—",
    ]


def verdict_table(table: list[Verdict]) -> list[str]:
    """The verdict table's lines (markdown), one row per group and preset."""
    header = [
        "family / robot",
        "preset",
        "scenarios × repeats",
        "pass ε-KKT / δ / both",
        "winner",
        "sgm (µs)",
        "interface median / p99 / worst (µs)",
        "own clock median / p99 / worst (µs)",
        "runner-up",
        "runner-up / winner [95 %]",
        "tied",
        "noisy",
    ]
    return md_table(header, [_cells(v) for v in table], align="llrrlrrrlrll")


def _summary(table: list[Verdict]) -> list[str]:
    """One line per group: its winner at each preset."""
    by_group: dict[str, list[str]] = defaultdict(list)
    for v in table:
        who = f"`{v.winner}`" if v.winner else "none"
        if v.tied:
            who += f" (tied with `{v.runner_up}`)"
        by_group[v.group].append(f"{v.preset} {who}")
    return [f"- **{g}**: " + "; ".join(parts) for g, parts in by_group.items()]


def verdict_section(results_or_rows: Results | Iterable[dict]) -> list[str]:
    """bench.md's opening section (its lines): the verdict table, its caption and one line per
    group; [] when there are no rows. The same from a robot report's own rows."""
    table = verdicts(results_or_rows)
    if not table:
        return []
    deltas = ", ".join(f"1e{math.log10(d):.0f} at `{p}`" for p, d in DISTANCE.items())
    skipped = "; ".join(f"`{s}`: {why}" for s, why in NOT_RANKED.items())
    return [
        "## Verdict",
        "",
        "Per family (per robot where a family has several) and preset, the fastest solver that "
        "passes **every** run of the group on **both** verdicts, which is what this ranking "
        "uses: *success* (every step solved and validated as an ε-KKT point, qpbenchmark's "
        "verdict; bench.csv `success`) and *accurate* (every step within δ of the exact "
        "optimum, max ‖x − x*‖∞ / max(1, ‖x*‖∞) ≤ δ; `max_dev_rel`, `accurate`; δ = "
        f"{deltas}). *pass*: how many of the group's candidate solvers pass every run on "
        "ε-KKT, on δ, and on both; *scenarios × repeats*: the group's scenarios and the most "
        "runs of one. Fastest: the lowest shifted geometric mean (shift "
        f"{SHIFT_US:g} µs) over the group's scenarios of each scenario's median interface step "
        "time (`step_time_median_us`, the mean of its repeats). The winner's median and p99 "
        "are medians over its runs, its worst step the largest of any run, on the interface "
        "clock and on its own clock (the backend's, `backend_time_*`; — where it keeps none). "
        "The ratio runner-up / winner of those means has a 95 % percentile-bootstrap interval "
        f"({BOOTSTRAP_RESAMPLES} resamples, seed {BOOTSTRAP_SEED}) over the scenarios and, "
        "within each, the repeats: after the matrix, the two fastest that pass in each group "
        "at `high` run all its runs again (`--repeats`), the candidates one after another in "
        "each repeat (A, B, A, B), so that a drift of the machine falls on both; with one run "
        "a scenario the interval reflects the spread over scenarios only. **Tied**: the "
        "interval contains 1. A solver is marked *noisy* when a "
        "run of it in the group has repeats whose median step times spread more than "
        f"{NOISE_SPREAD:.0%} ((max − min) / min, `repeat_spread`); it is ranked, not hidden. "
        f"Only runs at each solver's default start count. Not candidates: {skipped}.",
        "",
        *verdict_table(table),
        "",
        *_summary(table),
        "",
    ]
