"""The replay: each solver re-solves a run's recorded QP sequence in its tightest loop.

The QPs a closed-loop run posed (:meth:`~benchmarks.scenarios.Scenario.recorded_qps`) are handed
to a fresh solver in order, warm-started as in the run, ``repeats`` times, keeping each QP's
fastest time (comparable with qpbenchmark's per-QP times). Each solve goes through the engine's
guarded call (:func:`statadj.qp.check.solve_checked`): the solver is handed its own copy of the QP,
its answer is checked against the recorded one and its clocks are validated, so a solver that
writes into its QP or reports −1 s is a failure of the replay, never a time. E47's kernel, the
one the engine runs for the run's W, goes over the same sequence in one numba loop, so that it
compares like for like with a backend's own clock.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from statadj import BoundQP
from statadj.exceptions import InputError, SolverError
from statadj.qp.check import solve_checked
from statadj.scheme.weight import CONSTANT, IDENTITY, INERTIA, STATE
from statadj.solvers import make_solver
from statadj.solvers.e47 import engine_kernel

__all__ = ["SequenceReplay", "replay", "engine_sequence", "e47_kernel_time"]


@dataclass(frozen=True)
class SequenceReplay:
    """Per-QP minima over the repeats of one solver's replay.

    Attributes
    ----------
    wall : ndarray, shape (N,)
        statadj's interface wall time of each QP (``QPResult.solve_time``), s (NaN where no
        repeat solved it).
    backend : ndarray, shape (N,)
        The backend's own clock of each QP, s (NaN where it keeps none).
    failures : int
        Solves of the last repeat that failed :func:`~statadj.qp.check.solve_checked` (no valid
        answer, or a clock that is negative or not finite); their times are not kept.
    repeats : int
        How many times the sequence was solved.
    """

    wall: np.ndarray
    backend: np.ndarray
    failures: int
    repeats: int


def replay(solver: str, preset: str, qps: list[BoundQP], repeats: int) -> SequenceReplay:
    """Solve ``qps`` in order with a fresh ``solver`` at ``preset``, ``repeats`` times, each
    solve guarded as in the engine (:func:`~statadj.qp.check.solve_checked`): ``qps`` are never
    handed to the solver, only copies."""
    s = make_solver(solver, preset=preset)
    wall = np.full(len(qps), np.inf)
    own = np.full(len(qps), np.inf)
    failures = 0
    for _ in range(repeats):
        s.reset()
        failures = 0
        for k, qp in enumerate(qps):
            try:
                r = solve_checked(s, qp, step=k)
            except SolverError:  # no valid answer, or a clock that lies: no time of it is kept
                failures += 1
                continue
            wall[k] = min(wall[k], r.solve_time)
            own[k] = min(own[k], r.backend_time)  # a NaN clock never wins: inf, then NaN
    never = np.isinf(wall)  # no repeat solved it
    wall[never] = np.nan
    return SequenceReplay(wall, np.where(np.isinf(own), np.nan, own), failures, repeats)


# Not cached on disk: a kernel argument's numba type is per process, so a cached entry never hits.
@njit
def _sequence(kernel, W, z, lower, upper, tol, max_iter, scratch):
    """``kernel`` (:func:`~statadj.solvers.e47.engine_kernel`'s) over the sequence, W (1, n, n)
    for one W or (N, n, n) for one per QP, each QP warm-started from the previous answer, in
    ``scratch``. Returns the answers (N, n)."""
    x = np.zeros(z.shape[1])
    out = np.empty_like(z)
    for k in range(z.shape[0]):
        kernel(W[k if W.shape[0] > 1 else 0], z[k], lower[k], upper[k], x, tol, max_iter, scratch)
        out[k] = x
    return out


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


def e47_kernel_time(
    qps: list[BoundQP], kind: str, tol: float, max_iter: int, repeats: int
) -> float:
    """E47's kernel time per QP, s: the kernel the engine runs for W of ``kind``
    (:func:`engine_sequence`) in one compiled loop over ``qps``, fastest of ``repeats`` loops.

    Each QP starts from the previous answer, as in the run, with no Python between the QPs.
    """
    if not qps or repeats < 1:
        return math.nan
    kernel, W, scratch = engine_sequence(qps, kind)
    z = np.stack([q.z for q in qps])
    lower = np.stack([q.lower for q in qps])
    upper = np.stack([q.upper for q in qps])
    _sequence(kernel, W, z[:1], lower[:1], upper[:1], tol, max_iter, scratch)  # compiled first
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        _sequence(kernel, W, z, lower, upper, tol, max_iter, scratch)
        best = min(best, time.perf_counter() - t0)
    return best / len(qps)
