"""Every qpsolvers backend behind the common interface: one thin adapter.

Each step builds ``qpsolvers.Problem(W, z, lb=lower, ub=upper)`` (the box of Eq. 14 as bounds, no
linear constraints) and calls ``qpsolvers.solve_problem``: the backend sets the problem up from
scratch on every call, which is what the native persistent adapters (``*.native``) avoid. Backends
that use a primal warm start get the previous step's x as ``initvals``; the others are not given
one, since qpsolvers would warn that it is ignored. W is handed over in the matrix type the backend
works with, converted once per W array (the scheme passes the same one every step), so that
qpsolvers converts (and warns) nothing. qpsolvers is imported on first use, so that
``import statadj`` works without the ``backends`` extra.
"""

from __future__ import annotations

import time

import numpy as np

from statadj.exceptions import InputError
from statadj.presets import backend_options
from statadj.qp import BoundQP, QPResult, Solver, Status

__all__ = ["QpsolversSolver", "BACKENDS", "WARM_STARTED", "SPARSE"]

#: qpsolvers backend name → (distribution that provides it, module it imports).
BACKENDS: dict[str, tuple[str, str]] = {
    "clarabel": ("clarabel", "clarabel"),
    "cvxopt": ("cvxopt", "cvxopt"),
    "daqp": ("daqp", "daqp"),
    "ecos": ("ecos", "ecos"),
    "highs": ("highspy", "highspy"),
    "osqp": ("osqp", "osqp"),
    "piqp": ("piqp", "piqp"),
    "proxqp": ("proxsuite", "proxsuite"),
    "qpalm": ("qpalm", "qpalm"),
    "quadprog": ("quadprog", "quadprog"),
    "scs": ("scs", "scs"),
}
#: Backends whose qpsolvers wrapper passes ``initvals`` on as a primal warm start.
WARM_STARTED = frozenset({"cvxopt", "daqp", "osqp", "proxqp", "qpalm", "scs"})
#: Backends that take P as a scipy CSC matrix (qpsolvers would convert a dense one, warning).
SPARSE = frozenset({"clarabel", "highs", "osqp", "qpalm", "scs"})


class QpsolversSolver(Solver):
    """One qpsolvers backend, called through ``qpsolvers.solve_problem`` every step.

    Parameters
    ----------
    backend : str
        The backend's qpsolvers name (``"daqp"``, ``"osqp"``, …); also the registry name.
    preset : str
        Accuracy preset (:mod:`statadj.presets`), mapped to the backend's own tolerance options.
    **options
        Further backend options, forwarded to ``solve_problem``; they override the preset's.
    """

    name = "qpsolvers"

    def __init__(self, backend: str, preset: str = "default", **options) -> None:
        import qpsolvers

        if backend not in qpsolvers.available_solvers:
            raise InputError(
                f"qpsolvers backend {backend!r} is not available; available: "
                f"{', '.join(qpsolvers.available_solvers)}"
            )
        self._qpsolvers = qpsolvers
        self.name = backend  # one class, many registry names
        self.warm_starts = backend in WARM_STARTED
        self.preset = preset
        self.options = {**backend_options(backend, preset), **options}
        if backend == "osqp":
            # osqp >= 1.0 warns on every call unless told how to report a failure.
            self.options.setdefault("raise_error", False)
        self._W: np.ndarray | None = None  # the W that _P was converted from
        self._P = None
        self._x: np.ndarray | None = None

    def reset(self) -> None:
        self._x = None

    def _matrix(self, W: np.ndarray):
        if W is not self._W:
            if self.name in SPARSE:
                import scipy.sparse as spa

                self._P = spa.csc_matrix(W)
            else:
                self._P = W
            self._W = W
        return self._P

    def solve(self, qp: BoundQP) -> QPResult:
        qps = self._qpsolvers
        x0 = self._x
        initvals = x0 if self.warm_starts and x0 is not None and x0.shape == qp.z.shape else None
        # Timed from the Problem on, as the native adapters time their update(): the per-step
        # rebuild is part of what going through qpsolvers costs.
        t0 = time.perf_counter()
        problem = qps.Problem(self._matrix(qp.W), qp.z, lb=qp.lower, ub=qp.upper)
        solution = qps.solve_problem(problem, self.name, initvals=initvals, **self.options)
        elapsed = time.perf_counter() - t0
        x = solution.x
        if not solution.found or x is None:
            self._x = None
            return QPResult(np.full(qp.n, np.nan), 0, Status.FAILED, elapsed)
        x = np.asarray(x, dtype=np.float64).reshape(qp.n)
        self._x = x.copy()  # the caller may write into the x it is given
        return QPResult(x, 0, Status.SOLVED, elapsed)
