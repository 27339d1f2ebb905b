"""DAQP through its own API: one ``daqp.Model`` set up once, ``update(f=, bupper=, blower=)``.

The box of Eq. (14) is handed over as DAQP's simple bounds (no constraint matrix: ``A`` has zero
rows, so every entry of ``bupper``/``blower`` bounds one variable). ``update`` leaves the constraint
senses alone, so each solve starts from the previous step's active set: a hot start of DAQP's dual
active-set method, kept through ``update(H=)`` for a new W. Infinite bounds are passed as they are
(DAQP treats them as absent). Own clock: ``info`` setup_time + solve_time; the box multipliers are
``info["lam"]``.
"""

from __future__ import annotations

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

__all__ = ["BACKEND", "DAQPNative"]


class DAQPNative(NativeSolver):
    """Persistent DAQP, hot-started from the previous active set (settings: ``Model.settings``)."""

    # Its hot start is its active set and update(H) takes any W; each solve returns a new x.
    _reads_kept_x = False

    def _import(self) -> None:
        import daqp

        self._daqp = daqp

    def _setup(self, qp: BoundQP):
        model = self._daqp.Model()
        model.setup(
            np.ascontiguousarray(qp.W, dtype=np.float64),
            qp.z,
            np.zeros((0, qp.n)),
            qp.upper,
            qp.lower,
        )
        if self.settings:
            model.settings = dict(self.settings)
        return model

    def _update_weight(self, qp: BoundQP) -> bool:
        # Without ``sense`` the previous active set is kept: still a hot start.
        return self._model.update(H=np.ascontiguousarray(qp.W, dtype=np.float64)) >= 0

    def _update(self, qp: BoundQP) -> None:
        self._model.update(f=qp.z, bupper=qp.upper, blower=qp.lower)

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        x, _, exitflag, info = self._model.solve()
        own = info["setup_time"] + info["solve_time"]
        if exitflag < 1:
            return (None, info["iterations"], own, None)
        return (x, info["iterations"], own, info["lam"])  # n entries: A has no rows


BACKEND = declare(
    Backend(
        "daqp",
        Identity(
            native=DAQPNative,
            native_what="daqp.Model set up once (the box as simple bounds), update(f, bupper, "
            "blower), "
            "hot-started from the previous active set (kept through update(H) for a new W)",
        ),
        Options(
            lambda eps: {"primal_tol": eps, "dual_tol": eps},
            sparse=False,
            time_limit="time_limit",
        ),
        AdapterStarts(
            qpsolvers=Starts(warm_primal=True),
            native=Starts(
                hot="active set", updates="f, bupper, blower; H for a new W", updates_weight=True
            ),
        ),
        Clocks(
            own="info setup_time + solve_time",
        ),
    )
)
