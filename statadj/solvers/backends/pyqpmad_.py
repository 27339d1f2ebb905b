"""qpmad (``pyqpmad``): Goldfarb–Idnani, made for robotics; through qpsolvers and its own API.

qpmad takes the box of Eq. (14) natively as simple bounds (lb ≤ x ≤ ub). It is an exact
active-set method whose own ``tolerance`` defaults to 1e-12: qpbenchmark maps no option for it,
and neither do the presets (as for quadprog), so every preset runs it at its defaults. qpsolvers
forwards ``initvals`` as qpmad's primal argument, which qpmad only writes (Goldfarb–Idnani starts
from the unconstrained optimum): no warm start that way.

The native adapter keeps one ``pyqpmad.Solver`` (its workspace) and W's Cholesky factor: qpmad
factorises the Hessian in place on the first solve, and every later solve hands it that factor
(``HESSIAN_CHOLESKY_FACTOR``), a hot start of the factorisation; a new W is copied into the kept
solver's factor and factorised on its next solve. Box multipliers from
``get_inequality_dual``. No own clock.
"""

from __future__ import annotations

import math
from functools import partial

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
    declare,
)

__all__ = ["BACKEND", "QpmadNative"]


class QpmadNative(NativeSolver):
    """One ``pyqpmad.Solver``, W factorised once (settings: ``pyqpmad.SolverParameters``)."""

    # Its hot start is the factor of W, kept in place for a new W; each solve fills a new x.
    _reads_kept_x = False

    def _import(self) -> None:
        import pyqpmad

        self._pyqpmad = pyqpmad
        self._ok = pyqpmad.ReturnStatus.OK

    def _setup(self, qp: BoundQP):
        pyqpmad = self._pyqpmad
        self._params = pyqpmad.SolverParameters()
        for key, value in self.settings.items():
            setattr(self._params, key, value)
        self._H = np.array(qp.W, dtype=np.float64, order="F")  # becomes its Cholesky factor
        self._factorise = True
        return pyqpmad.Solver()

    def _update_weight(self, qp: BoundQP) -> bool:
        # The workspace is kept; the new W is factorised on the next solve, as after a setup.
        self._H = np.array(qp.W, dtype=np.float64, order="F")
        self._params.hessian_type = self._pyqpmad.HessianType.HESSIAN_LOWER_TRIANGULAR
        self._factorise = True
        return True

    def _update(self, qp: BoundQP) -> None:
        """Nothing to hand over: z and the bounds go to each solve; the factor is kept."""

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        x = np.zeros(qp.n)
        try:
            status = self._model.solve(x, self._H, qp.z, qp.lower, qp.upper, None, None, None,
                                       self._params)  # fmt: skip
        except (RuntimeError, ValueError):  # qpmad raises on an infeasible box
            status = None
        if self._factorise:  # self._H now holds the factor: hand it over as such from now on
            self._params.hessian_type = self._pyqpmad.HessianType.HESSIAN_CHOLESKY_FACTOR
            self._factorise = False
        iterations = int(self._model.get_num_iterations())
        if status != self._ok:
            self._model = None  # set up again (from W) at the next step
            return (None, iterations, math.nan, None)
        return (x, iterations, math.nan, partial(_z_box, qp.n, self._model.get_inequality_dual()))


BACKEND = declare(
    Backend(
        "pyqpmad",
        Identity(
            native=QpmadNative,
            native_what="one pyqpmad.Solver, the box as simple bounds, W's Cholesky factor "
            "computed "
            "once (again for a new W, the solver kept) and handed back every step",
        ),
        Options(
            # an exact active-set method at its 1e-12 (qpbenchmark: none)
            lambda eps: {},
            sparse=False,
        ),
        AdapterStarts(
            native=Starts(
                hot="factorisation of W",
                updates="nothing (z and the box per call); a new W is factorised in the kept "
                "solver",
                updates_weight=True,
            ),
        ),
        Clocks(
            # qpsolvers 4.13.0's adapter leaves build_time, solve_time None
            qpsolvers_times=False,
        ),
    )
)


def _z_box(n: int, dual) -> np.ndarray:
    """The box multipliers of qpmad's active-set duals (read only when the residuals are)."""
    z_box = np.zeros(n)
    for value, index, is_lower in zip(dual.dual, dual.indices, dual.is_lower, strict=True):
        if index < n:
            z_box[index] += -value if is_lower else value
    return z_box
