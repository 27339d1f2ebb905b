"""The base class of the native adapters: set up once, update per step, solve, own clock.

A subclass names its row of :data:`statadj.solvers.backends.BACKENDS` (``backend``) and fills in
:meth:`NativeSolver._setup`, :meth:`_update` (z and the bounds; W is fixed) and :meth:`_solve` (an
:class:`Answer`); the base class sets up again on a new W array or :meth:`_structure`, times the
call, keeps the warm start and turns the multipliers into qpsolvers' residuals. See README,
*How each part works: Solvers and adapters*.
"""

from __future__ import annotations

import math
import time
from abc import abstractmethod
from typing import NamedTuple

import numpy as np

from statadj.qp.problem import BoundQP, QPResult, Solver, Status
from statadj.solvers.backends import BACKENDS, STEP_TIME_LIMIT, backend_options
from statadj.solvers.own_residuals import own_residuals

__all__ = ["Answer", "NativeSolver", "finite_rows"]


class Answer(NamedTuple):
    """What one backend solve gave.

    Attributes
    ----------
    x : ndarray, shape (n,), or None
        The solution, or None when the backend reports failure.
    iterations : int
        Iterations it reports (0 when none).
    backend_time : float
        Its own clock for this call (setup or update, and solve), s; NaN when it keeps none.
    z_box : ndarray, shape (n,), or None
        Its box multipliers in qpsolvers' convention (W x + z + z_box = 0 at the optimum,
        z_box > 0 on an active upper bound, < 0 on a lower one); None when it returns none.
    """

    x: np.ndarray | None
    iterations: int
    backend_time: float
    z_box: np.ndarray | None = None


class NativeSolver(Solver):
    """A backend driven through its own API: one model, set up once and updated every step.

    Parameters
    ----------
    preset : str
        Accuracy preset (:mod:`statadj.qp.presets`), mapped to the backend's own tolerance options.
    **settings
        Further backend settings; they override the preset's, the per-step time limit
        (:data:`~statadj.solvers.backends.STEP_TIME_LIMIT`, where the backend offers one) and the
        adapter's defaults.
    """

    #: The row of :data:`~statadj.solvers.backends.BACKENDS` this adapter drives.
    backend: str
    #: Settings the adapter starts from (before the time limit, the preset and the caller's).
    defaults: dict = {}

    def __init__(self, preset: str = "default", **settings) -> None:
        row = BACKENDS[self.backend]
        self.warm_starts = row.native_warm
        limit = row.time_limit_options(STEP_TIME_LIMIT)
        self.preset = preset
        self.settings = {
            **self.defaults,
            **limit,
            **backend_options(self.backend, preset),
            **settings,
        }
        self._import()
        self.reset()

    def reset(self) -> None:
        self._model = None
        self._W: np.ndarray | None = None
        self._key = None
        self._x: np.ndarray | None = None  # previous solution: the warm start

    @abstractmethod
    def _import(self) -> None:
        """Import the backend (on construction, so a missing one fails early)."""

    def _structure(self, qp: BoundQP) -> object:
        """What, besides W, fixes the model's shape; a change means a new setup."""
        return qp.n

    @abstractmethod
    def _setup(self, qp: BoundQP) -> object:
        """Build and return the backend's model for ``qp``."""

    @abstractmethod
    def _update(self, qp: BoundQP) -> None:
        """Hand the model ``qp``'s z and bounds (W and the structure are unchanged)."""

    @abstractmethod
    def _solve(self, qp: BoundQP, fresh: bool) -> Answer:
        """Solve the model as set up or updated for ``qp``; ``fresh`` after a setup."""

    def solve(self, qp: BoundQP) -> QPResult:
        t0 = time.perf_counter()
        key = self._structure(qp)
        fresh = self._model is None or qp.W is not self._W or key != self._key
        if fresh:
            self._model = self._setup(qp)
            self._W, self._key, self._x = qp.W, key, None
        else:
            self._update(qp)
        answer = self._solve(qp, fresh)
        elapsed = time.perf_counter() - t0
        if answer.x is None:
            self._x = None
            return QPResult(
                np.full(qp.n, np.nan),
                answer.iterations,
                Status.FAILED,
                elapsed,
                backend_time=answer.backend_time,
            )
        x = np.array(answer.x, dtype=np.float64).reshape(qp.n)
        self._x = x.copy()  # the caller may write into the x it is given
        primal = dual = gap = math.nan
        if answer.z_box is not None:
            primal, dual, gap = own_residuals(qp, x, answer.z_box)
        return QPResult(
            x,
            answer.iterations,
            Status.SOLVED,
            elapsed,
            backend_time=answer.backend_time,
            primal_residual=primal,
            dual_residual=dual,
            duality_gap=gap,
        )


def finite_rows(qp: BoundQP) -> tuple[bytes, bytes]:
    """The finite-bound pattern (upper, lower) of ``qp``: the structure of a row-per-bound model."""
    return np.isfinite(qp.upper).tobytes(), np.isfinite(qp.lower).tobytes()
