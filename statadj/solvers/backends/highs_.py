"""HiGHS through its own API: one ``highspy.Highs`` model, updated in place each step.

W (its lower triangle) and the box of Eq. (14) as column bounds are passed once; each step changes
the column costs and bounds (and a new W, with ``passHessian``) and calls ``run()`` again, which
saves building the model, not iterations (no warm start). HiGHS checks ``time_limit`` against
its run clock, which a kept model accumulates over every ``run()``, so the limit is set to the
clock's reading plus twice the per-step limit whenever less than one limit is left (not every
step): each run may take between one and two per-step limits. Own clock: ``getRunTime()``
across ``run()``; box
multipliers: the negated column duals. See docs/solvers/ (its page).
"""

from __future__ import annotations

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
    declare,
)

__all__ = ["BACKEND", "HiGHSNative"]


class HiGHSNative(NativeSolver):
    """Persistent HiGHS model, updated in place (settings: HiGHS options)."""

    defaults = MappingProxyType({"log_to_console": False, "output_flag": False})

    def _import(self) -> None:
        import highspy

        self._highspy = highspy

    def _setup(self, qp: BoundQP):
        import scipy.sparse as spa

        highspy = self._highspy
        n = qp.n
        self._cols = np.arange(n, dtype=np.int32)
        model = highspy.HighsModel()
        lower = spa.tril(qp.W, format="csc")
        model.hessian_.dim_ = n
        model.hessian_.start_ = lower.indptr
        model.hessian_.index_ = lower.indices
        model.hessian_.value_ = lower.data
        lp = model.lp_
        lp.num_col_ = n
        lp.num_row_ = 0
        lp.col_cost_ = qp.z
        lp.col_lower_ = qp.lower
        lp.col_upper_ = qp.upper
        solver = highspy.Highs()
        for option, value in self.settings.items():
            solver.setOptionValue(option, value)
        self._limit = float(self.settings.get("time_limit", np.inf))
        solver.passModel(model)
        return solver

    def _update_weight(self, qp: BoundQP) -> bool:
        import scipy.sparse as spa

        highspy = self._highspy
        lower = spa.tril(qp.W, format="csc")  # any pattern: HiGHS takes a whole new Hessian
        status = self._model.passHessian(
            qp.n,
            lower.nnz,
            highspy.HessianFormat.kTriangular,
            lower.indptr.astype(np.int32),
            lower.indices.astype(np.int32),
            lower.data,
        )
        return status == highspy.HighsStatus.kOk

    def _update(self, qp: BoundQP) -> None:
        n = qp.n
        self._model.changeColsCost(n, self._cols, qp.z)
        self._model.changeColsBounds(n, self._cols, qp.lower, qp.upper)

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        model = self._model
        start = model.getRunTime()
        if fresh or start + self._limit > self._deadline:
            # Reset only when less than one limit is left: each run has between one and two.
            self._deadline = start + 2.0 * self._limit
            model.setOptionValue("time_limit", self._deadline)
        model.run()
        own = model.getRunTime() - start
        info = model.getInfo()
        iterations = int(info.qp_iteration_count)
        if model.getModelStatus() != self._highspy.HighsModelStatus.kOptimal:
            return (None, iterations, own, None)
        sol = model.getSolution()
        return (np.array(sol.col_value), iterations, own, partial(_negated, sol.col_dual))


BACKEND = declare(
    Backend(
        "highs",
        Identity(
            package="highspy",
            native=HiGHSNative,
            native_what="one highspy.Highs model, changeColsCost/changeColsBounds (passHessian "
            "for a "
            "new W), run() again (this saves the model building, not iterations: HiGHS's QP solver "
            "does not hot-start)",
        ),
        Options(
            lambda eps: {
                "primal_feasibility_tolerance": eps,
                "dual_feasibility_tolerance": eps,
            },
            sparse=True,
            time_limit="time_limit",
        ),
        AdapterStarts(
            # Not warm: HiGHS's QP solver takes as many iterations on the kept model as on a fresh
            # one (measured with highspy 1.16 on a drifting 30-variable sequence).
            native=Starts(
                updates="column costs and bounds; the Hessian for a new W",
                persistent=True,
                updates_weight=True,
            ),
        ),
        Clocks(
            own="Highs.getRunTime() around run()",
        ),
    )
)


def _negated(col_dual) -> np.ndarray:
    """HiGHS's column duals in qpsolvers' sign (read only when the residuals are)."""
    return -np.array(col_dual)
