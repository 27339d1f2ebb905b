"""SCS through its own API: one ``scs.SCS`` workspace, ``update(b=, c=)`` each step.

The box of Eq. (14) becomes the positive-cone rows x ≤ upper and −x ≤ −lower, one row per finite
bound (set up again if that pattern changes, which the scheme never does), so the multipliers of
the rows are those of the bounds. SCS keeps the previous solution and warm-starts from it
(``solve(warm_start=True)``). SCS cannot update P: a new W sets the workspace up again, handed
the previous x, y and s. Own clock: ``info`` setup_time + solve_time (ms; the setup only on
the first step).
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
    dict_keys,
    eps_abs_rel,
    finite_rows,
)

__all__ = ["BACKEND", "SCSNative"]


class SCSNative(NativeSolver):
    """Persistent SCS, warm-started from the previous solution (settings: SCS settings)."""

    defaults = MappingProxyType({"verbose": False})
    _prev = None  # the previous (x, y, s), for the warm arm

    def _import(self) -> None:
        import scs

        self._scs = scs

    _structure = staticmethod(finite_rows)

    def _b(self, qp: BoundQP) -> np.ndarray:
        return np.concatenate((qp.upper[self._hi], -qp.lower[self._lo], self._pad))

    def _setup(self, qp: BoundQP):
        import scipy.sparse as spa

        self._hi, self._lo = np.isfinite(qp.upper), np.isfinite(qp.lower)
        eye = spa.identity(qp.n, format="csr")
        # SCS needs at least one row: without a finite bound, the harmless row 0·x ≤ 1.
        self._pad = np.ones(0 if self._hi.any() or self._lo.any() else 1)
        pad = spa.csr_matrix((self._pad.size, qp.n))
        A = spa.vstack((eye[self._hi], -eye[self._lo], pad), format="csc")
        data = {"P": spa.triu(qp.W, format="csc"), "A": A, "b": self._b(qp), "c": qp.z}
        return self._scs.SCS(data, {"l": A.shape[0]}, **self.settings)

    def _update(self, qp: BoundQP) -> None:
        self._model.update(b=self._b(qp), c=qp.z)

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        if not fresh:  # the hot arm: SCS starts from its own previous x, y, s
            result = self._model.solve(warm_start=True)
        elif self._x is not None and self._prev is not None:  # the warm arm: handed over
            x, y, s = self._prev
            result = self._model.solve(warm_start=True, x=x, y=y, s=s)
        else:
            result = self._model.solve(warm_start=False)
        self._prev = None
        info = result["info"]
        own = 1e-3 * (info["solve_time"] + (info["setup_time"] if fresh else 0.0))
        if info["status_val"] != 1:  # 1: solved (2, solved inaccurate, is a failure)
            return (None, info["iter"], own, None)
        x, y = result["x"], result["y"]  # SCS hands back new arrays on every solve
        self._prev = (x, y, result["s"])
        return (x, info["iter"], own, partial(self._z_box_of, qp.n, y))

    def _z_box_of(self, n: int, y: np.ndarray) -> np.ndarray:
        """The box multipliers of the rows' y (read only when the residuals are)."""
        z_box = np.zeros(n)
        nhi = int(self._hi.sum())
        z_box[self._hi] += y[:nhi]
        z_box[self._lo] -= y[nhi : y.size - self._pad.size]
        return z_box


BACKEND = declare(
    Backend(
        "scs",
        Identity(
            native=SCSNative,
            native_what="scs.SCS set up once, update(b, c), warm-started from the previous x, y "
            "and s "
            "(set up again for a new W, which it cannot update, and handed them)",
        ),
        Options(
            eps_abs_rel,
            sparse=True,
            time_limit="time_limit_secs",
        ),
        AdapterStarts(
            qpsolvers=Starts(warm_primal=True),
            native=Starts(
                warm_primal=True,
                warm_dual=True,
                hot="KKT factorisation",
                updates="b, c (a new W: set up again)",
            ),
        ),
        Clocks(
            own="info setup_time + solve_time (ms)",
            qpsolvers=dict_keys("setup_time", "solve_time", scale=1e-3),
        ),
    )
)
