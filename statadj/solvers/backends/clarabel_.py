"""Clarabel through its own API: ``clarabel.DefaultSolver`` built once, then ``update(q=, b=)``.

The box of Eq. (14) becomes nonnegative-cone rows, one per finite bound (presolve off, as data
updates need); a new W with ``update(P=)``, its values on the set-up upper triangle's pattern (a
nonzero outside it sets the solver up again). Interior point: the update saves the setup, not
iterations. No own clock: for a kept solver, Clarabel's ``solve_time`` is a running total. See
docs/solvers/ (its page).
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
    Clocks,
    Identity,
    NativeSolver,
    Options,
    Starts,
    csc_entries,
    declare,
    dict_keys,
    finite_rows,
    pattern_values,
)

__all__ = ["BACKEND", "ClarabelNative"]


class ClarabelNative(NativeSolver):
    """Persistent Clarabel, presolve off (settings: ``clarabel.DefaultSettings`` attributes)."""

    defaults = MappingProxyType({"verbose": False})

    def __init__(self, row, preset: str = "default", start: str | None = None, **settings) -> None:
        super().__init__(row, preset, start, **settings)
        self.settings["presolve_enable"] = False  # data updates are refused with presolve on

    def _import(self) -> None:
        import clarabel

        self._clarabel = clarabel

    _structure = staticmethod(finite_rows)

    def _b(self, qp: BoundQP) -> np.ndarray:
        return np.concatenate((qp.upper[self._hi], -qp.lower[self._lo]))

    def _setup(self, qp: BoundQP):
        import scipy.sparse as spa

        clarabel = self._clarabel
        self._hi, self._lo = np.isfinite(qp.upper), np.isfinite(qp.lower)
        eye = spa.identity(qp.n, format="csr")
        A = spa.vstack((eye[self._hi], -eye[self._lo]), format="csc")
        settings = clarabel.DefaultSettings()
        for name, value in self.settings.items():
            setattr(settings, name, value)
        cones = [clarabel.NonnegativeConeT(A.shape[0])] if A.shape[0] else []
        P = spa.triu(qp.W, format="csc")
        self._pattern = csc_entries(P)  # its stored entries, in Clarabel's order
        return clarabel.DefaultSolver(P, qp.z, A, self._b(qp), cones, settings)

    def _update_weight(self, qp: BoundQP) -> bool:
        P = pattern_values(qp.W, *self._pattern)
        if P is None:  # a nonzero where the set-up W had none: Clarabel cannot take it in place
            return False
        self._model.update(P=P)
        return True

    def _update(self, qp: BoundQP) -> None:
        self._model.update(q=qp.z, b=self._b(qp))

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        sol = self._model.solve()
        if sol.status != self._clarabel.SolverStatus.Solved:
            return (None, sol.iterations, math.nan, None)
        return (sol.x, sol.iterations, math.nan, partial(self._z_box_of, qp.n, sol.z))

    def _z_box_of(self, n: int, z) -> np.ndarray:
        """The box multipliers of the cone rows' z (read only when the residuals are)."""
        z = np.asarray(z)
        z_box = np.zeros(n)
        nhi = int(self._hi.sum())
        z_box[self._hi] += z[:nhi]
        z_box[self._lo] -= z[nhi:]
        return z_box


BACKEND = declare(
    Backend(
        "clarabel",
        Identity(
            native=ClarabelNative,
            native_what="clarabel.DefaultSolver built once, update(q, b) (and update(P) for a "
            "new W), "
            "presolve off",
        ),
        Options(
            lambda eps: {"tol_feas": eps, "tol_gap_abs": eps, "tol_gap_rel": 0.0},
            sparse=True,
            time_limit="time_limit",
        ),
        AdapterStarts(
            # Interior point: the kept solver saves the setup, not iterations (no warm start).
            native=Starts(
                updates="q and b (the cone rows' right-hand sides); P for a new W",
                persistent=True,
                updates_weight=True,
            ),
        ),
        Clocks(
            own="DefaultSolution.solve_time (setup and solve of a fresh solver)",
            # For a solver kept across solves, Clarabel's solve_time is a running total: the setup,
            # the latest solve and every post-process so far (that timer grew by about 0.2 µs a
            # solve with clarabel 0.11.1): no per-solve clock for the native adapter.
            native="",
            qpsolvers=dict_keys("solve_time"),
        ),
    )
)
