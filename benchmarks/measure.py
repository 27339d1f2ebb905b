"""One benchmark run: a full adjustment with one solver at one preset, and what it measures.

Every registry solver, E47 included, runs step by step through ``Solver.solve``, timed from
outside the call by the harness (:mod:`benchmarks.clocks`): that outside clock, the same for every
solver, fills the step-time columns and counts deadline misses. Beside it are the solver's own
report (the backend's clock; for E47 its compiled kernel call, per QP) with a flag when a report
cannot be true, and, for qpsolvers rows, qpsolvers' own ``build_time``/``solve_time``. One more
row, :data:`~benchmarks.bench_entries.E47_ENGINE`, runs E47 in the compiled engine as
``statadj.simulate`` does by default; the engine keeps no clock per call, so its step time is the
whole run's wall time over its steps and it is not ranked among the solvers called from Python;
its own clock is the kernel the engine runs for the run's W, timed per QP. Where the benchmark's
binding floors (:mod:`benchmarks.floors`) have one for the solver, the floor and the adapter's
calls go over the run's QPs in turn, and the adapter's overhead over its binding is kept. Each
answer's residuals from the solver's own multipliers are kept beside statadj's.
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import statadj
from benchmarks.bench_entries import EXACT, entry
from benchmarks.bench_row import COLUMN_TYPES, COLUMNS, BenchRow
from benchmarks.clocks import (
    HIST_EDGES_US,
    OutsideClock,
    outside_columns,
    own_columns,
    own_flag,
    own_times,
    step_histogram,
)
from benchmarks.machine import machine_id
from benchmarks.scenarios import Scenario
from benchmarks.sequence_replay import e47_kernel_times, replay
from statadj import QPResult, Solver, SolverError
from statadj.model.paper import H  # the sampling gap: the default deadline of each step's solve
from statadj.qp.check import OPTIMALITY_SLACK, residuals
from statadj.qp.presets import acceptance, distance
from statadj.solvers import make_solver

__all__ = [
    "COLUMNS",
    "COLUMN_TYPES",
    "HIST_EDGES_US",
    "step_histogram",
    "RunResult",
    "run_one",
]


#: Fewest passes of E47's kernel over a run's QPs for the own clock of
#: :data:`~benchmarks.bench_entries.E47_ENGINE` (the fastest of each QP is kept): one preemption
#: on a shared machine would inflate a single one.
KERNEL_REPEATS = 3
#: Passes of the binding floor and of the adapter over a run's QPs, in turn (A, B, A, B, …).
FLOOR_ROUNDS = 2


@dataclass(frozen=True)
class RunResult:
    """What one run hands the store: its bench.csv row, beside it a trace and the failure.

    Attributes
    ----------
    row : BenchRow
        The bench.csv row; a failure is the text in its ``failure``.
    trace : dict or None
        The figures' trace of a successful traced run (:func:`run_one`).
    failure : statadj.SolverError or None
        The error of a run that failed on a QP, with that QP: the store saves it beside
        bench.csv for ``statadj replay`` (:func:`benchmarks.store.failure_path`).
    """

    row: BenchRow
    trace: dict | None = None
    failure: SolverError | None = None


def _clocks(results: list[QPResult], solver: str, outside: list[float], deadline: float) -> dict:
    """The outside-clock, own-clock, qpsolvers-clock and own-residual columns of one run's
    answers (registry solver ``solver``), misses counted against ``deadline`` (s)."""
    field = {f: np.array([getattr(r, f) for r in results]) for f in QPResult.__dataclass_fields__}
    clocks = own_times(results, solver, outside)
    return {
        **outside_columns(clocks.outside, deadline),
        **own_columns(clocks.own),
        "own_clock_flag": own_flag(clocks),
        "qpsolvers_build_median_us": _us(field["build_time"], 50),
        "qpsolvers_solve_median_us": _us(field["backend_solve_time"], 50),
        "own_primal_residual_max": _max(field["primal_residual"]),
        "own_dual_residual_max": _max(field["dual_residual"]),
        "own_duality_gap_max": _max(field["duality_gap"]),
    }


def _us(values: np.ndarray, q: float) -> float | None:
    """The q-th percentile of ``values`` (s) in µs; None (blank) when every value is NaN."""
    finite = values[np.isfinite(values)]
    return float(np.percentile(finite, q) * 1e6) if finite.size else None


def _max(values: np.ndarray) -> float | None:
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else None


def _deviations(traj: statadj.Trajectory, scenario: Scenario) -> tuple[float, ...]:
    """Max ‖x − x*‖∞ to the exact optimum, the same relative to max(1, ‖x*‖∞) per step, max
    bound violation, max joint-limit violation."""
    # Each step's x* from its QP (W_k, z_k = λW_k(θk − θd), box [lower, upper]): the clip of −z
    # for W = I, the exact oracle otherwise.
    exact = scenario.exact_velocities(traj)
    step_dev = np.max(np.abs(traj.theta_dot - exact), axis=1)
    dev = float(step_dev.max())
    rel = float(np.max(step_dev / np.maximum(1.0, np.max(np.abs(exact), axis=1))))
    bound = float(
        max(0.0, np.max(traj.lower - traj.theta_dot), np.max(traj.theta_dot - traj.upper))
    )
    joint = scenario.joint_violation(traj)  # None for a replayed sequence: it has no θ
    return dev, rel, bound, joint


def _check_measures(qps: list, x: np.ndarray, preset: str) -> dict:
    """statadj's own ε-KKT measures of the run's answers (:mod:`statadj.qp.check`), worst step."""
    limit = OPTIMALITY_SLACK * acceptance(preset)
    dual = gap = 0.0
    for qp, xk in zip(qps, x, strict=True):
        _, d, g, _, _, _ = residuals(qp.W, qp.z, qp.lower, qp.upper, xk, limit)
        dual, gap = max(dual, d), max(gap, g)
    return {"check_dual_residual_max": dual, "check_gap_max": gap}


def run_one(
    solver: str,
    preset: str,
    scenario: Scenario,
    max_steps: int | None,
    trace: bool = False,
    replay_repeats: int = 0,
    start: str | None = None,
    repeat: int = 0,
    deadline: float = H,
    slice_label: str = "",
    after_run: Callable[[], None] | None = None,
) -> RunResult:
    """Run ``scenario`` with a fresh ``solver`` at ``preset``, started ``start``; never raises.

    ``solver`` is a registry name, run step by step through ``Solver.solve`` on the outside clock
    (:class:`~benchmarks.clocks.OutsideClock`), or a pseudo-entry such as
    :data:`~benchmarks.bench_entries.E47_ENGINE`, E47 in the compiled engine. With
    ``replay_repeats`` > 0, a successful per-call run's QP sequence is then replayed that many times
    (:func:`~.sequence_replay.replay`), and where :mod:`benchmarks.floors` has a
    binding floor for the solver it goes over the same QPs in turn with the adapter
    (:data:`FLOOR_ROUNDS` each). Deadline misses are steps whose outside time is above
    ``deadline`` (s, default h); ``slice_label`` (e.g. ``first 40 steps``) marks a short slice of
    a slow backend, whose failed run keeps the outside times of the calls it made. Returns the
    bench.csv row (a :class:`~benchmarks.bench_row.BenchRow`), beside it the
    :class:`~statadj.SolverError` of a failed QP and, if ``trace`` and the run succeeded, a trace
    for the figures: t, per-step outside times, max_i |θi − θdi| and max_i |θi − θi of the exact
    oracle's run|. ``start`` is the start arm (:attr:`~benchmarks.bench_entries.BenchEntry.starts`;
    None: the solver's default). ``after_run``, if given, is called when the timed simulation
    returns or raises, before the checks, the replay and the trace (the runner's worker starts
    the clock of that phase there).
    """
    bench = entry(solver)
    name = bench.solver
    start = start or bench.default_start
    n_steps = scenario.n_steps(H, max_steps)
    row = _first_cells(solver, preset, scenario, n_steps, start, repeat)
    row.update({"slice": slice_label, "deadline_us": deadline * 1e6})
    engine = bench.engine
    timed = None
    try:
        qp_solver = make_solver(name, preset=preset, start=None if engine else start)
        row["warm_starts"] = qp_solver.warm_starts
        # The engine is run as it is (it has no clock per call); every solver step by step is
        # timed from outside its call, the list appends outside that clock.
        timed = None if engine else OutsideClock(qp_solver)
        t0 = time.perf_counter()
        try:
            traj = scenario.simulate(
                timed or qp_solver, n_steps, H, engine="auto" if engine else "stepwise"
            )
        finally:
            run_time = time.perf_counter() - t0
            if after_run is not None:
                after_run()
    except Exception as exc:  # a backend raising anything is a failure of that backend
        row = _failed(row, exc, timed if slice_label else None, deadline)
        return RunResult(BenchRow(**row), failure=exc if isinstance(exc, SolverError) else None)
    qps = scenario.recorded_qps(traj)
    if timed is None:  # the engine: its whole run's wall over its steps, the same every step
        step = traj.solve_time
        row.update(outside_columns(step, deadline))
        kernel = e47_kernel_times(
            qps, traj.params["weight"], qp_solver.tol, qp_solver.max_iter, KERNEL_REPEATS
        )
        row.update(own_columns(kernel))
    else:
        step = np.asarray(timed.outside)
        row.update(_clocks(timed.results, name, timed.outside, deadline))
    row.update(_run_measures(traj, scenario, run_time, step, preset, qp_solver))
    row.update(_check_measures(qps, traj.theta_dot, preset))
    if replay_repeats > 0 and bench.replays:  # the engine has no per-QP call to replay
        row.update(_replay_measures(name, preset, qps, replay_repeats))
        row.update(_floor_measures(name, preset, qps, FLOOR_ROUNDS))
    row["load_1min"] = os.getloadavg()[0]
    return RunResult(BenchRow(**row), _trace(traj, step, scenario, n_steps) if trace else None)


def _first_cells(
    solver: str, preset: str, scenario: Scenario, n_steps: int, start: str, repeat: int
) -> dict:
    """The cells of a run's row known before it runs: its key, its solver's package, a failure
    until it succeeds."""
    bench = entry(solver)
    spec = statadj.solver_spec(bench.solver)
    return {
        "solver": solver,
        "preset": preset,
        "scenario": scenario.name,
        "family": scenario.family,
        "robot": scenario.robot,
        "n_steps": n_steps,
        "start": start,
        "repeat": repeat,
        "package": spec.package,
        "version": spec.version or "",
        "warm_starts": spec.warm_starts,
        "success": False,
        "failure": "",
        "failed_step": None,
        "clock": bench.clock,
        "claimed_but_invalid": False,
        "machine": machine_id(),
    }


def _failed(row: dict, exc: Exception, timed: OutsideClock | None, deadline: float) -> dict:
    """``row`` of a run that raised ``exc`` (a :class:`~statadj.SolverError`, or anything else a
    backend raised), the failure as text; ``timed``, a slice's clock, keeps its calls' times."""
    if isinstance(exc, SolverError):
        row["failure"] = str(exc)
        row["failed_step"] = exc.step
        # qpbenchmark's "correct rate": the solver said it solved, the check says otherwise.
        row["claimed_but_invalid"] = exc.status == "invalid"
        if timed is not None and timed.outside:
            # A slice is a slow backend's one number: the calls it made, the failing one
            # included (it returned), are its time, on a row that says it failed.
            row.update(outside_columns(np.asarray(timed.outside), deadline))
    else:
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        row["failure"] = f"{row['solver']} raised {last}"
    row["load_1min"] = os.getloadavg()[0]
    return row


def _run_measures(
    traj: statadj.Trajectory,
    scenario: Scenario,
    run_time: float,
    step: np.ndarray,
    preset: str,
    solver: Solver,
) -> dict:
    """The columns of a successful run but its clocks: accuracy (the distance verdict against
    the preset's δ), iterations, the time outside the solver's calls (``step``, s per step)."""
    dev, rel, bound, joint = _deviations(traj, scenario)
    # Blank only when the solver reports no count (a qpsolvers backend whose extras carry none);
    # a count of 0 at every step is a count.
    counts = traj.iterations if getattr(solver, "reports_iterations", True) else None
    return dict(
        success=True,
        **scenario.final_errors(traj),  # a task run's are its pose errors (task_family)
        max_dev_exact=dev,
        max_dev_rel=rel,
        accuracy_delta=distance(preset),
        accurate=rel <= distance(preset),
        max_bound_violation=bound,
        max_joint_violation=joint,
        run_time_s=run_time,
        # Never inside a solver's time: building each step's QP (the bounds, W(θ)), handing it
        # over, checking the answer and the Euler step, the same code for every solver through
        # Solver.solve (next to nothing for e47.engine, whose step time is its whole run's).
        outside_solve_mean_us=max(0.0, run_time - float(step.sum())) / len(step) * 1e6,
        iterations_mean=None if counts is None else float(counts.mean()),
        iterations_max=None if counts is None else int(counts.max()),
    )


def _floor_measures(solver: str, preset: str, qps: list, rounds: int) -> dict:
    """``floor_median_us`` and ``adapter_overhead_us``: the binding floor of ``solver``
    (:func:`benchmarks.floors.floor`) and the adapter on the outside clock over ``qps``, in turn
    ``rounds`` times each (A, B, A, B, … in this process, so that a drift of the machine falls
    on both), per-QP minima; the overhead is median(adapter) − median(floor). Both are bare
    loops: the adapter's is the replay's hot pass (:func:`~.sequence_replay.replay`, its answers
    checked after the pass), so the overhead is the adapter's code alone. Blank where the
    solver has no floor, or where an adapter's call fails (its failure is the run's replay's)."""
    from benchmarks import floors  # the floors of the native adapters and E47

    if not floors.has_floor(solver):
        return {}
    floor = np.full(len(qps), np.inf)
    adapter = np.full(len(qps), np.inf)
    for _ in range(rounds):
        floor = np.minimum(floor, floors.floor(solver, qps, preset).times)
        hot = replay(solver, preset, qps, 1)
        if hot.failures:
            return {}
        adapter = np.minimum(adapter, hot.wall)
    floor_median = float(np.median(floor))
    return {
        "floor_median_us": floor_median * 1e6,
        "adapter_overhead_us": (float(np.median(adapter)) - floor_median) * 1e6,
    }


def _replay_measures(solver: str, preset: str, qps: list, repeats: int) -> dict:
    """The replay columns: the run's QPs solved again ``repeats`` times, per-QP minima."""
    rep = replay(solver, preset, qps, repeats)
    return {
        "replay_repeats": repeats,
        "replay_wall_median_us": _us(rep.wall, 50),
        "replay_backend_median_us": _us(rep.backend, 50),
        "replay_failures": rep.failures,
    }


def _trace(traj: statadj.Trajectory, step: np.ndarray, scenario: Scenario, n_steps: int) -> dict:
    """A run's trace for the figures (``step``: its per-step times, s, on the outside clock),
    beside the exact oracle's run of the same scenario."""
    exact = scenario.simulate(EXACT, n_steps, H)
    return {
        "t": traj.t,
        "solve_time": step,
        "error": traj.error.max(axis=1),
        "deviation": np.abs(traj.theta - exact.theta).max(axis=1),
    }
