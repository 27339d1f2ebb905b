"""PIQP through its own API: ``piqp.DenseSolver`` set up once, then ``update(c=, x_l=, x_u=)``.

PIQP takes the box of Eq. (14) natively (x_l ≤ x ≤ x_u, ±inf allowed), with multipliers z_bl,
z_bu ≥ 0 of its lower and upper bounds; a new W goes in with ``update(P=)``. It is an interior-point
method: the update saves the setup, not iterations, so it does not warm-start. Own clock:
``result.info.run_time`` (setup or update, plus solve; ``compute_timings`` on).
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
    declare,
    info_attr,
    with_gap,
)

__all__ = ["BACKEND", "PIQPNative"]


class PIQPNative(NativeSolver):
    """Persistent dense PIQP (settings: ``piqp.DenseSolver().settings`` attributes)."""

    defaults = MappingProxyType({"verbose": False, "compute_timings": True})

    def _import(self) -> None:
        import piqp

        self._piqp = piqp

    def _setup(self, qp: BoundQP):
        solver = self._piqp.DenseSolver()
        for key, value in self.settings.items():
            setattr(solver.settings, key, value)
        solver.setup(P=np.asfortranarray(qp.W), c=qp.z, x_l=qp.lower, x_u=qp.upper)
        return solver

    def _update_weight(self, qp: BoundQP) -> bool:
        self._model.update(P=np.asfortranarray(qp.W))
        return True

    def _update(self, qp: BoundQP) -> None:
        self._model.update(c=qp.z, x_l=qp.lower, x_u=qp.upper)

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        status = self._model.solve()
        result = self._model.result
        solved = status == self._piqp.PIQP_SOLVED
        return (
            np.array(result.x) if solved else None,  # a view of PIQP's memory: copied
            result.info.iter,
            result.info.run_time,
            np.asarray(result.z_bu) - np.asarray(result.z_bl),
        )


BACKEND = declare(
    Backend(
        "piqp",
        Identity(
            native=PIQPNative,
            native_what="piqp.DenseSolver set up once, update(c, x_l, x_u) (and update(P) for a "
            "new W)",
        ),
        Options(
            with_gap,
            sparse=False,
            qpsolvers={"compute_timings": True},
        ),
        AdapterStarts(
            native=Starts(
                updates="c, x_l, x_u; P for a new W", persistent=True, updates_weight=True
            ),
        ),
        Clocks(
            own="result.info.run_time (setup or update, and solve; compute_timings on)",
            qpsolvers=info_attr("run_time"),
            iterations=info_attr("iter"),
        ),
    )
)
