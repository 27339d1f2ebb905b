"""Every qpsolvers backend behind the common interface: one thin adapter.

Each step builds ``qpsolvers.Problem(W, z, lb=lower, ub=upper)`` (or, for a backend that cannot
take a box-only problem, its finite bounds as ``G x ≤ h``) and calls ``solve_problem`` (set up
from scratch each call); options, warm start and W's matrix type (converted once per W array)
come from the backend's module
([`statadj.solvers.backends.BACKENDS`][statadj.solvers.backends.BACKENDS]). Each answer carries
three clocks and the residuals of the backend's own multipliers; qpsolvers is imported on first use.
See docs/solvers/index.md and docs/benchmark-method.md (*Timing: three clocks*).
"""

from __future__ import annotations

import math
import time
from functools import partial

import numpy as np

from statadj.exceptions import InputError
from statadj.qp.problem import BoundQP, QPResult, Solver, Status
from statadj.solvers.backends import (
    BACKENDS,
    STEP_TIME_LIMIT,
    backend_options,
    check_start,
    qpsolvers_clock,
    qpsolvers_iterations,
)
from statadj.solvers.backends.result import adapter_result

__all__ = ["QpsolversSolver"]


class QpsolversSolver(Solver):
    """One qpsolvers backend, called through ``qpsolvers.solve_problem`` every step.

    Parameters
    ----------
    backend : str
        The backend's qpsolvers name (``"daqp"``, ``"osqp"``, …); also the registry name.
    preset : str
        Accuracy preset ([`statadj.qp.presets`][statadj.qp.presets]), mapped to the backend's own
        tolerance options.
    start : str, optional
        ``warm`` (the previous x as ``initvals``; the default where qpsolvers forwards them) or
        ``cold`` (no ``initvals``; the only arm of the other backends).
    **options
        Further backend options, forwarded to ``solve_problem``; they override the preset's.
    """

    name = "qpsolvers"

    def __init__(
        self, backend: str, preset: str = "default", start: str | None = None, **options
    ) -> None:
        import qpsolvers

        if backend not in qpsolvers.available_solvers:
            raise InputError(
                f"qpsolvers backend {backend!r} is not available; available: "
                f"{', '.join(qpsolvers.available_solvers)}"
            )
        self._qpsolvers = qpsolvers
        self.name = backend  # one class, many registry names
        row = BACKENDS.get(backend)  # None for a backend qpsolvers found beyond the modules
        if row is not None and row.identity.prepare is not None:
            row.identity.prepare()
        arms = row.starts.qpsolvers.arms if row is not None else ("cold",)
        self.start = check_start(backend, start, arms)
        self.warm_starts = self.start == "warm"
        self._sparse = row is not None and row.options.sparse
        self._as_g = row is not None and row.options.box_as_inequalities
        self.preset = preset
        self.options = {
            **(row.options.qpsolvers if row else {}),
            **(row.options.time_limit_options(STEP_TIME_LIMIT) if row else {}),
            **backend_options(backend, preset),
            **options,
        }
        self._W: np.ndarray | None = None  # the W that _P was converted from
        self._P = None
        self._x: np.ndarray | None = None
        #: Whether the backend gave an iteration count in its extras (None before a solve): a
        #: backend that gives none has its bench.csv iterations blank, not 0.
        self.reports_iterations: bool | None = None

    def reset(self) -> None:
        self._x = None

    def _matrix(self, W: np.ndarray):
        if W is not self._W:
            if self._sparse:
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
        if self._as_g:
            G, h = _box_rows(qp)
            if self._sparse:
                import scipy.sparse as spa

                G = spa.csc_matrix(G)
            problem = qps.Problem(self._matrix(qp.W), qp.z, G, h)
        else:
            problem = qps.Problem(self._matrix(qp.W), qp.z, lb=qp.lower, ub=qp.upper)
        solution = qps.solve_problem(problem, self.name, initvals=initvals, **self.options)
        elapsed = time.perf_counter() - t0
        clocks = {
            "backend_time": qpsolvers_clock(self.name, solution.extras),
            "build_time": _seconds(solution.build_time),
            "backend_solve_time": _seconds(solution.solve_time),
        }
        x = solution.x
        count = _iterations(self.name, solution.extras)
        self.reports_iterations = bool(self.reports_iterations) or count is not None
        iterations = count or 0
        if not solution.found or x is None:
            self._x = None
            return adapter_result(
                np.full(qp.n, np.nan), iterations, Status.FAILED, elapsed, **clocks
            )
        x = np.asarray(x, dtype=np.float64).reshape(qp.n)
        self._x = kept = x.copy()  # the caller may write into the x it is given
        z_box = partial(_z_box_of_rows, qp, solution.z) if self._as_g else solution.z_box
        # The own residuals are computed when first read, outside the caller's clock.
        return adapter_result(x, iterations, Status.SOLVED, elapsed, (qp, kept, z_box), **clocks)


#: Where qpsolvers' interfaces put the backend's iteration count in ``Solution.extras`` (measured
#: with qpsolvers 4.13.0), for the backends whose module declares no reader: ``iterations``
#: (cvxopt, kvxopt; quadprog's is [iterations, deleted constraints]), ``iter`` (ecos, scs),
#: ``num_iterations`` (pyqpmad), ``iter_num`` (jaxopt_osqp), ``info["iterations"]`` (qpax).
#: clarabel, daqp, gurobi, highs and qtqp put none there.
_COUNT_KEYS = ("iterations", "iter", "num_iterations", "iter_num")


def _iterations(backend: str, extras) -> int | None:
    """The iteration count the backend reported through qpsolvers, None when it gave none: the
    reader its module declares ([`BACKENDS`][statadj.solvers.backends.BACKENDS]), else
    ``_COUNT_KEYS`` in ``extras`` or its ``info`` dict."""
    row = BACKENDS.get(backend)
    if row is not None and row.clocks.iterations is not None:
        return qpsolvers_iterations(backend, extras)
    if not isinstance(extras, dict):
        return None
    info = extras.get("info")
    for where in (extras, info if isinstance(info, dict) else {}):
        # Only the keys present: this runs every step, and a conversion costs microseconds.
        for key in (k for k in _COUNT_KEYS if k in where):
            try:
                value = np.ravel(np.asarray(where[key], dtype=np.float64))
            except (TypeError, ValueError):  # a key of that name holding something else
                continue
            if value.size and math.isfinite(value[0]):
                return int(value[0])
    return None


def _box_rows(qp: BoundQP) -> tuple[np.ndarray, np.ndarray]:
    """The finite bounds as G x ≤ h: x ≤ upper rows, then −x ≤ −lower rows."""
    hi, lo = np.isfinite(qp.upper), np.isfinite(qp.lower)
    eye = np.eye(qp.n)
    return np.vstack((eye[hi], -eye[lo])), np.concatenate((qp.upper[hi], -qp.lower[lo]))


def _z_box_of_rows(qp: BoundQP, z) -> np.ndarray | None:
    """The box multipliers (qpsolvers' convention) from the multipliers of ``_box_rows``."""
    hi, lo = np.isfinite(qp.upper), np.isfinite(qp.lower)
    if z is None or np.size(z) != hi.sum() + lo.sum():
        return None
    z = np.asarray(z, dtype=np.float64).reshape(-1)
    z_box = np.zeros(qp.n)
    z_box[hi] += z[: hi.sum()]
    z_box[lo] -= z[hi.sum() :]
    return z_box


def _seconds(value) -> float:
    return math.nan if value is None else float(value)
