"""The replay: each solver re-solves a run's recorded QP sequence in its tightest loop.

The QPs a closed-loop run posed (:meth:`~benchmarks.scenarios.Scenario.recorded_qps`) are handed
to a fresh solver in order, warm-started as in the run, ``repeats`` times, keeping each QP's
fastest time (comparable with qpbenchmark's per-QP times). E47's kernel, the one the engine runs
for the run's W, goes over the same sequence in one numba loop, so that it compares like for like
with a backend's own clock.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from statadj import BoundQP
from statadj.exceptions import InputError
from statadj.scheme.weight import CONSTANT, IDENTITY, INERTIA, STATE
from statadj.solvers import make_solver
from statadj.solvers.e47 import e47_identity, e47_kernel

__all__ = ["SequenceReplay", "replay", "engine_sequence", "e47_kernel_time"]


@dataclass(frozen=True)
class SequenceReplay:
    """Per-QP minima over the repeats of one solver's replay.

    Attributes
    ----------
    wall : ndarray, shape (N,)
        statadj's interface wall time of each QP (``QPResult.solve_time``), s.
    backend : ndarray, shape (N,)
        The backend's own clock of each QP, s (NaN where it keeps none).
    failures : int
        Solves of the last repeat that reported no solution (not validated: the closed-loop run
        validated the same QPs).
    repeats : int
        How many times the sequence was solved.
    """

    wall: np.ndarray
    backend: np.ndarray
    failures: int
    repeats: int


def replay(solver: str, preset: str, qps: list[BoundQP], repeats: int) -> SequenceReplay:
    """Solve ``qps`` in order with a fresh ``solver`` at ``preset``, ``repeats`` times."""
    s = make_solver(solver, preset=preset)
    wall = np.full(len(qps), np.inf)
    own = np.full(len(qps), np.inf)
    failures = 0
    for _ in range(repeats):
        s.reset()
        failures = 0
        for k, qp in enumerate(qps):
            r = s.solve(qp)
            failures += not r.success
            wall[k] = min(wall[k], r.solve_time)
            own[k] = min(own[k], r.backend_time)  # a NaN clock never wins: inf, then NaN
    return SequenceReplay(wall, np.where(np.isinf(own), np.nan, own), failures, repeats)


# Not cached on disk: a cached loop would keep the E47 kernel it inlined when that kernel changes.
# Compiling costs about 2 s once per process, which the harness's discarded warm-up run pays.
@njit
def _identity_sequence(W, z, lower, upper, tol, max_iter):
    """:func:`~statadj.solvers.e47.e47_identity` over the sequence (W = I, not read), each QP
    warm-started from the previous answer, scratch allocated once. Returns the answers (N, n)."""
    n = z.shape[1]
    x, r, e = np.zeros(n), np.empty(n), np.empty(n)
    out = np.empty_like(z)
    for k in range(z.shape[0]):
        e47_identity(z[k], lower[k], upper[k], x, tol, max_iter, r, e)
        out[k] = x
    return out


@njit
def _general_sequence(W, z, lower, upper, tol, max_iter):
    """:func:`~statadj.solvers.e47.e47_kernel` over the sequence, W (1, n, n) for one W or
    (N, n, n) for one per QP, each QP warm-started from the previous answer. Returns (N, n)."""
    x = np.zeros(z.shape[1])
    out = np.empty_like(z)
    for k in range(z.shape[0]):
        e47_kernel(W[k if W.shape[0] > 1 else 0], z[k], lower[k], upper[k], x, tol, max_iter)
        out[k] = x
    return out


def engine_sequence(kind: str):
    """The compiled loop over the E47 kernel the engine runs for a W of ``kind``.

    ``kind`` is a :class:`~statadj.scheme.weight.Weight` kind (a run's ``params["weight"]``).
    Stand-in, in this one place, until :mod:`statadj.solvers.e47` says which kernel the engine
    runs for a W: :mod:`statadj.engine.loop` runs ``e47_identity`` for the identity kind and
    ``e47_kernel`` for any other (a constant W equal to I too: it goes by the kind).
    Both loops take ``(W, z, lower, upper, tol, max_iter)`` and return the answers.
    """
    if kind not in (IDENTITY, CONSTANT, STATE, INERTIA):
        raise InputError(
            f"unknown W kind {kind!r}; kinds are {IDENTITY}, {CONSTANT}, {STATE}, {INERTIA}"
        )
    return _identity_sequence if kind == IDENTITY else _general_sequence


def e47_kernel_time(
    qps: list[BoundQP], kind: str, tol: float, max_iter: int, repeats: int
) -> float:
    """E47's kernel time per QP, s: the kernel the engine runs for W of ``kind``
    (:func:`engine_sequence`) in a compiled loop over ``qps``, fastest of ``repeats`` loops.

    Each QP starts from the previous answer, as in the run, with no Python between the QPs.
    """
    if not qps or repeats < 1:
        return math.nan
    loop = engine_sequence(kind)
    shared = all(q.W is qps[0].W for q in qps)  # one W for every step (I or constant)
    W = qps[0].W[None] if shared else np.stack([q.W for q in qps])
    z = np.stack([q.z for q in qps])
    lower = np.stack([q.lower for q in qps])
    upper = np.stack([q.upper for q in qps])
    loop(W, z[:1], lower[:1], upper[:1], tol, max_iter)  # compiled first
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        loop(W, z, lower, upper, tol, max_iter)
        best = min(best, time.perf_counter() - t0)
    return best / len(qps)
