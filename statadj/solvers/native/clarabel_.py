"""Clarabel through its own API: ``clarabel.DefaultSolver`` built once, then ``update(q=, b=)``.

The box of Eq. (14) becomes the nonnegative-cone rows x ≤ upper and −x ≤ −lower, one row per finite
bound (Clarabel's presolve, which would drop infinite rows, must be off for data updates). The
rows are rebuilt only when W or the set of finite bounds changes, which the scheme never does.
Clarabel is an interior-point method: the update saves the setup, not iterations.
"""

from __future__ import annotations

import time

import numpy as np

from statadj.presets import backend_options
from statadj.qp import BoundQP, QPResult, Solver, Status

__all__ = ["ClarabelNative"]


class ClarabelNative(Solver):
    """Persistent Clarabel, presolve off, updated in place each step.

    Parameters
    ----------
    preset : str
        Accuracy preset (:mod:`statadj.presets`): Clarabel's ``tol_feas``, ``tol_gap_abs`` and
        ``tol_gap_rel``.
    **settings
        Further ``clarabel.DefaultSettings`` attributes; they override the preset's.
    """

    name = "clarabel.native"

    def __init__(self, preset: str = "default", **settings) -> None:
        import clarabel

        self._clarabel = clarabel
        self.preset = preset
        self.settings = {
            "verbose": False,
            **backend_options("clarabel", preset),
            **settings,
            "presolve_enable": False,  # data updates are refused with presolve on
        }
        self.reset()

    def reset(self) -> None:
        self._solver = None
        self._W: np.ndarray | None = None
        self._masks: tuple[bytes, bytes] | None = None

    def _b(self, qp: BoundQP) -> np.ndarray:
        return np.concatenate((qp.upper[self._hi], -qp.lower[self._lo]))

    def _setup(self, qp: BoundQP, masks: tuple[bytes, bytes]) -> None:
        import scipy.sparse as spa

        clarabel = self._clarabel
        self._hi, self._lo = np.isfinite(qp.upper), np.isfinite(qp.lower)
        eye = spa.identity(qp.n, format="csr")
        A = spa.vstack((eye[self._hi], -eye[self._lo]), format="csc")
        settings = clarabel.DefaultSettings()
        for name, value in self.settings.items():
            setattr(settings, name, value)
        cones = [clarabel.NonnegativeConeT(A.shape[0])] if A.shape[0] else []
        self._solver = clarabel.DefaultSolver(
            spa.triu(qp.W, format="csc"), qp.z, A, self._b(qp), cones, settings
        )
        self._W, self._masks = qp.W, masks

    def solve(self, qp: BoundQP) -> QPResult:
        clarabel = self._clarabel
        t0 = time.perf_counter()
        masks = (np.isfinite(qp.upper).tobytes(), np.isfinite(qp.lower).tobytes())
        if self._solver is None or qp.W is not self._W or masks != self._masks:
            self._setup(qp, masks)
        else:
            self._solver.update(q=qp.z, b=self._b(qp))
        sol = self._solver.solve()
        elapsed = time.perf_counter() - t0
        if sol.status != clarabel.SolverStatus.Solved:
            return QPResult(np.full(qp.n, np.nan), sol.iterations, Status.FAILED, elapsed)
        return QPResult(np.array(sol.x, dtype=np.float64), sol.iterations, Status.SOLVED, elapsed)
