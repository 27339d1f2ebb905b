"""QPALM through its own API: one ``qpalm.Solver``, ``update_q``/``update_bounds`` each step.

The box of Eq. (14) is QPALM's constraint bmin ≤ A x ≤ bmax with A = I, so its multipliers y are the
box multipliers. Each step after the first is warm-started from the previous step's x and y
(``warm_start``). A new W goes in with ``update_Q_A``, its values on the upper triangle QPALM keeps
of the set-up Q (a nonzero outside it sets it up again). Own clock: ``info.run_time`` (setup, or the
updates, plus solve).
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

__all__ = ["BACKEND", "QPALMNative"]


class QPALMNative(NativeSolver):
    """Persistent QPALM, warm-started from the previous x and y (settings: ``qpalm.Settings``)."""

    defaults = MappingProxyType({"verbose": False})
    _y: np.ndarray | None = None  # the previous y (QPALM's multipliers of A = I)

    def _import(self) -> None:
        import qpalm

        self._qpalm = qpalm

    def _setup(self, qp: BoundQP):
        import scipy.sparse as spa

        qpalm = self._qpalm
        data = qpalm.Data(qp.n, qp.n)
        data.Q = spa.triu(qp.W, format="csc")  # what QPALM keeps of a symmetric Q
        self._pattern = csc_entries(data.Q)
        data.q = qp.z
        data.A = spa.identity(qp.n, format="csc")
        data.bmin = qp.lower
        data.bmax = qp.upper
        settings = qpalm.Settings()
        for key, value in self.settings.items():
            setattr(settings, key, value)
        if self._x is None:
            self._y = None
        return qpalm.Solver(data, settings)

    def _update_weight(self, qp: BoundQP) -> bool:
        Q = pattern_values(qp.W, *self._pattern)
        if Q is None:  # a nonzero where the set-up W had none: QPALM cannot take it in place
            return False
        self._model.update_Q_A(Q, np.ones(qp.n))  # A = I is unchanged
        return True

    def _update(self, qp: BoundQP) -> None:
        model = self._model
        model.update_q(qp.z)
        model.update_bounds(bmin=qp.lower, bmax=qp.upper)
        if self._x is not None and self._y is not None:
            model.warm_start(self._x, self._y)

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        model = self._model
        if fresh and self._x is not None and self._y is not None:  # the warm arm
            model.warm_start(self._x, self._y)
        model.solve()
        info = model.info
        own = info.run_time
        if info.status != "solved":
            self._y = None
            return (None, info.iter, own, None)
        self._y = np.array(model.solution.y)
        # solution.x is a view of QPALM's memory, which the next solve overwrites: copied.
        return (np.array(model.solution.x), info.iter, own, self._y)


BACKEND = declare(
    Backend(
        "qpalm",
        Identity(
            native=QPALMNative,
            native_what="qpalm.Solver set up once, update_q/update_bounds (and update_Q_A for a "
            "new "
            "W), warm-started from the previous x and y",
        ),
        Options(
            eps_abs_rel,
            sparse=True,
            time_limit="time_limit",
        ),
        AdapterStarts(
            # qpsolvers 4.13 turns initvals into a setting "x", which qpalm.Settings does not have
            # and which it drops silently: no warm start reaches QPALM that way.
            native=Starts(
                warm_primal=True,
                warm_dual=True,
                updates="q, bmin, bmax; Q for a new W",
                persistent=True,
                updates_weight=True,
            ),
        ),
        Clocks(
            own="info.run_time (setup or update, plus solve)",
            qpsolvers=info_attr("run_time"),
            iterations=info_attr("iter"),
        ),
    )
)
