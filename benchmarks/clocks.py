"""The benchmark's clocks, named once (issue 29): the outside clock and the solver's own report.

The **outside clock** is the harness's ``perf_counter`` immediately before a step's QP is handed
to ``Solver.solve`` and immediately after it returns, the same boundary for every solver (E47,
every native, every qpsolvers route, every plugin); the copy handed over and the checks of the
answer are outside it, for all alike. It alone ranks, fills the ``step_time_*`` columns and counts
deadline misses. The **own clock** is what the solver reports of itself: the backend's clock
(``QPResult.backend_time``), and for E47 its ``solve_time``, which times its compiled kernel call
alone (``e47_kernel``, the kernel every ``E47Solver.solve`` runs). It fills the
``backend_time_*`` columns and never ranks. Every time a solver reports is held against the
outside time of the same call, and a report that cannot be true is flagged (:func:`own_flag`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from benchmarks.bench_entries import entry
from statadj import QPResult, Solver

__all__ = [
    "FAR_BELOW",
    "HIST_EDGES_US",
    "OutsideClock",
    "StepClocks",
    "outside_columns",
    "own_columns",
    "own_flag",
    "own_times",
    "step_histogram",
]

#: Edges (µs) of the bins of ``step_time_hist``: 4 a decade from 0.1 µs to 100 ms, so that the
#: report can draw a family's histogram of per-step times from bench.csv alone; a time outside
#: them is counted in the first or last bin.
HIST_EDGES_US = np.logspace(-1, 5, 25)

#: A report below this share of the outside time of its call is flagged ``far below outside
#: clock`` when most steps are: no adapter spends 99.9 % of a call outside what its backend
#: times (a qpsolvers route rebuilding its Problem every call spends about 99 %), while a solver
#: that sleeps 2 ms and reports 1 ns is 5e-7 of it.
FAR_BELOW = 1e-3


class OutsideClock(Solver):
    """Hands every QP to ``inner``, timing the call from outside, and keeps each answer.

    ``outside[k]`` is ``perf_counter`` after ``inner.solve`` returned minus before it was called,
    s; ``results[k]`` the answer. Nothing but the call is between the two clock reads.
    """

    def __init__(self, inner: Solver) -> None:
        self.inner = inner
        self.name, self.warm_starts, self.preset = inner.name, inner.warm_starts, inner.preset
        self.results: list[QPResult] = []
        self.outside: list[float] = []

    def reset(self) -> None:
        self.inner.reset()
        self.results.clear()
        self.outside.clear()

    def solve(self, qp):
        t0 = time.perf_counter()
        result = self.inner.solve(qp)
        t1 = time.perf_counter()
        self.outside.append(t1 - t0)
        self.results.append(result)
        return result


@dataclass(frozen=True)
class StepClocks:
    """One run's clocks per step.

    Attributes
    ----------
    outside : ndarray, shape (N,)
        The outside clock of each step's ``Solver.solve`` call, s.
    own : ndarray, shape (N,)
        The solver's own clock of each step, s (NaN where it keeps none).
    reported : ndarray, shape (N, 2)
        Every time the solver reported of each call (``solve_time``, ``backend_time``), s, NaN
        where it reports none: what :func:`own_flag` holds against ``outside``.
    """

    outside: np.ndarray
    own: np.ndarray
    reported: np.ndarray


def own_times(results: list[QPResult], solver: str, outside: list[float]) -> StepClocks:
    """The :class:`StepClocks` of the answers ``results`` of registry solver ``solver``.

    The own clock is ``backend_time``; for E47 (:attr:`~benchmarks.bench_entries.BenchEntry.own`) it
    is ``solve_time``, which is the time of E47's compiled kernel call alone
    (:class:`statadj.solvers.e47.E47Solver`), unless it reports a ``backend_time`` of its own.
    """
    reported = np.array([(r.solve_time, r.backend_time) for r in results], float).reshape(-1, 2)
    own = reported[:, 1].copy()
    if entry(solver).own and np.isnan(own).all():
        own = reported[:, 0].copy()
    return StepClocks(np.asarray(outside, float), own, reported)


def own_flag(clocks: StepClocks) -> str:
    """``own_clock_flag``: "" or what is wrong with the solver's reports, with the steps counted.

    ``negative`` (a report below 0 s), ``not finite`` (infinite, or a NaN ``solve_time``; a NaN
    ``backend_time`` says "no such clock"), ``above outside clock`` (a report above the outside
    time of the same call: it is timed inside that call, so it cannot be), ``far below outside
    clock`` (on most steps the largest report is under :data:`FAR_BELOW` of the outside time).
    Several are joined by "; ", e.g. ``above outside clock (12 steps)``.
    """
    rep, out = clocks.reported, clocks.outside[:, None]
    if not rep.size:
        return ""
    missing = np.isnan(rep)
    missing[:, 0] = False  # every solver reports a solve_time
    given = ~missing
    with np.errstate(invalid="ignore"):
        counts = {
            "negative": (given & (rep < 0)).any(axis=1),
            "not finite": (given & ~np.isfinite(rep)).any(axis=1),
            "above outside clock": (given & np.isfinite(rep) & (rep > out)).any(axis=1),
        }
        largest = np.max(np.where(given & np.isfinite(rep), rep, -np.inf), axis=1)
        below = np.isfinite(largest) & (largest < FAR_BELOW * clocks.outside)
    if below.sum() * 2 > len(below):
        counts["far below outside clock"] = below
    return "; ".join(
        f"{kind} ({int(c.sum())} step{'s' if c.sum() != 1 else ''})"
        for kind, c in counts.items()
        if c.any()
    )


def _us(values: np.ndarray, q: float) -> float | None:
    """The q-th percentile of ``values`` (s) in µs; None (blank) when every value is NaN."""
    finite = values[np.isfinite(values)]
    return float(np.percentile(finite, q) * 1e6) if finite.size else None


def step_histogram(step_times: np.ndarray) -> str:
    """Per-step times (s) counted in the bins of :data:`HIST_EDGES_US`, as space-separated counts
    (the ``step_time_hist`` cell)."""
    us = np.clip(step_times * 1e6, HIST_EDGES_US[0], HIST_EDGES_US[-1])
    counts, _ = np.histogram(us, HIST_EDGES_US)
    return " ".join(str(int(c)) for c in counts)


def outside_columns(step: np.ndarray, deadline: float) -> dict:
    """The ``step_time_*`` columns and ``deadline_misses`` of per-step times ``step`` (s):
    the outside clock's (``e47.engine``: its whole-run wall time over its steps)."""
    return {
        "step_time_median_us": float(np.median(step) * 1e6),
        "step_time_p99_us": float(np.percentile(step, 99) * 1e6),
        "step_time_p999_us": float(np.percentile(step, 99.9) * 1e6),
        "step_time_max_us": float(step.max() * 1e6),
        "step_time_hist": step_histogram(step),
        "solve_time_total_s": float(step.sum()),
        "deadline_misses": int((step > deadline).sum()),
        "deadline_us": deadline * 1e6,
    }


def own_columns(own: np.ndarray) -> dict:
    """The ``backend_time_*`` columns of the own clock per step ``own`` (s; blank when NaN)."""
    finite = np.isfinite(own)
    return {
        "backend_time_median_us": _us(own, 50),
        "backend_time_p99_us": _us(own, 99),
        "backend_time_max_us": float(own[finite].max() * 1e6) if finite.any() else None,
        "backend_time_total_s": float(own.sum()) if own.size and finite.all() else None,
    }
