"""OSQP through its own API: ``osqp.OSQP`` set up once, then its compiled solver updated each step.

The box of Eq. (14) is OSQP's constraint l ≤ A x ≤ u with A = I, so its multipliers y are the box
multipliers. OSQP keeps its previous primal and dual iterates between ``solve`` calls, so every
step after the first is warm-started. A new W goes in as ``update(Px=)``, its values on the set-up
upper triangle's pattern (OSQP refactorises; a nonzero outside that pattern sets it up again,
warm-started). Own clock: ``info.run_time`` (setup, or update, plus solve
and polish).

``osqp.OSQP`` is a Python class around the compiled ``osqp.ext_builtin.OSQPSolver`` it sets up
(its ``_solver``); its ``update`` and ``solve`` add Python work on every call (the bounds clipped
to ±OSQP_INFTY, a namespace built of every info field) that costs more than the compiled solve
of this QP. Each step therefore calls the compiled solver's ``update_data_vec``, ``solve``,
``info`` and ``solution`` itself, the bounds clipped as ``update`` clips them; an osqp whose
class has no such solver is driven through ``update`` and ``solve``.
"""

from __future__ import annotations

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
    eps_abs_rel,
    info_attr,
    pattern_values,
)

__all__ = ["BACKEND", "OSQPNative"]


class OSQPNative(NativeSolver):
    """Persistent OSQP, warm-started from the previous step (settings: ``osqp.OSQP.setup``)."""

    defaults = MappingProxyType({"verbose": False})
    # Each solve's res.x is a new array (osqp copies its solution out); the hot arm hands it over
    # uncopied and, set up again for a W of another pattern, warm-starts from y alone (_solve).
    _reads_kept_x = False

    def _import(self) -> None:
        import osqp

        self._osqp = osqp
        self._solved = osqp.SolverStatus.OSQP_SOLVED
        self._infinity = osqp.constant("OSQP_INFTY")

    def _setup(self, qp: BoundQP):
        import scipy.sparse as spa

        P = spa.triu(qp.W, format="csc")  # OSQP takes the upper triangle of P
        self._pattern = csc_entries(P)  # its stored entries, in OSQP's order
        solver = self._osqp.OSQP()
        solver.setup(
            P=P,
            q=qp.z,
            A=spa.identity(qp.n, format="csc"),
            l=qp.lower,
            u=qp.upper,
            **self.settings,
        )
        self._core = _compiled_solver(solver)
        self._l, self._u = np.empty(qp.n), np.empty(qp.n)  # the clipped bounds handed over
        return solver

    def _update_weight(self, qp: BoundQP) -> bool:
        Px = pattern_values(qp.W, *self._pattern)
        if Px is None:  # a nonzero where the set-up W had none: OSQP cannot take it in place
            return False
        self._model.update(Px=Px)  # refactorises the KKT matrix; x and y are kept
        return True

    def _update(self, qp: BoundQP) -> None:
        core = self._core
        if core is None:
            self._model.update(q=qp.z, l=qp.lower, u=qp.upper)
            return
        big = self._infinity  # what osqp.OSQP.update does to the bounds, into kept arrays
        lower = np.maximum(qp.lower, -big, out=self._l)
        upper = np.minimum(qp.upper, big, out=self._u)
        core.update_data_vec(q=qp.z, l=lower, u=upper)

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        if fresh and self._x is not None:  # a new model from the previous x (the warm arm), y
            # y is z_box for A = I; the hot arm's x is the caller's (_reads_kept_x), so not read
            self._model.warm_start(x=self._x if self._copy_x else None, y=self._z_box)
        core = self._core
        if core is None:
            res = self._model.solve(raise_error=False)
            info, solution = res.info, res
        else:
            core.solve()
            info, solution = core.info, core.solution
        solved = info.status_val == self._solved
        # solution.x and .y are new arrays on every read (osqp copies them out)
        return (solution.x if solved else None, info.iter, info.run_time, solution.y)


def _compiled_solver(model):
    """The compiled solver ``model`` (an ``osqp.OSQP``) set up and wraps, or None where this
    osqp has none with the calls each step makes."""
    core = getattr(model, "_solver", None)
    calls = ("update_data_vec", "solve", "info", "solution")
    return core if core is not None and all(hasattr(core, c) for c in calls) else None


BACKEND = declare(
    Backend(
        "osqp",
        Identity(
            native=OSQPNative,
            native_what="osqp.OSQP set up once; each step its compiled solver's "
            "update_data_vec(q, l, u) and solve() (update(Px) for a new W), warm-started",
        ),
        Options(
            eps_abs_rel,
            sparse=True,
            time_limit="time_limit",
            # osqp >= 1.0 warns on every call unless told how to report a failure.
            qpsolvers={"raise_error": False},
        ),
        AdapterStarts(
            qpsolvers=Starts(warm_primal=True),
            # OSQP keeps its previous x and y, and its KKT factorisation (redone only for a new W).
            native=Starts(
                warm_primal=True,
                warm_dual=True,
                hot="KKT factorisation",
                updates="q, l, u; Px for a new W (refactorised)",
                updates_weight=True,
            ),
        ),
        Clocks(
            own="info.run_time (setup or update, solve and polish)",
            qpsolvers=info_attr("run_time"),
            iterations=info_attr("iter"),
        ),
    )
)
