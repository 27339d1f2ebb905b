"""Summaries of bench.csv rows: per-preset rankings, the shifted geometric mean, the E47 bars."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from benchmarks.bench_entries import E47, entry
from benchmarks.results import Results
from benchmarks.scenarios import ACCURACY_SCENARIO, FAMILIES
from statadj.model.paper import H

__all__ = [
    "SHIFT_US",
    "CLOCKS",
    "Ranking",
    "rank",
    "rank_by_clock",
    "kind",
    "families_in",
    "sgm",
    "e47_bars",
    "e47_ratios",
    "clock_values",
    "time_shares",
    "replayed_scenarios",
    "CorrectRate",
    "correct_rates",
]

#: Shift of the shifted geometric mean, in µs of per-step time (qpbenchmark's convention of a
#: shift that keeps near-zero times from dominating).
SHIFT_US = 10.0
#: A failed run counts at the deadline h = 10 ms, as qpbenchmark counts failures at its time limit.
FAIL_US = H * 1e6


def kind(solver: str) -> str:
    """'native' for persistent adapters, 'core' for E47's rows and exact, else 'qpsolvers'
    (:attr:`~benchmarks.bench_entries.BenchEntry.kind`)."""
    return entry(solver, maybe_plugin=True).kind


def families_in(results: Results) -> list[str]:
    """The families ``results`` has runs of: those of FAMILIES in its order, then any other (a
    robot's own run) by name."""
    present = set(results.families())
    return [f for f in FAMILIES if f in present] + sorted(present - set(FAMILIES))


def sgm(values_us: list[float], shift: float = SHIFT_US) -> float:
    """Shifted geometric mean exp(mean log(v + shift)) − shift."""
    return math.exp(float(np.mean(np.log(np.asarray(values_us) + shift)))) - shift


@dataclass
class Ranking:
    """One solver's summary at one preset."""

    solver: str
    runs: int
    successes: int
    sgm_us: float
    median_us: float
    p99_us: float
    max_dev: float
    final_error_sit2: float  # max_i |θi(T) − θdi| of Situation 2, the paper's Table III run
    deadline_misses: int
    ratio: float = math.nan

    @property
    def success_rate(self) -> float:
        return self.successes / self.runs


def rank(results: Results, preset: str) -> list[Ranking]:
    """Solvers at ``preset``, best first: by success rate, then by shifted geometric mean."""
    out = []
    for solver, runs in results.at(preset).by_solver():
        ok = runs.solved()
        times = [
            t if s else FAIL_US
            for t, s in zip(runs.values("step_time_median_us"), runs.values("success"), strict=True)
        ]
        out.append(
            Ranking(
                solver,
                len(runs),
                len(ok),
                sgm(times),
                float(np.median(ok.values("step_time_median_us"))) if len(ok) else math.nan,
                float(np.median(ok.values("step_time_p99_us"))) if len(ok) else math.nan,
                max(ok.values("max_dev_exact"), default=math.nan),
                next(iter(ok.on([ACCURACY_SCENARIO]).values("final_error")), math.nan),
                int(sum(ok.values("deadline_misses"))),
            )
        )
    if out:
        best = min(r.sgm_us for r in out)
        for r in out:
            r.ratio = r.sgm_us / best
    return sorted(out, key=lambda r: (-r.success_rate, r.sgm_us))


@dataclass
class Bar:
    """One E47 row against the fastest solver of one kind at one preset, on the scenarios both
    solved."""

    rival: str
    step_ratio: float  # E47's median per-step time / the rival's
    run_ratio: float  # E47's total simulate() time / the rival's
    scenarios: int


def e47_bars(
    results: Results, preset: str = "high", e47: str = E47, order: list[str] | None = None
) -> dict[str, Bar | None]:
    """The bench.md bars: the E47 row ``e47`` (one of :data:`~benchmarks.bench_entries.E47_ROWS`) vs
    the fastest qpsolvers backend and the fastest native adapter.

    ``order``: the solvers fastest first as the verdict ranks them (its candidates only), the
    rival of a kind its first there; None: the lowest shifted geometric mean, failures at h."""
    runs = results.at(preset).solved().by_scenario()
    mine = runs.get(e47, {})
    # "Fastest" as the ranking has it, so that a backend that solved only a few easy scenarios
    # is not picked.
    if order is None:
        order = [r.solver for r in rank(results, preset)]
    place = {s: i for i, s in enumerate(order)}
    out: dict[str, Bar | None] = {}
    for family in ("qpsolvers", "native"):
        rivals = {s: v for s, v in runs.items() if kind(s) == family and s in place}
        if not mine or not rivals:
            out[family] = None
            continue
        rival = min(rivals, key=place.__getitem__)
        common = sorted(set(mine) & set(rivals[rival]))
        if not common:
            out[family] = None
            continue

        out[family] = Bar(
            rival,
            _median(mine, common, "step_time_median_us")
            / _median(rivals[rival], common, "step_time_median_us"),
            _total(mine, common) / _total(rivals[rival], common),
            len(common),
        )
    return out


def _median(runs: dict[str, dict], scenarios: list[str], col: str) -> float:
    return float(np.median([runs[c][col] for c in scenarios]))


def _total(runs: dict[str, dict], scenarios: list[str]) -> float:
    return sum(runs[c]["run_time_s"] for c in scenarios)


#: The clocks bench.md reads: bench.csv column of each run's per-QP time → what it measures.
CLOCKS = {
    "step_time_median_us": "the outside clock, closed loop (median step)",
    "backend_time_median_us": "the solver's own clock, closed loop (median step; E47: its "
    "kernel per QP)",
    "replay_wall_median_us": "the outside clock, replay (median of per-QP minima)",
    "replay_backend_median_us": "the solver's own clock, replay (median of per-QP minima)",
}


def clock_values(results: Results, clock: str):
    """Each run's per-QP time on ``clock`` (a key of :data:`CLOCKS`), µs, NaN where it has none
    (a Series in row order). Every solver's own clock is its ``backend_time_*`` columns, E47's
    included (its kernel timed per QP, the kernel its calls run)."""
    df = results.df
    if clock not in df:
        return df["step_time_median_us"].astype(float) * math.nan
    return df[clock].astype(float)


def rank_by_clock(results: Results, preset: str, clock: str) -> list[Ranking]:
    """:func:`rank` on ``clock``, over the solvers that have that clock (failures at h); on a
    replay clock, over the replayed scenarios only (:func:`replayed_scenarios`): a run of a
    scenario no solver replayed has no replay to fail."""
    at = results.at(preset)
    if clock.startswith("replay_"):
        at = at.on(replayed_scenarios(at))
    value = clock_values(at, clock)
    ok = at.df["success"].astype(bool)
    keep = ~ok | value.notna()  # a solved run without such a clock (no own clock, no replay)
    df = at.df.assign(step_time_median_us=value.where(ok, FAIL_US))[keep]
    has_clock = set(df["solver"][df["success"].astype(bool)])
    return rank(Results(df[df["solver"].isin(has_clock)]), preset)


def replayed_scenarios(results: Results) -> set[str]:
    """The scenarios some run of ``results`` was replayed on (``replay_repeats`` > 0, or a replay
    time)."""
    df = results.df
    replayed = (df["replay_repeats"].fillna(0) > 0) | df["replay_wall_median_us"].notna()
    return set(df["scenario"][replayed])


@dataclass
class TimeShare:
    """Where one solver's time goes at one preset: medians over its solved runs, µs."""

    solver: str
    clock: str
    wall_us: float  # the outside clock
    own_us: float  # its own report
    floor_us: float  # the binding floor: the backend's raw Python API in a bare loop
    overhead_us: float  # the adapter's cost over that floor
    build_us: float  # qpsolvers' build_time
    qps_solve_us: float  # qpsolvers' solve_time
    replay_wall_us: float
    replay_own_us: float
    loop_factor: float  # per replayed run, its closed loop's median over its replay's, median


def _median_of(values) -> float:
    values = [float(v) for v in values if isinstance(v, (int, float)) and v == v]
    return float(np.median(values)) if values else math.nan


def _column(runs: Results, column: str) -> list:
    return runs.values(column) if column in runs.df else []


def _loop_factors(runs: Results) -> list[float]:
    """Per replayed run: its closed loop's median call over its replay's (a hot loop over the
    same QPs), what the loop's own work between two calls adds to each."""
    closed, hot = runs.values("step_time_median_us"), runs.values("replay_wall_median_us")
    pairs = zip(closed, hot, strict=True)
    return [c / h for c, h in pairs if _positive(c) and _positive(h)]


def _positive(value) -> bool:
    return isinstance(value, (int, float)) and value > 0 and math.isfinite(value)


def time_shares(results: Results, preset: str) -> list[TimeShare]:
    """Each solver's :class:`TimeShare` at ``preset``, fastest outside clock first."""
    out = []
    for solver, runs in results.at(preset).solved().by_solver():
        out.append(
            TimeShare(
                solver,
                runs.values("clock")[0],
                _median_of(runs.values("step_time_median_us")),
                _median_of(_column(runs, "backend_time_median_us")),
                _median_of(_column(runs, "floor_median_us")),
                _median_of(_column(runs, "adapter_overhead_us")),
                _median_of(runs.values("qpsolvers_build_median_us")),
                _median_of(runs.values("qpsolvers_solve_median_us")),
                _median_of(runs.values("replay_wall_median_us")),
                _median_of(_column(runs, "replay_backend_median_us")),
                _median_of(_loop_factors(runs)),
            )
        )
    return sorted(out, key=lambda s: (s.wall_us != s.wall_us, s.wall_us))


@dataclass
class ClockRatio:
    """E47 against the fastest other solver on one clock, on the scenarios both solved."""

    clock: str
    rival: str
    e47_us: float
    rival_us: float
    scenarios: int

    @property
    def ratio(self) -> float:
        return self.e47_us / self.rival_us


def _rival(solver: str) -> bool:
    """Whether ``solver``'s row is a rival of E47's: a verdict candidate, not one of E47's."""
    bench = entry(solver, maybe_plugin=True)
    return bench.ranks and not bench.own


def e47_ratios(
    results: Results, preset: str = "high", orders: dict[str, list[str]] | None = None
) -> dict[str, ClockRatio | None]:
    """Per clock of :data:`CLOCKS`: E47 through ``Solver.solve`` (the ``e47`` row) / the fastest
    solver on it: the first of ``orders[clock]`` (a verdict's ranking on that clock) where given,
    else the lowest sgm, failures at h.

    The exact oracle is no rival: it is the reference every answer is measured against; nor is
    E47 in the compiled engine, whose step time is no per-call time.
    """
    solved = results.at(preset).solved()
    orders = orders or {}
    out: dict[str, ClockRatio | None] = {}
    for clock in CLOCKS:
        if clock in orders:
            ranked = orders[clock]
        else:
            ranked = [r.solver for r in rank_by_clock(results, preset, clock) if r.successes]
        rivals = [s for s in ranked if _rival(s)]
        runs: dict[str, dict[str, float]] = {}
        for solver, scenario, v in zip(
            solved.values("solver"),
            solved.values("scenario"),
            clock_values(solved, clock).tolist(),
            strict=True,
        ):
            if v == v:
                runs.setdefault(solver, {})[scenario] = v
        if E47 not in runs or not rivals:
            out[clock] = None
            continue
        rival = rivals[0]
        common = sorted(set(runs[E47]) & set(runs.get(rival, {})))
        if not common:
            out[clock] = None
            continue
        out[clock] = ClockRatio(
            clock,
            rival,
            float(np.median([runs[E47][c] for c in common])),
            float(np.median([runs[rival][c] for c in common])),
            len(common),
        )
    return out


@dataclass
class CorrectRate:
    """qpbenchmark's correct rate of one solver at one preset, over its problems (scenarios): a
    problem is answered correctly unless the solver claimed a solution that statadj's checks
    then rejected; a failure the solver admitted (a failed status, the iteration cap, a crash)
    counts as correct."""

    solver: str
    preset: str
    problems: int
    incorrect: int  # claimed solved, rejected
    admitted: int  # failures the solver reported itself

    @property
    def rate(self) -> float:
        return 1.0 - self.incorrect / self.problems


def correct_rates(results: Results) -> list[CorrectRate]:
    """:class:`CorrectRate` per (solver, preset) of ``results``, in the order they first
    appear; each scenario counts once (its last row where one repeats)."""
    df = results.df.drop_duplicates(["solver", "preset", "scenario"], keep="last")
    wrong = df["claimed_but_invalid"].fillna(False).astype(bool)
    admitted = ~df["success"].astype(bool) & ~wrong
    counts = (
        df.assign(wrong=wrong, admitted=admitted, problems=1)
        .groupby(["solver", "preset"], sort=False)[["problems", "wrong", "admitted"]]
        .sum()
    )
    return [
        CorrectRate(solver, preset, int(c.problems), int(c.wrong), int(c.admitted))
        for (solver, preset), c in counts.iterrows()
    ]
