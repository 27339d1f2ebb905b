"""ProxQP through its own API: ``proxsuite.proxqp.dense.QP`` with native box constraints.

The model is built once (``QP(n, 0, 0, box_constraints=True)``, ``init``) and each step only
``update(g=, l_box=, u_box=)``. Three pitfalls of proxsuite 0.8 are avoided by construction:

- ``init`` is called with keyword arguments and empty arrays for the absent equality and inequality
  blocks, never with ``None`` in a position (which can crash the process);
- ``InitialGuess.WARM_START_WITH_PREVIOUS_RESULT`` is never used: set before the first ``solve`` it
  can crash the process, and after a change of the bounds it can return a stale x (off by ~4e-5 on
  Situation 2 with status "solved");
- instead, from the second step on, the previous step's x is passed explicitly, with
  ``InitialGuess.WARM_START`` and ``solve(x, None, None)``. That too can stop at a wrong x with
  status "solved" after a large change of the bounds (5e-5 off in the tests), so a warm-started
  answer that fails the checks of :mod:`statadj.check` at ProxQP's own ``eps_abs`` is solved
  again from a cold start, which is what is returned (and validated again by the caller).
"""

from __future__ import annotations

import time

import numpy as np

from statadj.check import OPTIMALITY_SLACK, residuals
from statadj.presets import backend_options
from statadj.qp import BoundQP, QPResult, Solver, Status

__all__ = ["ProxQPNative"]


class ProxQPNative(Solver):
    """Persistent dense ProxQP with box constraints, warm-started from the previous step's x.

    Parameters
    ----------
    preset : str
        Accuracy preset (:mod:`statadj.presets`): ProxQP's ``eps_abs``, ``eps_rel`` and duality-gap
        tolerances.
    **settings
        Further ``proxqp.Settings`` attributes (``max_iter``, …); they override the preset's.
    """

    name = "proxqp.native"
    warm_starts = True

    def __init__(self, preset: str = "default", **settings) -> None:
        from proxsuite import proxqp

        self._proxqp = proxqp
        self.preset = preset
        self.settings = {"verbose": False, **backend_options("proxqp", preset), **settings}
        self.reset()

    def reset(self) -> None:
        self._qp = None
        self._W: np.ndarray | None = None
        self._x: np.ndarray | None = None

    def _setup(self, qp: BoundQP) -> None:
        n = qp.n
        model = self._proxqp.dense.QP(n, 0, 0, True)
        for key, value in self.settings.items():
            setattr(model.settings, key, value)
        empty_rows, empty = np.zeros((0, n)), np.zeros(0)
        model.init(
            H=qp.W,
            g=qp.z,
            A=empty_rows,
            b=empty,
            C=empty_rows,
            l=empty,
            u=empty,
            l_box=qp.lower,
            u_box=qp.upper,
        )
        self._qp, self._W, self._x = model, qp.W, None

    def _plausible(self, qp: BoundQP, x: np.ndarray) -> bool:
        eps = self._qp.settings.eps_abs
        violation, _, _, kkt, _, limit = residuals(
            qp.W, qp.z, qp.lower, qp.upper, x, OPTIMALITY_SLACK * eps
        )
        return violation <= eps and kkt <= limit

    def solve(self, qp: BoundQP) -> QPResult:
        proxqp = self._proxqp
        t0 = time.perf_counter()
        if self._qp is None or qp.W is not self._W:
            self._setup(qp)
        else:
            self._qp.update(g=qp.z, l_box=qp.lower, u_box=qp.upper)
        model = self._qp
        if self._x is None:
            model.solve()
        else:
            model.settings.initial_guess = proxqp.InitialGuess.WARM_START
            model.solve(self._x, None, None)
            if not self._plausible(qp, model.results.x):
                model.settings.initial_guess = (
                    proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS
                )
                model.solve()
        elapsed = time.perf_counter() - t0
        info = model.results.info
        if info.status != proxqp.QPSolverOutput.PROXQP_SOLVED:
            self._x = None
            return QPResult(np.full(qp.n, np.nan), info.iter, Status.FAILED, elapsed)
        x = np.array(model.results.x, dtype=np.float64)
        self._x = x.copy()  # the caller may write into the x it is given
        return QPResult(x, info.iter, Status.SOLVED, elapsed)
