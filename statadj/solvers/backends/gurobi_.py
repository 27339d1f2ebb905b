"""Gurobi: through qpsolvers, and through gurobipy with one model kept and updated every step.

Options per preset as qpbenchmark maps them: ``FeasibilityTol`` (primal) and ``OptimalityTol``
(dual) = ε, ``TimeLimit`` the per-step limit. The native adapter builds one ``gurobipy.Model``
(the box as the variables' own bounds, ½ xᵀWx + zᵀx as the objective) and each step sets only the
variables' ``Obj``, ``LB`` and ``UB`` (and, for a new W, the objective anew) before
``optimize()`` again; Gurobi reuses the previous basis
only when its simplex runs (``Method`` 0 or 1), not with the barrier it picks for QPs by default,
so the adapter declares no warm start; its hot arm is the model kept (``persistent``), its cold
arm the model built again every step. Own clock: ``Model.Runtime``. Gurobi returns no
box multipliers here (reduced costs of a QP solved in presolve are not available), so no own
residuals.

Licence: gurobipy carries a size-limited licence that works offline for problems of this size
(2000 variables and constraints). Where no licence is usable the backend is skipped, not failed:
[`licence_problem`][statadj.solvers.backends.gurobi_.licence_problem] says why, and ``statadj
solvers`` and the benchmark report it.
"""

from __future__ import annotations

import functools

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

__all__ = ["BACKEND", "GurobiNative", "licence_problem"]


@functools.cache
def licence_problem() -> str:
    """Why Gurobi cannot solve here though gurobipy imports ("" when it can): a licence check."""
    try:
        import gurobipy
    except ImportError:
        return ""  # not installed: the registry says so, with the extra
    try:
        env = gurobipy.Env(empty=True)
        env.setParam("OutputFlag", 0)
        env.start()
        env.dispose()
    except gurobipy.GurobiError as exc:
        return f"gurobipy has no usable licence here: {exc}"
    return ""


def _quiet_env():
    """A started ``gurobipy.Env`` that prints nothing (not even the licence banner)."""
    import gurobipy

    env = gurobipy.Env(empty=True)
    env.setParam("OutputFlag", 0)
    env.start()
    return env


class GurobiNative(NativeSolver):
    """One gurobipy model, its linear objective and variable bounds updated in place
    (settings: Gurobi parameters)."""

    def _import(self) -> None:
        import gurobipy

        self._gurobipy = gurobipy
        self._env = _quiet_env()

    def _setup(self, qp: BoundQP):
        grb = self._gurobipy.GRB
        model = self._gurobipy.Model(env=self._env)
        for param, value in self.settings.items():
            model.setParam(param, value)
        lower = np.where(np.isfinite(qp.lower), qp.lower, -grb.INFINITY)
        upper = np.where(np.isfinite(qp.upper), qp.upper, grb.INFINITY)
        self._var = model.addMVar(qp.n, lb=lower, ub=upper)
        self._objective(model, qp)
        return model

    def _objective(self, model, qp: BoundQP) -> None:
        W = np.asarray(qp.W, dtype=np.float64)
        model.setObjective(
            0.5 * (self._var @ W @ self._var) + qp.z @ self._var, self._gurobipy.GRB.MINIMIZE
        )

    def _update_weight(self, qp: BoundQP) -> bool:
        self._objective(self._model, qp)  # the kept model's objective set anew (Obj again next)
        return True

    def _update(self, qp: BoundQP) -> None:
        grb = self._gurobipy.GRB
        self._var.Obj = qp.z
        self._var.LB = np.where(np.isfinite(qp.lower), qp.lower, -grb.INFINITY)
        self._var.UB = np.where(np.isfinite(qp.upper), qp.upper, grb.INFINITY)

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        grb = self._gurobipy.GRB
        model = self._model
        model.optimize()
        iterations = int(model.BarIterCount + model.IterCount)
        own = float(model.Runtime)
        if model.Status != grb.OPTIMAL:
            return (None, iterations, own, None)
        return (self._var.X, iterations, own, None)  # a new array on every read


BACKEND = declare(
    Backend(
        "gurobi",
        Identity(
            package="gurobipy",
            unusable=licence_problem,
            native=GurobiNative,
            native_what="one gurobipy.Model (the box as variable bounds), its Obj, LB and UB set "
            "each step (the objective set anew for a new W), optimize() again",
        ),
        Options(
            lambda eps: {"FeasibilityTol": eps, "OptimalityTol": eps},
            sparse=False,
            time_limit="TimeLimit",
        ),
        AdapterStarts(
            # qpsolvers' Gurobi adapter ignores initvals
            native=Starts(
                updates="the variables' Obj, LB and UB; the objective for a new W",
                persistent=True,
                updates_weight=True,
            ),
        ),
        Clocks(
            native="Model.Runtime",
        ),
    )
)
