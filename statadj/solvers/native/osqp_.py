"""OSQP through its own API: ``osqp.OSQP`` set up once, then ``update(q=, l=, u=)`` each step.

The box of Eq. (14) is OSQP's constraint l ≤ A x ≤ u with A = I. OSQP keeps its previous primal
and dual iterates between ``solve`` calls, so every step after the first is warm-started.
"""

from __future__ import annotations

import time

import numpy as np

from statadj.presets import backend_options
from statadj.qp import BoundQP, QPResult, Solver, Status

__all__ = ["OSQPNative"]


class OSQPNative(Solver):
    """Persistent OSQP, warm-started from the previous step.

    Parameters
    ----------
    preset : str
        Accuracy preset (:mod:`statadj.presets`): OSQP's ``eps_abs``/``eps_rel``.
    **settings
        Further OSQP settings (``max_iter``, ``polishing``, …); they override the preset's.
    """

    name = "osqp.native"
    warm_starts = True

    def __init__(self, preset: str = "default", **settings) -> None:
        import osqp

        self._osqp = osqp
        self.preset = preset
        self.settings = {"verbose": False, **backend_options("osqp", preset), **settings}
        self.reset()

    def reset(self) -> None:
        self._solver = None
        self._W: np.ndarray | None = None

    def solve(self, qp: BoundQP) -> QPResult:
        t0 = time.perf_counter()
        if self._solver is None or qp.W is not self._W:
            import scipy.sparse as spa

            # A new W (or the first step) needs a new setup; OSQP takes the upper triangle of P.
            self._solver = self._osqp.OSQP()
            self._solver.setup(
                P=spa.triu(qp.W, format="csc"),
                q=qp.z,
                A=spa.identity(qp.n, format="csc"),
                l=qp.lower,
                u=qp.upper,
                **self.settings,
            )
            self._W = qp.W
        else:
            self._solver.update(q=qp.z, l=qp.lower, u=qp.upper)
        res = self._solver.solve(raise_error=False)
        elapsed = time.perf_counter() - t0
        solved = res.info.status_val == self._osqp.SolverStatus.OSQP_SOLVED
        if not solved:
            return QPResult(np.full(qp.n, np.nan), res.info.iter, Status.FAILED, elapsed)
        return QPResult(np.array(res.x, dtype=np.float64), res.info.iter, Status.SOLVED, elapsed)
