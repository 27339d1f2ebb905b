"""The replay: each solver re-solves a run's recorded QP sequence in its tightest loop.

The QPs a closed-loop run posed (:meth:`~benchmarks.scenarios.Scenario.recorded_qps`) are handed
to a fresh solver in order, warm-started as in the run, ``repeats`` times, keeping each QP's
fastest time (comparable with qpbenchmark's per-QP times) on the outside clock (``perf_counter``
around each ``Solver.solve`` call, as the closed loop's) and the own clock. Each pass is a hot
loop, a user's own loop over the same calls: the solver is handed copies of the QPs made before
the pass, and its answers are checked against the recorded QPs and its clocks validated after it
(:func:`statadj.qp.check.check_answer`), so a solver that writes into its QP or reports −1 s is
a failure of the replay, never a time. E47's kernel, the
one the engine runs for the run's W, is called from Python on each QP of the same sequence and
timed per QP (:func:`e47_kernel_times`): the own clock of ``e47.engine``, whose compiled run keeps
no clock per step.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from benchmarks.clocks import own_times
from statadj import BoundQP
from statadj.exceptions import InputError, SolverError, StatadjError
from statadj.qp.check import HandOver, check_answer
from statadj.qp.presets import acceptance
from statadj.scheme.weight import CONSTANT, IDENTITY, INERTIA, STATE
from statadj.solvers import make_solver
from statadj.solvers.e47 import engine_kernel

__all__ = ["SequenceReplay", "replay", "engine_sequence", "e47_kernel_times"]


@dataclass(frozen=True)
class SequenceReplay:
    """Per-QP minima over the repeats of one solver's replay.

    Attributes
    ----------
    wall : ndarray, shape (N,)
        The outside clock of each QP's ``Solver.solve`` call, s (NaN where no repeat solved it).
    backend : ndarray, shape (N,)
        The solver's own clock of each QP (:func:`~benchmarks.clocks.own_times`), s (NaN where
        it keeps none).
    failures : int
        Solves of the last repeat that failed :func:`~statadj.qp.check.check_answer` (no valid
        answer, or a clock that is negative or not finite); their times are not kept.
    repeats : int
        How many times the sequence was solved.
    """

    wall: np.ndarray
    backend: np.ndarray
    failures: int
    repeats: int


def replay(solver: str, preset: str, qps: list[BoundQP], repeats: int) -> SequenceReplay:
    """Solve ``qps`` in order with a fresh ``solver`` at ``preset``, ``repeats`` times, in a hot
    loop: nothing but the solver runs between two of its calls, as in a user's own loop.

    Each pass hands the solver copies of the QPs made before it
    (:class:`~statadj.qp.check.HandOver`, W copied once while it is the same array: ``qps``
    themselves are never handed over), times each ``Solver.solve`` call alone and checks the
    answers after the pass (:func:`~statadj.qp.check.check_answer`, against ``qps``).
    """
    s = make_solver(solver, preset=preset)
    eps = acceptance(s.preset)
    wall = np.full(len(qps), np.inf)
    own = np.full(len(qps), np.inf)
    failures = 0
    for _ in range(repeats):
        s.reset()
        hand = HandOver()
        results, seconds = _hot_pass(s, [hand(qp) for qp in qps])
        valid = np.zeros(len(qps), dtype=bool)
        for k, (qp, result) in enumerate(zip(qps, results, strict=True)):
            try:
                check_answer(result, qp, eps, solver=solver, step=k)
            except SolverError:  # no valid answer, or a clock that lies: no time of it is kept
                continue
            valid[k] = True
        ok = np.flatnonzero(valid)
        failures = len(qps) - ok.size
        clocks = own_times([results[k] for k in ok], solver, seconds[ok])
        wall[ok] = np.minimum(wall[ok], clocks.outside)
        own[ok] = np.fmin(own[ok], clocks.own)  # a NaN clock never wins: inf, then NaN
    never = np.isinf(wall)  # no repeat solved it
    wall[never] = np.nan
    return SequenceReplay(wall, np.where(np.isinf(own), np.nan, own), failures, repeats)


def _hot_pass(solver, handed: list[BoundQP]) -> tuple[list, np.ndarray]:
    """Each QP's answer (or the exception its call raised) and the outside clock of its call, s;
    statadj's own errors pass through, as in :func:`~statadj.qp.check.solve_timed`."""
    results: list = []
    seconds = np.empty(len(handed))
    for k, qp in enumerate(handed):
        t0 = time.perf_counter()
        try:
            result = solver.solve(qp)
        except StatadjError:
            raise
        except Exception as exc:  # a backend's own failure: a failed solve of the pass
            result = exc
        seconds[k] = time.perf_counter() - t0
        results.append(result)
    return results, seconds


def engine_sequence(qps: list[BoundQP], kind: str) -> tuple:
    """``(kernel, W, scratch)``: the E47 kernel the engine runs for ``qps``' W of ``kind``.

    ``kind`` is a :class:`~statadj.scheme.weight.Weight` kind (a run's ``params["weight"]``);
    the kernel and its scratch are :func:`~statadj.solvers.e47.engine_kernel`'s, W (1, n, n) the
    one W of an identity or constant kind, (N, n, n) the per-step W of W(θ) or M(θ).
    """
    if kind not in (IDENTITY, CONSTANT, STATE, INERTIA):
        raise InputError(
            f"unknown W kind {kind!r}; kinds are {IDENTITY}, {CONSTANT}, {STATE}, {INERTIA}"
        )
    varies = kind in (STATE, INERTIA)
    W = np.stack([q.W for q in qps]) if varies else qps[0].W[None]
    kernel, scratch = engine_kernel(qps[0].W, varies=varies)
    return kernel, np.ascontiguousarray(W), scratch


def e47_kernel_times(
    qps: list[BoundQP], kind: str, tol: float, max_iter: int, repeats: int
) -> np.ndarray:
    """E47's kernel time of each QP, s, shape (N,): the kernel the engine runs for W of ``kind``
    (:func:`engine_sequence`) called from Python on each QP in order, ``perf_counter`` around
    each call, fastest of ``repeats`` passes (an empty array for no QPs or no pass).

    Each QP starts from the previous answer, as in the run; the first call compiles the kernel
    and is not timed. What is timed is the kernel and numba's dispatch of one call.
    """
    if not qps or repeats < 1:
        return np.empty(0)
    kernel, W, scratch = engine_sequence(qps, kind)
    varies = W.shape[0] > 1
    x = np.zeros(qps[0].n)
    kernel(W[0], qps[0].z, qps[0].lower, qps[0].upper, x, tol, max_iter, scratch)  # compiled
    best = np.full(len(qps), np.inf)
    for _ in range(repeats):
        x[:] = 0.0
        for k, qp in enumerate(qps):
            Wk = W[k if varies else 0]
            t0 = time.perf_counter()
            kernel(Wk, qp.z, qp.lower, qp.upper, x, tol, max_iter, scratch)
            best[k] = min(best[k], time.perf_counter() - t0)
    return best
