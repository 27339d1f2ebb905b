"""What one invocation of the benchmark runs: the :class:`Matrix` of (solver, preset, scenario,
start) runs, with each run's limits and key, and how the default matrix is trimmed to stay within
10 minutes: a route at one preset on Situations 1-3 (:func:`routes`), a slow backend's labelled
slice (:func:`slices`), the trims and their reasons (:data:`TRIMS`).

:mod:`benchmarks.runner` runs it, a worker process per solver.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cache
from typing import NamedTuple

from benchmarks.bench_entries import ClockScope, default_start, entry
from benchmarks.policy import Treatment, reason
from benchmarks.run_keys import RunKey
from benchmarks.scenarios import Scenario, paper_scenarios
from benchmarks.starts import arm_jobs
from benchmarks.store import Store
from statadj.model.paper import H
from statadj.solvers.backends import BACKENDS
from statadj.solvers.backends.shared import jax_float64

__all__ = [
    "JAX_ROUTE_SLICE_STEPS",
    "REPLAY_PRESET",
    "REPLAY_REPEATS",
    "ROUTE_PRESET",
    "ROUTE_SCENARIOS",
    "SETUP_TIMEOUT",
    "SLICE_PRESET",
    "SLICE_SCENARIOS",
    "SLICE_STEPS",
    "TRIMS",
    "Job",
    "Matrix",
    "Trim",
    "routes",
    "slices",
]

Job = tuple[str, Scenario, str]  # (preset, scenario, start) of one solver

#: The one preset at which the default matrix runs a route of :attr:`Matrix.routes` (the
#: qpsolvers route of a backend that also has a native adapter): the preset of the bars, the
#: replays and the clock tables.
ROUTE_PRESET = "high"
#: The scenarios a route of :attr:`Matrix.routes` runs: Situations 1–3 of Table III, of the
#: paper family, where the bars, the replays and the clock tables are (elsewhere a route answers
#: as its native does). A route costs 1–5 ms a step, and the paper family's other runs are most
#: of its steps (the no-ramp run alone is 3,000).
ROUTE_SCENARIOS = ("situation-1", "situation-2", "situation-3")
#: Default repeats of the replay of each paper scenario's QP sequence (min per QP is kept).
REPLAY_REPEATS = 1
#: The preset whose runs are replayed: the one bench.md's bars and clock tables are at (replaying
#: every preset would add about 2 minutes to `make bench` for tables nobody reads).
REPLAY_PRESET = "high"
#: The preset of a slow backend's short slice (:attr:`Matrix.slices`): the bars' and the replays'.
SLICE_PRESET = "high"
#: The scenarios of a slice: two of the paper family's (the first two of the matrix's when it
#: has neither, as for ``--robot``).
SLICE_SCENARIOS = ("situation-1", "situation-2")
#: Steps of a slice: enough for a median and a worst step of a backend at 7–16 ms a step.
SLICE_STEPS = 40
#: Steps of a slice of a JAX backend's qpsolvers route: JAX traces its solve again every call,
#: 1.3–1.5 s a step, so 40 steps of two scenarios would be two of ``make bench``'s ten minutes;
#: 5 steps say as much of a time that does not vary.
JAX_ROUTE_SLICE_STEPS = 5


class Trim(NamedTuple):
    """One way the default matrix runs less than everything, and why (bench.md's inputs)."""

    what: str
    why: str


#: The default matrix's trims, each where it costs least information, so that ``make bench``
#: stays within 10 minutes (issue 29); bench.md prints them, after the trims of its own run's
#: families (their steps, the random pairs).
TRIMS = (
    Trim(
        "the mid preset is not run (--all-presets runs it)",
        "default's acceptance already asks its ε = 1e-6",
    ),
    Trim(
        "only the three fastest solvers of each clock per group and preset run again (3 runs in"
        " all, interleaved: benchmarks.confirm); every other solver runs once",
        "a verdict line needs 3 runs of each of its two candidates per scenario; the third is"
        " there in case the repeats put it second",
    ),
    Trim(
        f"a qpsolvers route of a backend with a native adapter runs at {ROUTE_PRESET} on"
        " Situations 1-3 only",
        "it answers as its native does; what it adds (qpsolvers' Problem build) does not depend"
        " on the preset, at 1-5 ms a step",
    ),
    Trim(
        f"a slow backend (7 ms to 1.5 s a step) runs a labelled slice: the first {SLICE_STEPS}"
        f" steps ({JAX_ROUTE_SLICE_STEPS} for a JAX backend's qpsolvers route) of two paper"
        f" scenarios at {SLICE_PRESET}, its default start, no replay",
        "every backend gets a number; its whole matrix would take longer than all the others'",
    ),
    Trim(
        f"the replay and the binding floors run at {REPLAY_PRESET} on the paper scenarios only"
        " (a --robot run: on its own), the floor and the adapter in turn twice each",
        "the clock tables and the adapter overheads are read at that preset",
    ),
    Trim(
        "the start arms (cold, warm, hot beyond a solver's default) run at high on two scenarios"
        " a family (benchmarks.starts)",
        "they compare starts of one solver, not solvers",
    ),
)

#: Default seconds for a worker's start-up and for each warm-up (imports, JIT compiling, the run).
SETUP_TIMEOUT = 120.0


@cache
def _paper_names() -> frozenset[str]:
    """The paper family's scenario names (built once: :meth:`Matrix.replays` asks every job)."""
    return frozenset(s.name for s in paper_scenarios())


@dataclass(frozen=True)
class Matrix:
    """What one invocation runs: every (solver, preset, scenario), and how each run goes.

    ``max_steps`` caps each run's steps, ``timeout`` bounds each run alone (s),
    ``setup_timeout`` a worker's start-up and each warm-up (s), ``plugins`` are imported in every
    worker first, and each successful run at :data:`REPLAY_PRESET` that :meth:`replays` is replayed
    ``replay_repeats`` times (0: no replay). Every run is at each solver's default start; with
    ``arms``, the other starts it can run are added on the trimmed matrix of
    :func:`benchmarks.starts.arm_jobs`. ``jobs``, when given, are the only runs (a cluster group).
    The solvers of ``routes`` run at :data:`ROUTE_PRESET` on :data:`ROUTE_SCENARIOS` only
    (:meth:`presets_of`, :meth:`scenarios_of`); those of ``slices`` (:func:`slices`) a short
    labelled slice: the first :meth:`steps_of` steps of two scenarios at :data:`SLICE_PRESET`.
    ``deadline`` (s) is the period deadline misses are counted against. ``repeat``
    numbers this matrix's runs among the runs of their keys (0: the first; a confirmation pass
    of :mod:`benchmarks.confirm` runs its jobs again at 1, 2, …); ``pin``, if given, is the CPU
    each worker is pinned to (``os.sched_setaffinity``), so that timings do not hop cores.
    """

    solvers: tuple[str, ...]
    presets: tuple[str, ...]
    scenarios: tuple[Scenario, ...]
    max_steps: int | None = None
    timeout: float = 300.0
    plugins: tuple[str, ...] = ()
    replay_repeats: int = REPLAY_REPEATS
    setup_timeout: float = SETUP_TIMEOUT
    arms: bool = True
    jobs: tuple[Job, ...] | None = None
    routes: frozenset[str] = frozenset()
    repeat: int = 0
    pin: int | None = None
    slices: frozenset[str] = frozenset()
    deadline: float = H

    def replays(self, scenario: Scenario) -> bool:
        """Whether a run of ``scenario`` at :data:`REPLAY_PRESET` is replayed (and its binding
        floors timed): a paper scenario's, or any run of a matrix with none (a ``--robot``
        run)."""
        names = _paper_names()
        return scenario.name in names or names.isdisjoint(s.name for s in self.scenarios)

    def limit(self, phase: str, repeats: int | None = None) -> float:
        """Seconds the worker may spend in ``phase``: "" (a run), "replaying" (what follows a
        run, ``repeats`` replays), "starting" or "warming up"."""
        if phase in ("starting", "warming up"):
            return self.setup_timeout
        if phase == "replaying":
            return self.timeout * (1 + (self.replay_repeats if repeats is None else repeats))
        return self.timeout

    def retries(self, limit: float, phase: str) -> bool:
        """True when a run that timed out after ``limit`` s in ``phase`` (in another invocation)
        should run again: this matrix allows that phase more time."""
        return self.limit(phase) > limit

    def key(self, solver: str, preset: str, scenario: Scenario, start: str | None = None) -> RunKey:
        """The bench.csv key of one run (``start`` None: the solver's default)."""
        n_steps = scenario.n_steps(H, self.steps_of(solver))
        start = start or default_start(solver)
        return RunKey(solver, preset, scenario.name, n_steps, start, self.repeat)

    def steps_of(self, solver: str) -> int | None:
        """The step cap of ``solver``'s runs: ``max_steps``, or a slice's (:data:`SLICE_STEPS`,
        :data:`JAX_ROUTE_SLICE_STEPS` for a JAX backend's qpsolvers route) within it."""
        if solver not in self.slices:
            return self.max_steps
        row = BACKENDS.get(solver)
        jax_route = row is not None and row.identity.prepare is jax_float64
        steps = JAX_ROUTE_SLICE_STEPS if jax_route else SLICE_STEPS
        return steps if self.max_steps is None else min(steps, self.max_steps)

    def slice_label(self, solver: str) -> str:
        """The ``slice`` cell of ``solver``'s rows: "" or e.g. ``first 40 steps``."""
        return f"first {self.steps_of(solver)} steps" if solver in self.slices else ""

    def runs(self, solver: str) -> list[Job]:
        """Every run of ``solver``: each (preset, scenario) at its default start, then its arms."""
        if self.jobs is not None:
            return list(self.jobs)
        start = default_start(solver)
        scenarios = self.scenarios_of(solver)
        if entry(solver).engine:  # the compiled engine poses the joint-space QP only
            scenarios = tuple(c for c in scenarios if c.engine)
        main = [(p, c, start) for p in self.presets_of(solver) for c in scenarios]
        arms = self.arms and solver not in self.slices  # a slice is at its default start alone
        arms = arm_jobs(solver, self.presets, scenarios) if arms else []
        return main + arms

    def presets_of(self, solver: str) -> tuple[str, ...]:
        """The presets ``solver`` runs at: all of them, :data:`ROUTE_PRESET` for a route, or
        for a slice :data:`SLICE_PRESET` (the first preset, when the matrix has not that one)."""
        if solver in self.slices:
            return (SLICE_PRESET,) if SLICE_PRESET in self.presets else self.presets[:1]
        if solver in self.routes:
            return tuple(p for p in self.presets if p == ROUTE_PRESET)
        return self.presets

    def scenarios_of(self, solver: str) -> tuple[Scenario, ...]:
        """The scenarios ``solver`` runs: all of them, for a route :data:`ROUTE_SCENARIOS`
        (all, when the matrix has none of those), for a slice :data:`SLICE_SCENARIOS` (the
        first two, when it has none of those)."""
        if solver in self.slices:
            chosen = tuple(c for c in self.scenarios if c.name in SLICE_SCENARIOS)
            return chosen or self.scenarios[:2]
        if solver in self.routes:
            chosen = tuple(c for c in self.scenarios if c.name in ROUTE_SCENARIOS)
            return chosen or self.scenarios
        return self.scenarios

    def main_keys(self) -> list[RunKey]:
        """The keys of the runs at each solver's default start (bench.md's tables but one)."""
        return [k for k in self.keys() if k.start == default_start(k.solver)]

    def keys(self) -> list[RunKey]:
        """Every run's key, solver by solver, preset by preset, the arms after."""
        return [self.key(s, p, c, a) for s in self.solvers for p, c, a in self.runs(s)]

    def todo(self, store: Store, solver: str, presets: Sequence[str] | None = None) -> list[Job]:
        """``solver``'s (preset, scenario, start) runs that ``store`` does not hold yet."""
        return [
            (p, c, a)
            for p, c, a in self.runs(solver)
            if (presets is None or p in presets) and not store.finished(self.key(solver, p, c, a))
        ]

    def group(self, solver: str, preset: str, jobs: Sequence[Job]) -> Matrix:
        """The matrix of one (solver, preset) group's ``jobs``, run as this one runs."""
        scenarios = tuple(dict.fromkeys(c for _, c, _ in jobs))
        return replace(
            self, solvers=(solver,), presets=(preset,), scenarios=scenarios, jobs=tuple(jobs)
        )

    def describe(self) -> dict:
        """What the run covers, as JSON: a run takes over an interrupted one with the same."""
        return {
            "solvers": list(self.solvers),
            "presets": list(self.presets),
            "scenarios": [c.name for c in self.scenarios],
            "max_steps": self.max_steps,
            "replay_repeats": self.replay_repeats,
            "arms": self.arms,
            "routes": sorted(self.routes),
            "slices": sorted(self.slices),
            "deadline": self.deadline,
            "repeat": self.repeat,
        }


def routes(solvers: list[str]) -> frozenset[str]:
    """The solvers the default matrix runs at :data:`ROUTE_PRESET` on
    :data:`ROUTE_SCENARIOS` only: the qpsolvers route of a backend with a
    native adapter, and one :data:`benchmarks.policy.POLICY` runs at one preset. A route
    answers as its native does (the same backend at the same options), and what it adds,
    qpsolvers' Problem build and Python layer, does not depend on the preset, while it is most
    of ``make bench``'s time (about 1 ms a step for clarabel or gurobi, whose Problem is rebuilt
    every call). And :data:`~benchmarks.bench_entries.E47_ENGINE`: its step time is its whole
    run's over its steps, no per-call time, so it is no verdict candidate; its row is the
    engine's bar, at that preset on that family."""
    return frozenset(
        s
        for s in solvers
        if entry(s).scope is ClockScope.RUN
        or (
            s in BACKENDS
            and BACKENDS[s].identity.qpsolvers
            and (BACKENDS[s].identity.native or reason(s, Treatment.ONE_PRESET))
        )
    )


def slices(solvers: list[str]) -> frozenset[str]:
    """The solvers of ``solvers`` the default matrix runs as a short labelled slice: those whose
    policy runs as a slice (:data:`benchmarks.policy.POLICY`: too slow for the whole matrix,
    e.g. qpax through qpsolvers, QTQP), so that every backend has a number."""
    return frozenset(s for s in solvers if reason(s, Treatment.SLICE))
