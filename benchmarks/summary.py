"""Summaries of bench.csv rows: per-preset rankings, the shifted geometric mean, the E47 bars."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from benchmarks.measure import H
from benchmarks.scenarios import ACCURACY_SCENARIO

__all__ = ["SHIFT_US", "Ranking", "rank", "kind", "sgm", "e47_bars"]

#: Shift of the shifted geometric mean, in µs of per-step time (qpbenchmark's convention of a
#: shift that keeps near-zero times from dominating).
SHIFT_US = 10.0
#: A failed run counts at the deadline h = 10 ms, as qpbenchmark counts failures at its time limit.
FAIL_US = H * 1e6


def kind(solver: str) -> str:
    """'native' for persistent adapters, 'core' for e47/exact, else 'qpsolvers'."""
    if solver.endswith(".native"):
        return "native"
    return "core" if solver in ("e47", "exact") else "qpsolvers"


def _ok(row: dict) -> bool:
    return str(row["success"]) == "True"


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


def rank(rows: list[dict], preset: str) -> list[Ranking]:
    """Solvers at ``preset``, best first: by success rate, then by shifted geometric mean."""
    by_solver: dict[str, list[dict]] = {}
    for row in rows:
        if row["preset"] == preset:
            by_solver.setdefault(row["solver"], []).append(row)
    out = []
    for solver, rs in by_solver.items():
        ok = [r for r in rs if _ok(r)]
        times = [float(r["step_time_median_us"]) if _ok(r) else FAIL_US for r in rs]

        def col(name: str, rows_=ok) -> list[float]:
            return [float(r[name]) for r in rows_]

        out.append(
            Ranking(
                solver,
                len(rs),
                len(ok),
                sgm(times),
                float(np.median(col("step_time_median_us"))) if ok else math.nan,
                float(np.median(col("step_time_p99_us"))) if ok else math.nan,
                max(col("max_dev_exact"), default=math.nan),
                next(
                    (float(r["final_error"]) for r in ok if r["scenario"] == ACCURACY_SCENARIO),
                    math.nan,
                ),
                int(sum(col("deadline_misses"))),
            )
        )
    if out:
        best = min(r.sgm_us for r in out)
        for r in out:
            r.ratio = r.sgm_us / best
    return sorted(out, key=lambda r: (-r.success_rate, r.sgm_us))


@dataclass
class Bar:
    """E47 against the fastest solver of one kind at one preset, on the scenarios both solved."""

    rival: str
    step_ratio: float  # E47's median per-step time / the rival's
    run_ratio: float  # E47's total simulate() time / the rival's
    scenarios: int


def e47_bars(rows: list[dict], preset: str = "high") -> dict[str, Bar | None]:
    """The bench.md bars: E47 vs the fastest qpsolvers backend and the fastest native adapter."""
    at = [r for r in rows if r["preset"] == preset and _ok(r)]
    runs: dict[str, dict[str, dict]] = {}
    for r in at:
        runs.setdefault(r["solver"], {})[r["scenario"]] = r
    e47 = runs.get("e47", {})
    # "Fastest" as the ranking has it: the lowest shifted geometric mean, failures counted at h,
    # so that a backend that solved only a few easy scenarios is not picked.
    sgm_of = {r.solver: r.sgm_us for r in rank(rows, preset)}
    out: dict[str, Bar | None] = {}
    for family in ("qpsolvers", "native"):
        rivals = {s: v for s, v in runs.items() if kind(s) == family}
        if not e47 or not rivals:
            out[family] = None
            continue
        rival = min(rivals, key=sgm_of.__getitem__)
        common = sorted(set(e47) & set(rivals[rival]))
        if not common:
            out[family] = None
            continue

        out[family] = Bar(
            rival,
            _median(e47, common, "step_time_median_us")
            / _median(rivals[rival], common, "step_time_median_us"),
            _total(e47, common) / _total(rivals[rival], common),
            len(common),
        )
    return out


def _median(runs: dict[str, dict], scenarios: list[str], col: str) -> float:
    return float(np.median([float(runs[c][col]) for c in scenarios]))


def _total(runs: dict[str, dict], scenarios: list[str]) -> float:
    return sum(float(runs[c]["run_time_s"]) for c in scenarios)
