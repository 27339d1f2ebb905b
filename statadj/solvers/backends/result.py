"""The lean result of an adapter: an
[`AdapterResult`][statadj.solvers.backends.result.AdapterResult], whose own residuals are computed
on their first read, and the two ways to build one.

[`NativeSolver.solve`][statadj.solvers.backends.base.NativeSolver.solve] builds its results with
[`new_result`][statadj.solvers.backends.result.new_result] (and, on the path every step takes, the
same work inline); an adapter outside the backend modules (the qpsolvers one) calls
[`adapter_result`][statadj.solvers.backends.result.adapter_result].
"""

from __future__ import annotations

import math

import numpy as np

from statadj.qp.problem import QPResult, Status
from statadj.solvers.own_residuals import own_residuals

__all__ = ["AdapterResult", "adapter_result", "new_result"]


class _Residual:
    """One of an [`AdapterResult`][statadj.solvers.backends.result.AdapterResult]'s own residuals,
    all three computed on the first read."""

    __slots__ = ("index",)

    def __init__(self, index: int) -> None:
        self.index = index

    def __get__(self, result, owner=None):
        if result is None:
            return math.nan
        values = result.__dict__
        source = values.pop("_residuals_of", None)
        primal = dual = gap = math.nan
        if source is not None:
            qp, x, z_box = source
            z_box = z_box() if callable(z_box) else z_box
            if z_box is not None:
                primal, dual, gap = own_residuals(qp, x, np.asarray(z_box, dtype=np.float64))
        values.update(primal_residual=primal, dual_residual=dual, duality_gap=gap)
        return (primal, dual, gap)[self.index]


class AdapterResult(QPResult):
    """An adapter's [`QPResult`][statadj.qp.problem.QPResult]: its own residuals computed when first
    read.

    ``primal_residual``, ``dual_residual`` and ``duality_gap``
    ([`own_residuals`][statadj.solvers.own_residuals.own_residuals] of the
    answer's x and the backend's box multipliers) are computed on the first read of any of them,
    outside the call, so a caller that never reads them never pays for them. The multipliers are
    the adapter's own copy (`NativeSolver._solve` hands over arrays the backend does not
    write into again), x the answer's x, which the adapter never writes into: the residuals are
    those of ``x`` as it is when they are first read.
    """

    primal_residual = _Residual(0)  # type: ignore[assignment]
    dual_residual = _Residual(1)  # type: ignore[assignment]
    duality_gap = _Residual(2)  # type: ignore[assignment]


def new_result(x, iterations, status, backend_time) -> AdapterResult:
    """A [`AdapterResult`][statadj.solvers.backends.result.AdapterResult] without the frozen
    dataclass's per-field ``object.__setattr__``
    (ten of them, on every step); the fields left out keep their class defaults (NaN), and
    [`NativeSolver.solve`][statadj.solvers.backends.base.NativeSolver.solve] adds ``solve_time``."""
    result = object.__new__(AdapterResult)
    fields = result.__dict__
    fields["x"] = x
    fields["iterations"] = iterations
    fields["status"] = status
    fields["backend_time"] = backend_time
    return result


def adapter_result(
    x: np.ndarray,
    iterations: int,
    status: Status,
    solve_time: float,
    residuals_of: tuple | None = None,
    **clocks: float,
) -> AdapterResult:
    """An [`AdapterResult`][statadj.solvers.backends.result.AdapterResult] for an adapter outside
    the backend modules (the qpsolvers one).

    ``residuals_of`` is ``(qp, x, z_box)``: the QP, an x nobody writes into and the backend's
    box multipliers (an array, a function of no argument returning one or None), read when the
    residuals first are; None: no multipliers. ``clocks``: ``backend_time``, ``build_time``,
    ``backend_solve_time``.
    """
    result = new_result(x, iterations, status, clocks.pop("backend_time", math.nan))
    result.__dict__.update(clocks, solve_time=solve_time)
    if residuals_of is not None:
        result.__dict__["_residuals_of"] = residuals_of
    return result
