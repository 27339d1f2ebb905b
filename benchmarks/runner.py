"""Drives the matrix: one worker process per solver, with a timeout, so a crash costs one row.

Runs go one at a time (the machine has 2 cores and timings must not compete). A worker that dies
is replaced and its current run recorded as a failure; the fresh worker takes the solver's
remaining runs. A worker that overruns a limit is killed, its run recorded as timed out and the
solver's remaining runs as skipped, so a hanging backend costs one timeout, not one per run.

The limits are measured around what they bound (issue 20): the worker says when it starts each
phase, and the clock restarts there. ``timeout`` bounds each run alone; what follows a run (its
checks, E47's kernel loop, the replay, the trace) gets ``timeout`` once per replay repeat and once
more; the worker's start-up (imports, plugins) and each warm-up (compiling, a short run) get
``setup_timeout``. A run that timed out is no finished result: a later invocation whose limit for
that phase is larger runs it again (:meth:`benchmarks.matrix.Matrix.retries`). A message that
arrives after its phase's deadline is that phase's timeout, however short the limit (issue 30).

A worker leads a process group of its own and dies with the driver (:func:`_tie_worker`): what it
starts (a plugin's forked child) is killed with it when its solver's runs end, however the
driver ends (Ctrl-C, SIGTERM, an exception; SIGKILL kills the worker).
"""

from __future__ import annotations

import importlib
import multiprocessing as mp
import os
import queue
import signal
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from benchmarks.bench_entries import default_start, entry
from benchmarks.bench_row import BenchRow
from benchmarks.matrix import REPLAY_PRESET, Job, Matrix
from benchmarks.measure import RunResult, run_one
from benchmarks.scenarios import ACCURACY_SCENARIO, Scenario
from benchmarks.store import TIMED_OUT, Store
from statadj.model.paper import H
from statadj.signals import tie_to_parent
from statadj.solvers.backends import BACKENDS
from statadj.solvers.backends.shared import jax_float64

__all__ = ["Died", "Done", "Phase", "TimedOut", "run_matrix"]

#: Steps of the discarded warm-up run before a (solver, robot, kind of W)'s timed runs.
WARMUP_STEPS = 20
#: Steps of the warm-up run before a slice's timed runs: the first call compiles what a JAX or
#: QTQP backend compiles; 20 steps at 1.5 s would cost more than the slice.
SLICE_WARMUP_STEPS = 1


@dataclass(frozen=True)
class Phase:
    """The worker's message that it starts a phase: the driver's clock restarts with ``limit``.

    ``name`` is "" for the run itself, ``"warming up"`` or ``"replaying"`` (what follows the
    run: its checks, the replay, the trace).
    """

    name: str
    limit: float


@dataclass(frozen=True)
class Done:
    """The worker's message that a run finished (successful or not: ``run.row`` says)."""

    run: RunResult


@dataclass(frozen=True)
class Died:
    """The driver's finding that the worker process ended before its run's message."""

    exitcode: int | None

    @property
    def failure(self) -> str:
        return f"worker process died (exit code {self.exitcode})"


@dataclass(frozen=True)
class TimedOut:
    """The driver's finding that the worker overran ``limit`` s in ``phase`` (:class:`Phase`)."""

    limit: float
    phase: str

    @property
    def failure(self) -> str:
        """The row's failure text (:data:`~benchmarks.store.TIMED_OUT`: a later invocation
        reads it back with :func:`~benchmarks.store.timed_out_after`)."""
        return TIMED_OUT.format(self.limit, f" {self.phase}" if self.phase else "")


def _hide_jax(solver: str) -> None:
    """Make ``import jax`` fail in this worker unless ``solver`` is a JAX backend's.

    qpsolvers imports every backend it can when it is imported, JAX among them for its jaxopt
    and qpax adapters: 4–5 s of every qpsolvers worker's start-up, a fifth of ``make bench``'s
    overhead, for nothing. A solver the backend table does not know (a plugin's) sees JAX.
    """
    bench = entry(solver, maybe_plugin=True)  # before the worker imports its plugins
    row = BACKENDS.get(bench.solver.removesuffix(".native"))
    builtin = row is not None or bench.kind == "core"
    if builtin and (row is None or row.identity.prepare is not jax_float64):
        sys.modules.setdefault("jax", None)  # None in sys.modules: import raises ImportError


def _tie_worker(driver: int) -> None:
    """Make this worker die with the ``driver`` process, and lead a process group of its own, so
    that :func:`_end_worker` kills whatever it started too (Ctrl-C at a terminal reaches the
    driver alone, which kills the group)."""
    tie_to_parent(driver)
    os.setpgrp()


def _end_worker(proc) -> None:
    """Kill the worker ``proc`` and every process of its group, then reap it."""
    proc.kill()
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):  # no group left (or it was never made)
        pass
    proc.join()


def _worker(
    solver: str, jobs: Sequence[Job], matrix: Matrix, out: mp.Queue, driver: int | None = None
) -> None:
    if driver is not None:
        _tie_worker(driver)
    if matrix.pin is not None:
        os.sched_setaffinity(0, {matrix.pin})
    _hide_jax(solver)
    for name in matrix.plugins:
        importlib.import_module(name)
    warmed: set[tuple[str, str]] = set()
    for preset, scenario, start in jobs:
        # JIT, caches and first-call set-up stay out of the timings; what they compile depends on
        # the robot and the kind of W (the engine's kernels for a URDF robot's M(θ), say), not
        # on the preset, whose tolerances are arguments of the same compiled code.
        warm = (scenario.robot, scenario.weight_kind)
        if warm not in warmed:
            out.put(Phase("warming up", matrix.limit("warming up")))
            steps = SLICE_WARMUP_STEPS if solver in matrix.slices else WARMUP_STEPS
            run_one(solver, preset, scenario, steps)
            warmed.add(warm)
        # The arms (a start not the solver's default) and the repeats are neither replayed nor
        # traced: bench.md's clock tables and figures are of the default starts' first runs.
        main = start == default_start(solver) and matrix.repeat == 0
        # A route is not replayed: its closed-loop step is already one qpsolvers call, and its
        # replay would double its share of ``make bench`` (1–5 ms a step).
        replayed = main and matrix.replays(scenario) and preset == REPLAY_PRESET
        # Nor is a slice: its closed loop is what it can afford, 7 ms to 1.5 s a step.
        replayed = replayed and solver not in matrix.routes and solver not in matrix.slices
        repeats = matrix.replay_repeats if replayed else 0
        trace = main and scenario.name == ACCURACY_SCENARIO
        # The clock of the run stops when its simulation returns; that of the checks, the
        # replay and the trace starts there.
        after = Phase("replaying", matrix.limit("replaying", repeats))
        out.put(Phase("", matrix.limit("")))
        run = run_one(
            solver,
            preset,
            scenario,
            matrix.steps_of(solver),
            trace,
            repeats,
            start,
            matrix.repeat,
            deadline=matrix.deadline,
            slice_label=matrix.slice_label(solver),
            after_run=lambda after=after: out.put(after),
        )
        out.put(Done(run))


def _failure_row(
    solver: str, preset: str, scenario: Scenario, matrix: Matrix, why: str, start: str
) -> BenchRow:
    """The row of a run that no worker finished (it crashed, hung, or was skipped): ``why``."""
    import statadj

    spec = statadj.solver_spec(entry(solver).solver)
    return BenchRow(
        solver=solver,
        preset=preset,
        scenario=scenario.name,
        family=scenario.family,
        robot=scenario.robot,
        n_steps=scenario.n_steps(H, matrix.steps_of(solver)),
        start=start,
        repeat=matrix.repeat,
        slice=matrix.slice_label(solver),
        package=spec.package,
        version=spec.version or "",
        warm_starts=spec.warm_starts,
        success=False,
        failure=why,
    )


def _results(proc, out: mp.Queue, count: int, setup: float) -> Iterator[Done | Died | TimedOut]:
    """Yield each run's :class:`Done` in order; on a crash or a hang, yield :class:`Died` or
    :class:`TimedOut` and stop.

    The clock restarts at each :class:`Phase` the worker announces, with the seconds it
    announces; the start-up, before the first, has ``setup``.
    """
    phase = Phase("starting", setup)
    deadline = time.monotonic() + phase.limit
    for _ in range(count):
        while True:
            try:
                message = out.get(timeout=0.2)
            except queue.Empty:
                if not proc.is_alive():
                    message = _last(out)  # a row sent just before a clean exit may be in the pipe
                    if message is None:
                        yield Died(proc.exitcode)
                        return
                elif time.monotonic() > deadline:
                    yield TimedOut(phase.limit, phase.name)
                    return
                else:
                    continue
            if time.monotonic() > deadline:  # sent within the wait, but after its phase's limit
                yield TimedOut(phase.limit, phase.name)
                return
            if isinstance(message, Phase):
                phase = message
                deadline = time.monotonic() + phase.limit
                continue
            yield message
            break


def _last(out: mp.Queue) -> Done | None:
    """The run a dead worker sent last, if it is still in the pipe (phases skipped), or None."""
    while True:
        try:
            message = out.get(timeout=1.0)
        except queue.Empty:
            return None
        if isinstance(message, Done):
            return message


def run_matrix(store: Store, matrix: Matrix, progress=None) -> int:
    """Run every run of ``matrix`` not yet in ``store``; return how many ran.

    ``progress``, if given, is called with the number of runs finished (a tqdm bar's ``update``).
    However it ends (an exception, Ctrl-C, SIGTERM through
    :func:`statadj.signals.ending_signals`), the live worker and its process group are killed.
    """
    workers: list = []  # the live worker, for the cleanup
    try:
        return _run_solvers(store, matrix, progress, workers)
    finally:
        for proc in workers:
            _end_worker(proc)


def _run_solvers(store: Store, matrix: Matrix, progress, workers: list) -> int:
    """:func:`run_matrix`'s loop: one worker after another, each kept in ``workers`` while live."""
    ctx = mp.get_context("spawn")  # a clean interpreter: no inherited threads or registry state
    done = 0
    for solver in matrix.solvers:
        jobs = matrix.todo(store, solver)
        while jobs:
            out = ctx.Queue()
            args = (solver, jobs, matrix, out, os.getpid())
            proc = ctx.Process(target=_worker, args=args, daemon=True)
            proc.start()
            workers.append(proc)
            for result in _results(proc, out, len(jobs), matrix.setup_timeout):
                preset, scenario, start = jobs.pop(0)
                if isinstance(result, Done):
                    store.add(result.run)
                else:  # the worker crashed or hung on this run
                    why = result.failure
                    store.add(RunResult(_failure_row(solver, preset, scenario, matrix, why, start)))
                if isinstance(result, TimedOut):
                    # A backend that hangs once would cost the timeout on each of its runs.
                    skipped = f"skipped: {solver} hung on {preset}:{scenario.name} ({why})"
                    for p, c, a in jobs:
                        store.add(RunResult(_failure_row(solver, p, c, matrix, skipped, a)))
                    done += len(jobs)
                    if progress is not None:
                        progress(len(jobs))
                    jobs.clear()
                done += 1
                if progress is not None:
                    progress(1)
            workers.remove(proc)
            _end_worker(proc)
    return done
