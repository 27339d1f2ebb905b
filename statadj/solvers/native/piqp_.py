"""PIQP through its own API: ``piqp.DenseSolver`` set up once, then ``update(c=, x_l=, x_u=)``.

PIQP takes the box of Eq. (14) natively (x_l ≤ x ≤ x_u, ±inf allowed). It is an interior-point
method: the update saves the setup, not iterations, so it does not warm-start.
"""

from __future__ import annotations

import time

import numpy as np

from statadj.presets import backend_options
from statadj.qp import BoundQP, QPResult, Solver, Status

__all__ = ["PIQPNative"]


class PIQPNative(Solver):
    """Persistent dense PIQP.

    Parameters
    ----------
    preset : str
        Accuracy preset (:mod:`statadj.presets`): PIQP's ``eps_abs``, ``eps_rel`` and duality-gap
        tolerances.
    **settings
        Further ``piqp`` settings attributes (``max_iter``, …); they override the preset's.
    """

    name = "piqp.native"

    def __init__(self, preset: str = "default", **settings) -> None:
        import piqp

        self._piqp = piqp
        self.preset = preset
        self.settings = {"verbose": False, **backend_options("piqp", preset), **settings}
        self.reset()

    def reset(self) -> None:
        self._solver = None
        self._W: np.ndarray | None = None

    def solve(self, qp: BoundQP) -> QPResult:
        piqp = self._piqp
        t0 = time.perf_counter()
        if self._solver is None or qp.W is not self._W:
            solver = piqp.DenseSolver()
            for key, value in self.settings.items():
                setattr(solver.settings, key, value)
            solver.setup(P=np.asfortranarray(qp.W), c=qp.z, x_l=qp.lower, x_u=qp.upper)
            self._solver, self._W = solver, qp.W
        else:
            self._solver.update(c=qp.z, x_l=qp.lower, x_u=qp.upper)
        status = self._solver.solve()
        elapsed = time.perf_counter() - t0
        iterations = self._solver.result.info.iter
        if status != piqp.PIQP_SOLVED:
            return QPResult(np.full(qp.n, np.nan), iterations, Status.FAILED, elapsed)
        x = np.array(self._solver.result.x, dtype=np.float64)
        return QPResult(x, iterations, Status.SOLVED, elapsed)
