"""quadprog called directly: ``quadprog.solve_qp`` on the finite bounds, no qpsolvers layer.

Goldfarb–Idnani from scratch on every call (no state, no warm start, no own clock). A fixed
coordinate (lower == upper, as the ramp makes at t = 0) is one equality, not two opposite
inequalities (which quadprog may report infeasible); the constraint matrix is built once per
pattern of fixed and finite bounds. See docs/solvers/ (its page).
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from statadj.qp.problem import BoundQP
from statadj.solvers.backends.base import (
    AdapterStarts,
    Backend,
    Identity,
    NativeSolver,
    Options,
    Starts,
    declare,
)

__all__ = ["BACKEND", "QuadprogNative"]


class QuadprogNative(NativeSolver):
    """quadprog's ``solve_qp`` behind the common interface (no settings to set)."""

    def _import(self) -> None:
        import quadprog

        self._quadprog = quadprog

    def _structure(self, qp: BoundQP) -> object:
        lower, upper = qp.lower, qp.upper
        return (
            (lower == upper).tobytes(),
            np.isfinite(lower).tobytes(),
            np.isfinite(upper).tobytes(),
        )

    def _setup(self, qp: BoundQP):
        lower, upper = qp.lower, qp.upper
        fixed = lower == upper
        self._eq = np.flatnonzero(fixed)
        self._lo = np.flatnonzero(np.isfinite(lower) & ~fixed)
        self._hi = np.flatnonzero(np.isfinite(upper) & ~fixed)
        rows = np.concatenate((self._eq, self._lo, self._hi))
        C = np.zeros((qp.n, rows.size))
        C[rows, np.arange(rows.size)] = 1.0
        C[:, self._eq.size + self._lo.size :] *= -1.0
        self._C = C
        # solve_qp leaves G as it is (measured with quadprog 0.1.14), so W is not copied.
        self._G = np.ascontiguousarray(qp.W, dtype=np.float64)
        return self._quadprog

    def _update(self, qp: BoundQP) -> None:
        """Nothing to update: every solve starts from scratch."""

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        eq, lo, hi = self._eq, self._lo, self._hi
        b = np.concatenate((qp.lower[eq], qp.lower[lo], -qp.upper[hi]))
        # quadprog wants no constraint matrix at all rather than one without columns.
        C, b = (self._C, b) if b.size else (None, None)
        try:
            x, _, _, iterations, lag, _ = self._model.solve_qp(self._G, -qp.z, C, b, eq.size)
        except ValueError:  # quadprog's way of reporting an infeasible or non-convex problem
            return (None, 0, math.nan, None)
        # The rows of this solve go with its multipliers: a later step may set up other rows
        # before the residuals are read.
        return (x, int(iterations[0]), math.nan, partial(_z_box_of, qp.n, lag, eq, lo, hi))


def _z_box_of(
    n: int, lag: np.ndarray, eq: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray:
    """The box multipliers of quadprog's Lagrange multipliers ``lag`` of the rows ``eq`` (x = l),
    ``lo`` (x ≥ l) and ``hi`` (−x ≥ −u), read only when the residuals are."""
    z_box = np.zeros(n)
    # W x + z = C λ at its optimum: a lower or equality row pushes x up (z_box < 0).
    n_eq, n_lo = eq.size, lo.size
    z_box[eq] -= lag[:n_eq]
    z_box[lo] -= lag[n_eq : n_eq + n_lo]
    z_box[hi] += lag[n_eq + n_lo :]
    return z_box


BACKEND = declare(
    Backend(
        "quadprog",
        Identity(
            native=QuadprogNative,
            native_what="quadprog.solve_qp called directly on the finite bounds (a fixed "
            "coordinate as "
            "one equality), no qpsolvers layer",
        ),
        Options(
            # no tolerance to set: an exact active-set method
            lambda eps: {},
            sparse=False,
        ),
        AdapterStarts(
            native=Starts(updates="nothing (solved from scratch; C kept per bound pattern)"),
        ),
    )
)
