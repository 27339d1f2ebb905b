"""The ground-truth oracle: the exact optimum of a bound QP with diagonal W.

With W = diag(w), w > 0, the objective separates, and x*_i = P_[x−_i, x+_i](−z_i / w_i): the
projection of the unconstrained optimum. The scheme's W = I makes this exact for every step.
"""

from __future__ import annotations

import time

import numpy as np

from statadj.exceptions import InputError
from statadj.qp import BoundQP, QPResult, Solver, Status, project

__all__ = ["ExactSolver", "exact_solution"]


def exact_solution(qp: BoundQP) -> np.ndarray:
    """x* of ``qp``, shape (n,); raises :class:`InputError` unless W is diagonal and positive."""
    w = np.diag(qp.W)
    if np.count_nonzero(qp.W - np.diag(w)) or not (w > 0).all():
        raise InputError("the exact solver needs a diagonal W with positive entries")
    return project(-qp.z / w, qp.lower, qp.upper)


class ExactSolver(Solver):
    """Closed-form projection, valid for diagonal positive W (the scheme's W = I)."""

    name = "exact"

    def solve(self, qp: BoundQP) -> QPResult:
        t0 = time.perf_counter()
        x = exact_solution(qp)
        return QPResult(x, 0, Status.SOLVED, time.perf_counter() - t0)
