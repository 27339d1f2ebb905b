"""The replay: each solver re-solves a run's recorded QP sequence in its tightest loop.

The QPs a closed-loop run posed are rebuilt from its trajectory, bit for bit, and handed to a
fresh solver in order, warm-started as in the run, ``repeats`` times, keeping each QP's fastest
time (comparable with qpbenchmark's per-QP times). E47's kernel runs over the same sequence in one
numba loop, so that it compares like for like with a backend's own clock.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

import statadj
from statadj import BoundQP
from statadj.solvers import make_solver
from statadj.solvers.e47 import e47_kernel

__all__ = ["recorded_qps", "SequenceReplay", "replay", "e47_kernel_time"]


def recorded_qps(traj: statadj.Trajectory, lam: float) -> list[BoundQP]:
    """The QPs of a run, step by step: W = I (one array, as the scheme passes), z = λ(θk − θd)."""
    W = np.eye(traj.n)
    z = lam * (traj.theta[:-1] - traj.theta_d)
    return [BoundQP(W, z[k], traj.lower[k], traj.upper[k]) for k in range(z.shape[0])]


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


@njit(cache=True)
def _e47_sequence(W, z, lower, upper, tol, max_iter):
    """E47 over the sequence, warm-started from each answer: Eqs. (18)–(21), step after step.

    Returns the answers, shape (N, n).
    """
    x = np.zeros(z.shape[1])
    out = np.empty_like(z)
    for k in range(z.shape[0]):
        e47_kernel(W, z[k], lower[k], upper[k], x, tol, max_iter)
        out[k] = x
    return out


def e47_kernel_time(qps: list[BoundQP], tol: float, max_iter: int, repeats: int) -> float:
    """E47's kernel time per QP, s: the compiled loop over ``qps``, fastest of ``repeats`` runs.

    The loop runs the same kernel that :class:`~statadj.solvers.e47.E47Solver` calls, from the
    same warm starts (each QP from the previous answer), with no Python between the QPs.
    """
    if not qps or repeats < 1:
        return math.nan
    W = qps[0].W
    z = np.stack([q.z for q in qps])
    lower = np.stack([q.lower for q in qps])
    upper = np.stack([q.upper for q in qps])
    _e47_sequence(W, z[:1], lower[:1], upper[:1], tol, max_iter)  # compiled (or loaded) first
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        _e47_sequence(W, z, lower, upper, tol, max_iter)
        best = min(best, time.perf_counter() - t0)
    return best / len(qps)
