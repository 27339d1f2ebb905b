"""Independent ε-KKT check of every answer x, whatever the solver says of itself.

One compiled pass ([`residuals`][statadj.qp.check.residuals]) measures the bound violation, the dual
residual and the complementarity gap of the best multipliers x admits, the natural residual ‖E(x)‖∞
of Eq. (18) and, for diagonal W, the distance to the exact optimum; x passes at ε when the violation
is ≤ ε and the dual residual and gap are ≤ [`OPTIMALITY_SLACK`][statadj.qp.check.OPTIMALITY_SLACK] ·
ε · max(1, ‖z‖∞). See docs/benchmark-method.md (*Validation: the answer check*).
"""

from __future__ import annotations

import weakref
from time import perf_counter
from typing import NamedTuple

import numpy as np

from statadj.compiled import compiled
from statadj.exceptions import InputError, SolverError, StatadjError
from statadj.qp.presets import acceptance
from statadj.qp.problem import BoundQP, QPResult, Solver

__all__ = [
    "HandOver",
    "check_answer",
    "Residuals",
    "measure",
    "residuals",
    "Timed",
    "solve_checked",
    "solve_timed",
    "validate",
    "OPTIMALITY_SLACK",
]

#: Optimality measures may exceed ε by this factor (bound violation may not).
OPTIMALITY_SLACK = 10.0
_FLOAT64 = np.dtype(np.float64)


@compiled(error_model="numpy")
def residuals(W, z, lower, upper, x, tol, verdict_only=False):
    """The measures of the module doc, in one pass, for the optimality tolerance ``tol``.

    W None is W = I, which skips the product Wx (the result is the same; None is a type to
    numba, so the identity is a kernel of its own); ``verdict_only`` skips the two measures that
    judge nothing (kkt is then 0, distance −1), for the engine's check of every step.

    Returns ``(violation, dual, gap, kkt, distance, limit)`` with ``limit`` = tol · max(1, ‖z‖∞),
    the bound that ``dual`` and ``gap`` are judged by; ``distance`` is −1 when W is not diagonal
    (or has a non-positive diagonal entry). A non-finite entry of x or of the gradient, or a NaN
    bound, gives inf for all measures. Unchecked shapes: [`validate`][statadj.qp.check.validate]
    checks them first.
    """
    n = z.shape[0]
    violation = dual = gap = kkt = distance = 0.0
    scale = 1.0
    for i in range(n):
        scale = max(scale, abs(z[i]))
    limit = tol * scale
    diagonal = True
    for i in range(n):
        xi = x[i]
        if xi - xi != 0.0:  # NaN or ±inf
            return np.inf, np.inf, np.inf, np.inf, np.inf, limit
        zi = z[i]
        g = zi
        if W is None:
            g += xi
        else:
            for j in range(n):
                wij = W[i, j]
                g += wij * x[j]
                if j != i and wij != 0.0:
                    diagonal = False
        lo = lower[i]
        up = upper[i]
        if g - g != 0.0 or lo != lo or up != up:  # a NaN bound or a non-finite gradient
            return np.inf, np.inf, np.inf, np.inf, np.inf, limit
        violation = max(violation, lo - xi, xi - up)
        if abs(g) > limit:
            slack = xi - lo if g > 0.0 else up - xi  # inf when that bound is missing
            if slack == np.inf:
                dual = max(dual, abs(g))
            else:
                gap += abs(g) * max(slack, 0.0)
        if verdict_only:
            diagonal = False
            continue
        kkt = max(kkt, abs(xi - min(max(xi - g, lo), up)))
        wii = 1.0 if W is None else W[i, i]
        if wii > 0.0:
            distance = max(distance, abs(xi - min(max(-zi / wii, lo), up)))
        else:
            diagonal = False
    return violation, dual, gap, kkt, distance if diagonal else -1.0, limit


class Residuals(NamedTuple):
    """The measures of an answer (module doc), as [`residuals`][statadj.qp.check.residuals] computes
    them.

    ``limit`` is the bound ``dual`` and ``gap`` are judged by; ``distance`` is −1 for a W that
    is not diagonal.
    """

    violation: float
    dual: float
    gap: float
    kkt: float
    distance: float
    limit: float

    def passes(self, eps: float) -> bool:
        """Whether the answer is an ε-KKT point: violation ≤ ε, dual and gap ≤ ``limit``."""
        return self.violation <= eps and self.dual <= self.limit and self.gap <= self.limit


def measure(qp: BoundQP, x: np.ndarray, eps: float) -> Residuals:
    """The [`Residuals`][statadj.qp.check.Residuals] of ``x`` for ``qp`` at tolerance ``eps``
    (slack: OPTIMALITY_SLACK)."""
    n = qp.z.shape[0]
    if qp.W.shape != (n, n) or qp.lower.shape != (n,) or qp.upper.shape != (n,):
        raise InputError("malformed BoundQP: call qp.check() to see what is wrong")
    return Residuals(*residuals(qp.W, qp.z, qp.lower, qp.upper, x, OPTIMALITY_SLACK * eps))


def validate(
    qp: BoundQP, x: np.ndarray, eps: float, *, solver: str, step: int | None = None
) -> None:
    """Raise [`SolverError`][statadj.exceptions.SolverError] unless ``x`` solves ``qp`` to tolerance
    ``eps`` (module doc).

    ``x`` must be a float64 array of shape (n,); a malformed ``qp`` raises
    [`InputError`][statadj.exceptions.InputError].
    """
    found = measure(qp, x, eps)
    if not found.passes(eps):
        _invalid(qp, eps, found, solver, step)


def _invalid(qp: BoundQP, eps: float, found: Residuals, solver: str, step: int | None) -> None:
    if not np.isfinite(found.violation):
        problem = "returned a non-finite x"
    elif found.violation > eps:
        problem = f"x violates its bounds by {found.violation:.3g} > {eps:.3g}"
    elif found.dual > found.limit:
        problem = (
            f"dual residual {found.dual:.3g} > {found.limit:.3g} (a gradient no bound can balance)"
        )
    else:
        problem = f"complementarity gap {found.gap:.3g} > {found.limit:.3g}"
    if found.distance >= 0.0:
        problem += f"; distance to the exact optimum {found.distance:.3g}"
    raise SolverError(
        f"invalid answer: {problem}",
        solver=solver,
        step=step,
        qp=qp,
        status="invalid",
        **found._asdict(),
        tolerance=eps,
    )


class HandOver:
    """What a solver is handed: its own copy of each QP, never the instance the check judges.

    A solver that writes into the arrays it is given (say, zeroing the bounds and z, then
    returning 0) changes its copy only, and the check still judges the engine's instance. The
    copies stay writeable: the Cython bindings of daqp and quadprog refuse read-only buffers. W
    is copied once while the engine hands the same W object (a constant W), so a backend that
    keeps its factorisation while W is the same object (``qp.W is`` the previous one) still
    does; a solver that writes into that copy only spoils its own later answers, which the
    check then refuses.
    """

    __slots__ = ("_W", "_copy", "__weakref__")

    def __init__(self) -> None:
        self._W: np.ndarray | None = None
        self._copy: np.ndarray | None = None

    def __call__(self, qp: BoundQP) -> BoundQP:
        if qp.W is not self._W:
            self._W, self._copy = qp.W, np.array(qp.W, dtype=np.float64)
        # BoundQP(...) without its frozen __init__'s four object.__setattr__ calls: runs every step.
        handed = object.__new__(BoundQP)
        handed.__dict__.update(
            W=self._copy, z=qp.z.copy(), lower=qp.lower.copy(), upper=qp.upper.copy()
        )
        return handed


#: Each solver's [`HandOver`][statadj.qp.check.HandOver]: a copy of W per solver, never shared
#: between two solvers.
_HANDOVERS: weakref.WeakKeyDictionary[Solver, HandOver] = weakref.WeakKeyDictionary()


def _hand_over(solver: Solver, qp: BoundQP) -> BoundQP:
    try:
        hand = _HANDOVERS.get(solver)
        if hand is None:
            hand = _HANDOVERS[solver] = HandOver()
    except TypeError:  # a solver that cannot be a weak key (unhashable): a fresh copy of all
        hand = HandOver()
    return hand(qp)


class Timed(NamedTuple):
    """A checked answer and the outside clock of its call.

    Attributes
    ----------
    result : QPResult
        The solver's answer, checked ([`solve_checked`][statadj.qp.check.solve_checked]).
    seconds : float
        ``perf_counter`` immediately before and after ``solver.solve(qp)``, s: the same boundary
        for every solver (the hand-over copy and the checks outside it).
    """

    result: QPResult
    seconds: float


def solve_checked(
    solver: Solver, qp: BoundQP, *, eps: float | None = None, step: int | None = None
) -> QPResult:
    """``solver.solve`` of a copy of ``qp``, validated against ``qp`` itself; raise
    [`SolverError`][statadj.exceptions.SolverError] for anything but a valid answer
    ([`solve_timed`][statadj.qp.check.solve_timed] without its
    clock; the parameters and errors are its).
    """
    return solve_timed(solver, qp, eps=eps, step=step).result


def solve_timed(
    solver: Solver, qp: BoundQP, *, eps: float | None = None, step: int | None = None
) -> Timed:
    """``solver.solve`` of a copy of ``qp``, timed from outside and validated against ``qp``
    itself; raise [`SolverError`][statadj.exceptions.SolverError] for anything but a valid answer.

    The solver is handed its own copy of the instance ([`HandOver`][statadj.qp.check.HandOver]), so
    whatever it writes into the arrays it is given, its answer is judged against the QP the engine
    posed.

    Parameters
    ----------
    solver : Solver
        Any solver; its ``preset`` sets the tolerance unless ``eps`` is given.
    qp : BoundQP
        The instance.
    eps : float, optional
        Tolerance ε of the checks (default:
        [`statadj.qp.presets.acceptance`][statadj.qp.presets.acceptance] of ``solver.preset``).
    step : int, optional
        Control-step index, carried by the error.

    Raises
    ------
    SolverError
        The solver raised, returned something other than a
        [`QPResult`][statadj.qp.problem.QPResult], reported a status other than SOLVED or a time
        that is negative or not finite
        ([`QPResult.bad_times`][statadj.qp.problem.QPResult.bad_times]), returned no x or one of the
        wrong shape, or an x that fails [`validate`][statadj.qp.check.validate]. statadj's own
        errors (an [`InputError`][statadj.exceptions.InputError] such as ``exact`` given a W that is
        not symmetric positive definite) pass through unchanged.
    """
    name = solver.name
    if eps is None:
        eps = acceptance(solver.preset)
    handed = _hand_over(solver, qp)
    try:
        t0 = perf_counter()
        result = solver.solve(handed)
        seconds = perf_counter() - t0
    except StatadjError:
        raise
    except Exception as exc:  # a backend's own failure: any exception type
        raise SolverError(
            f"raised {type(exc).__name__}: {exc}", solver=name, step=step, qp=qp, status="raised"
        ) from exc
    return Timed(check_answer(result, qp, eps, solver=name, step=step), seconds)


def check_answer(
    result: object, qp: BoundQP, eps: float, *, solver: str, step: int | None = None
) -> QPResult:
    """``result`` if it is a valid answer to ``qp`` at tolerance ``eps``; raise
    [`SolverError`][statadj.exceptions.SolverError] otherwise.

    [`solve_timed`][statadj.qp.check.solve_timed]'s checks of what a solver returned, for a
    caller that times the calls of a whole pass first and checks the answers after it (the
    benchmark's replay): a [`QPResult`][statadj.qp.problem.QPResult] with status SOLVED, no
    reported time negative or not finite, a float64 x of ``qp``'s shape that passes
    [`validate`][statadj.qp.check.validate]. ``solver`` names the solver in the error.
    """
    if not isinstance(result, QPResult):
        raise SolverError(
            f"returned {type(result).__name__}, not a QPResult",
            solver=solver,
            step=step,
            qp=qp,
            status="no answer",
        )
    if not result.success:
        raise SolverError(
            f"returned status {result.status.value!r}",
            solver=solver,
            step=step,
            qp=qp,
            status=result.status.value,
        )
    problem = result.bad_times()
    if problem is not None:
        raise SolverError(problem, solver=solver, step=step, qp=qp, status="bad time")
    x = result.x
    if type(x) is not np.ndarray or x.dtype != _FLOAT64 or x.shape != qp.z.shape:
        raise SolverError(
            f"returned x = {x!r}, not a float64 array of shape {qp.z.shape}",
            solver=solver,
            step=step,
            qp=qp,
            status="no answer",
        )
    validate(qp, x, eps, solver=solver, step=step)
    return result
