"""ProxQP through its own API: ``proxsuite.proxqp.dense.QP`` with native box constraints.

Built and ``init`` once (keyword arguments, empty blocks), then ``update(g=, l_box=, u_box=)`` each
step, warm-started from the previous x passed explicitly (never ``WARM_START_WITH_PREVIOUS_RESULT``;
its box multipliers cannot be handed over), a new W with ``update(H=)`` (the set-up W's
preconditioner kept); an answer that fails [`statadj.qp.check`][statadj.qp.check] is solved again
cold. Own clock: ``results.info.run_time``. See docs/solvers/ (its page's notes: proxsuite 0.8's
pitfalls).
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np

from statadj.qp.check import OPTIMALITY_SLACK, residuals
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
    info_attr,
    with_gap,
)

__all__ = ["BACKEND", "ProxQPNative"]


class ProxQPNative(NativeSolver):
    """Persistent dense ProxQP with box constraints, warm-started from the previous step's x.

    Settings: ``proxqp.Settings`` attributes (``max_iter``, …).
    """

    defaults = MappingProxyType({"verbose": False, "compute_timings": True})

    def _import(self) -> None:
        from proxsuite import proxqp

        self._proxqp = proxqp

    def _setup(self, qp: BoundQP):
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
        return model

    def _update_weight(self, qp: BoundQP) -> bool:
        self._model.update(H=qp.W)  # the preconditioner of the set-up W is kept
        return True

    def _update(self, qp: BoundQP) -> None:
        self._model.update(g=qp.z, l_box=qp.lower, u_box=qp.upper)

    def _plausible(self, qp: BoundQP, x: np.ndarray) -> bool:
        eps = self._eps
        violation, _, _, kkt, _, limit = residuals(
            qp.W, qp.z, qp.lower, qp.upper, x, OPTIMALITY_SLACK * eps
        )
        return violation <= eps and kkt <= limit

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        proxqp, model = self._proxqp, self._model
        if fresh:  # a new model: its settings read once, its initial guess as set up
            self._eps, self._guess = model.settings.eps_abs, None
        if self._x is None:
            model.solve()
            own = model.results.info.run_time
        else:
            if self._guess is not proxqp.InitialGuess.WARM_START:  # set only when it changes
                model.settings.initial_guess = self._guess = proxqp.InitialGuess.WARM_START
            model.solve(self._x, None, None)
            own = model.results.info.run_time
            if not self._plausible(qp, model.results.x):
                model.settings.initial_guess = self._guess = (
                    proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS
                )
                model.solve()
                own += model.results.info.solve_time
        info = model.results.info
        solved = info.status == proxqp.QPSolverOutput.PROXQP_SOLVED
        z_box = np.array(model.results.z[-qp.n :], dtype=np.float64)
        return (np.array(model.results.x) if solved else None, info.iter, own * 1e-6, z_box)


BACKEND = declare(
    Backend(
        "proxqp",
        Identity(
            package="proxsuite",
            native=ProxQPNative,
            native_what="proxsuite.proxqp.dense.QP with native box constraints, init once, update "
            "(H too for a new W), warm-started from the previous x (re-solved cold if that answer "
            "fails the checks)",
        ),
        Options(
            with_gap,
            sparse=False,
            qpsolvers={"compute_timings": True},
        ),
        AdapterStarts(
            qpsolvers=Starts(warm_primal=True),
            native=Starts(
                warm_primal=True,
                updates="g, l_box, u_box; H for a new W",
                persistent=True,
                updates_weight=True,
            ),
        ),
        Clocks(
            own="results.info.run_time (setup or update, and solve; compute_timings on; µs)",
            qpsolvers=info_attr("run_time", scale=1e-6),
            iterations=info_attr("iter"),
        ),
    )
)
