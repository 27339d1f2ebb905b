"""Independent validation of every answer, whatever the solver says of itself.

For an answer x to min ½ xᵀWx + zᵀx s.t. lower ≤ x ≤ upper, one compiled pass computes

- the bound violation max(0, lower − x, x − upper): the primal residual;
- the natural (KKT) residual ‖E(x)‖∞, E(x) = x − P_Ω[x − (Wx + z)] of Eq. (18), which is zero
  exactly at the optimum (Eq. 17);
- for diagonal W, the distance ‖x − x*‖∞ to the exact optimum x* = P_Ω[−W⁻¹z] (for W = I it
  equals ‖E(x)‖∞).

An answer solved at a preset of tolerance ε (:func:`statadj.presets.acceptance`) passes when the
violation is at most ε and both optimality measures are at most :data:`OPTIMALITY_SLACK` · ε ·
max(1, ‖z‖∞). The slack is there because every backend stops on its own (scaled) residuals, not on
the distance to x*; an interior-point answer whose duality gap is ε can still be √ε away from x*
at a degenerate vertex, and that is reported, not accepted.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from statadj.exceptions import SolverError, StatadjError
from statadj.presets import acceptance
from statadj.qp import BoundQP, QPResult, Solver

__all__ = ["residuals", "solve_checked", "validate", "OPTIMALITY_SLACK"]

#: Optimality measures may exceed ε by this factor (bound violation may not).
OPTIMALITY_SLACK = 10.0
_FLOAT64 = np.dtype(np.float64)


@njit(cache=True)
def residuals(W, z, lower, upper, x):
    """Bound violation, natural residual ‖E(x)‖∞ (Eq. 18), distance to x* and scale, in one pass.

    Returns ``(violation, kkt, distance, scale)``: ``distance`` is −1 when W is not diagonal (or
    has a non-positive diagonal entry); ``scale`` is max(1, ‖z‖∞). A non-finite entry of x gives
    inf for the three measures.
    """
    n = z.shape[0]
    violation = 0.0
    kkt = 0.0
    distance = 0.0
    scale = 1.0
    diagonal = True
    for i in range(n):
        xi = x[i]
        if xi - xi != 0.0:  # NaN or ±inf
            return np.inf, np.inf, np.inf, scale
        zi = z[i]
        g = zi
        for j in range(n):
            wij = W[i, j]
            g += wij * x[j]
            if j != i and wij != 0.0:
                diagonal = False
        lo = lower[i]
        up = upper[i]
        violation = max(violation, lo - xi, xi - up)
        kkt = max(kkt, abs(xi - min(max(xi - g, lo), up)))
        scale = max(scale, abs(zi))
        wii = W[i, i]
        if wii > 0.0:
            distance = max(distance, abs(xi - min(max(-zi / wii, lo), up)))
        else:
            diagonal = False
    return violation, kkt, distance if diagonal else -1.0, scale


def validate(
    qp: BoundQP, x: np.ndarray, eps: float, *, solver: str, step: int | None = None
) -> None:
    """Raise :class:`SolverError` unless ``x`` solves ``qp`` to tolerance ``eps`` (module doc).

    ``x`` must be a float64 array of shape (n,).
    """
    violation, kkt, distance, scale = residuals(qp.W, qp.z, qp.lower, qp.upper, x)
    limit = OPTIMALITY_SLACK * eps * scale
    if not (violation <= eps and kkt <= limit and distance <= limit):
        _invalid(qp, eps, limit, violation, kkt, distance, solver, step)


def _invalid(qp, eps, limit, violation, kkt, distance, solver, step) -> None:
    if not np.isfinite(violation):
        problem = "returned a non-finite x"
    elif violation > eps:
        problem = f"x violates its bounds by {violation:.3g} > {eps:.3g}"
    elif distance > limit:
        problem = f"distance to the exact optimum {distance:.3g} > {limit:.3g}"
    else:
        problem = f"KKT residual ‖E(x)‖∞ {kkt:.3g} > {limit:.3g}"
    raise SolverError(
        f"invalid answer: {problem}",
        solver=solver,
        step=step,
        qp=qp,
        status="invalid",
        violation=violation,
        kkt=kkt,
        distance=distance,
        tolerance=eps,
    )


def solve_checked(
    solver: Solver, qp: BoundQP, *, eps: float | None = None, step: int | None = None
) -> QPResult:
    """``solver.solve(qp)``, validated; raise :class:`SolverError` for anything but a valid answer.

    Parameters
    ----------
    solver : Solver
        Any solver; its ``preset`` sets the tolerance unless ``eps`` is given.
    qp : BoundQP
        The instance.
    eps : float, optional
        Tolerance ε of the checks (default: :func:`statadj.presets.acceptance` of
        ``solver.preset``).
    step : int, optional
        Control-step index, carried by the error.

    Raises
    ------
    SolverError
        The solver raised, reported a status other than SOLVED, returned no x or one of the wrong
        shape, or an x that fails :func:`validate`. statadj's own errors (an :class:`InputError`
        such as ``exact`` given a non-diagonal W) pass through unchanged.
    """
    name = solver.name
    if eps is None:
        eps = acceptance(solver.preset)
    try:
        result = solver.solve(qp)
    except StatadjError:
        raise
    except Exception as exc:  # a backend's own failure: any exception type
        raise SolverError(
            f"raised {type(exc).__name__}: {exc}", solver=name, step=step, qp=qp, status="raised"
        ) from exc
    if not result.success:
        raise SolverError(
            f"returned status {result.status.value!r}",
            solver=name,
            step=step,
            qp=qp,
            status=result.status.value,
        )
    x = result.x
    if type(x) is not np.ndarray or x.dtype != _FLOAT64 or x.shape != qp.z.shape:
        raise SolverError(
            f"returned x = {x!r}, not a float64 array of shape {qp.z.shape}",
            solver=name,
            step=step,
            qp=qp,
            status="no answer",
        )
    # validate(), inlined: this runs once per control step.
    violation, kkt, distance, scale = residuals(qp.W, qp.z, qp.lower, qp.upper, x)
    limit = OPTIMALITY_SLACK * eps * scale
    if not (violation <= eps and kkt <= limit and distance <= limit):
        _invalid(qp, eps, limit, violation, kkt, distance, name, step)
    return result
