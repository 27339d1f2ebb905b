"""QTQP (Google DeepMind's primal–dual interior point in numpy/scipy): through qpsolvers and
through its own API, warm-started.

The box goes in as the nonnegative-cone rows x ≤ upper, −x ≤ −lower, one per finite bound (as
qpsolvers' own adapter builds them). Options per preset: qpbenchmark maps none for QTQP; its own
``tol_feas`` and ``tol_gap_abs`` = ε and ``tol_gap_rel`` = 0 (qtqp 0.0.7's names; at its 1e-8
defaults it answered 3e-4 off on a 6-variable box QP through qpsolvers' earlier settings).

The native adapter builds a ``qtqp.QTQP`` for each step's data (it takes no data update) and
solves it warm-started from the previous step's x, y and s (``solve(warm_start=)``). No own
clock. See docs/solvers/.
"""

from __future__ import annotations

import math
from functools import partial
from types import MappingProxyType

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
    finite_rows,
)

__all__ = ["BACKEND", "QTQPNative"]


class QTQPNative(NativeSolver):
    """QTQP, each step warm-started from the previous x, y and s (settings: ``QTQP.solve``)."""

    defaults = MappingProxyType({"verbose": False})
    _warm = None  # the previous (x, y, s)

    def _import(self) -> None:
        import qtqp

        self._qtqp = qtqp

    _structure = staticmethod(finite_rows)

    def _setup(self, qp: BoundQP):
        import scipy.sparse as spa

        self._hi, self._lo = np.isfinite(qp.upper), np.isfinite(qp.lower)
        eye = spa.identity(qp.n, format="csr")
        self._A = spa.vstack((eye[self._hi], -eye[self._lo]), format="csc")
        self._P = spa.csc_matrix(qp.W)
        return self._qtqp

    def _update(self, qp: BoundQP) -> None:
        """Nothing to update: each step builds its own QTQP (the warm start is kept)."""

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        b = np.concatenate((qp.upper[self._hi], -qp.lower[self._lo]))
        if b.size == 0:  # QTQP needs a cone row: an unconstrained QP is solved directly
            return (np.linalg.solve(qp.W, -qp.z), 0, math.nan, np.zeros(qp.n))
        solver = self._qtqp.QTQP(a=self._A, b=b, c=qp.z, z=0, p=self._P)
        warm = self._warm if self._x is not None else None  # None: cold, or no previous answer
        result = solver.solve(warm_start=warm, **self.settings)
        if result.status != self._qtqp.SolutionStatus.SOLVED:
            self._warm = None
            return (None, int(result.iterations), math.nan, None)
        self._warm = (result.x, result.y, result.s)
        return (
            np.array(result.x),
            int(result.iterations),
            math.nan,
            partial(self._z_box_of, qp.n, result.y),
        )

    def _z_box_of(self, n: int, y) -> np.ndarray:
        """The box multipliers of the cone rows' y (read only when the residuals are)."""
        y = np.asarray(y)
        nhi = int(self._hi.sum())
        z_box = np.zeros(n)
        z_box[self._hi] += y[:nhi]
        z_box[self._lo] -= y[nhi:]
        return z_box


BACKEND = declare(
    Backend(
        "qtqp",
        Identity(
            native=QTQPNative,
            native_what="a qtqp.QTQP per step (the box as cone rows), warm-started from the "
            "previous x, y and s",
            slow="an interior point in numpy and scipy, a new qtqp.QTQP built every step: a call "
            "costs about a sampling gap",
        ),
        Options(
            lambda eps: {"tol_feas": eps, "tol_gap_abs": eps, "tol_gap_rel": 0.0},
            sparse=True,
        ),
        AdapterStarts(
            # qpsolvers' QTQP adapter ignores initvals
            native=Starts(warm_primal=True, warm_dual=True, updates="nothing (built per step)"),
        ),
    )
)
