"""The paper's native solver: the E47 projection iteration, Eqs. (18)–(21).

For the box Ω = {x− ≤ x ≤ x+} and the residual E(x) = x − P_Ω[x − (Wx + z)] (Eq. 18), each
iteration takes the direction g = WᵀE + (Wx + z) (Eq. 19), the step ρ = ‖E‖² / ‖(Wᵀ + I)E‖²
(Eq. 21) and sets x ← P_Ω[x − ρg] (Eq. 20). It converges globally and linearly for any symmetric
positive-definite W (Lemma, Eq. 22).

Three compiled kernels share one signature, ``kernel(W, z, lower, upper, x, tol, max_iter,
scratch) -> (iterations, converged)``, and allocate nothing: ``scratch``
([`e47_scratch`][statadj.solvers.e47.e47_scratch]) is the caller's.
[`e47_identity`][statadj.solvers.e47.e47_identity] is W = I (W unread),
[`e47_prescaled`][statadj.solvers.e47.e47_prescaled] a W whose Jacobi scaling
[`jacobi_scale`][statadj.solvers.e47.jacobi_scale] already put in ``scratch``,
[`e47_kernel`][statadj.solvers.e47.e47_kernel] any SPD W (scaling, then
[`e47_prescaled`][statadj.solvers.e47.e47_prescaled]).
[`engine_kernel`][statadj.solvers.e47.engine_kernel] says which one the engine runs for a W, with
its scratch ready.
"""

from __future__ import annotations

from collections.abc import Callable
from time import perf_counter

import numpy as np
from numba import njit

from statadj.compiled import compiled
from statadj.exceptions import InputError
from statadj.qp.presets import PRESETS, check_preset
from statadj.qp.problem import BoundQP, EngineSettings, QPResult, Solver, Status
from statadj.solvers.backends.facts import check_start
from statadj.validation import count, positive

__all__ = [
    "E47Solver",
    "e47_kernel",
    "e47_prescaled",
    "e47_identity",
    "e47_scratch",
    "jacobi_scale",
    "engine_kernel",
    "DEFAULT_TOL",
    "DEFAULT_MAX_ITER",
]

#: Default stopping tolerance on ‖E(x)‖₂. For W = I, ‖E(x)‖₂ = ‖x − x*‖₂, so this is the distance
#: to the exact optimum, rad/s; 1e-10 keeps the solver's error far below what a run accumulates.
DEFAULT_TOL = 1e-10
#: Default iteration cap; reaching it is a reported failure (Status.MAX_ITER). W = I needs tens;
#: an ill-conditioned W (an arm's inertia) thousands per step.
DEFAULT_MAX_ITER = 100_000
#: The rows of a scratch (n + 6, n) after its first n, which hold the scaled W' = DWD: D's
#: diagonal, the scaled z' = Dz and box D⁻¹x±, r = W'y + z' and E(y) (Eq. 18).
D, ZS, LO, HI, R, E = range(6)
#: Rows of a scratch beyond n.
EXTRA = 6


def e47_scratch(n: int) -> np.ndarray:
    """Scratch for the kernels at n unknowns: shape (n + [`EXTRA`][statadj.solvers.e47.EXTRA], n),
    float64 (module doc)."""
    return np.zeros((n + EXTRA, n))


@compiled(error_model="numpy")
def jacobi_scale(W, scratch):
    """D = diag(W)^(−1/2) and W' = DWD into ``scratch``
    ([`e47_scratch`][statadj.solvers.e47.e47_scratch]), for W (n, n)."""
    n = W.shape[0]
    d = scratch[n + D]
    for i in range(n):
        d[i] = 1.0 / np.sqrt(W[i, i])
    for i in range(n):
        for j in range(n):
            scratch[i, j] = d[i] * W[i, j] * d[j]


@compiled(error_model="numpy")
def e47_kernel(W, z, lower, upper, x, tol, max_iter, scratch):
    """Run Eqs. (18)–(21) from ``x`` (updated in place) until ‖E‖₂ ≤ tol; any SPD W.

    The iteration runs on the Jacobi-scaled QP, x = D y with D = diag(W)^(−1/2): W' = DWD (unit
    diagonal), z' = Dz and the box y ∈ [D⁻¹x−, D⁻¹x+], still a box, so Eqs. (18)–(21) apply as
    printed and the optimum is the same. The Lemma's linear rate (Eq. 22) depends on W's
    conditioning, which the scaling often improves by orders of magnitude (joint-space inertias:
    the MDPR's M(θ) from cond 1e4 to 1e3, a Panda's from 3e2 to 14). For W = I (and any unit
    diagonal) D = I and every scaling operation is exact: the printed iteration bit for bit.

    Returns ``(iterations, converged)``; ``iterations`` counts the updates of Eq. (20), and tol
    applies to the scaled residual. ``x`` is first projected onto Ω, and the answer is clipped to
    Ω, so it lies inside its bounds exactly. ``scratch`` is
    [`e47_scratch`][statadj.solvers.e47.e47_scratch] (n), overwritten. Unchecked, as compiled code
    is: W (n, n) and z, lower, upper, x (n,) must agree, which
    [`E47Solver`][statadj.solvers.e47.E47Solver] checks before calling it.
    """
    jacobi_scale(W, scratch)
    return e47_prescaled(W, z, lower, upper, x, tol, max_iter, scratch)


@compiled(error_model="numpy")
def e47_prescaled(W, z, lower, upper, x, tol, max_iter, scratch):
    """[`e47_kernel`][statadj.solvers.e47.e47_kernel] after
    [`jacobi_scale`][statadj.solvers.e47.jacobi_scale] (W, scratch): W is not read again.

    For a W that several solves share (a constant weight), scaled once.
    """
    n = z.shape[0]
    d, zs, lo, up = scratch[n + D], scratch[n + ZS], scratch[n + LO], scratch[n + HI]
    for i in range(n):
        zs[i] = d[i] * z[i]
        lo[i] = lower[i] / d[i]
        up[i] = upper[i] / d[i]
        # Start inside Ω: a warm start from the previous box may lie outside this one, and would
        # be returned as it is if already within tol; every later iterate is in Ω by Eq. (20).
        x[i] = min(max(x[i] / d[i], lo[i]), up[i])
    r, e = scratch[n + R], scratch[n + E]
    k, converged = _e47_loop(scratch[:n], zs, lo, up, x, tol, max_iter, r, e)
    for i in range(n):
        x[i] = min(max(d[i] * x[i], lower[i]), upper[i])
    return k, converged


@compiled(error_model="numpy")
def _e47_loop(W, z, lower, upper, x, tol, max_iter, r, e):
    """Eqs. (18)–(21) as printed, from x ∈ Ω, until ‖E(x)‖₂ ≤ tol or max_iter updates.

    ``r`` (W x + z, then g) and ``e`` (E(x), Eq. 18) are scratch (n,).
    """
    n = z.shape[0]
    tol2 = tol * tol
    for k in range(max_iter + 1):
        for i in range(n):
            acc = z[i]
            for j in range(n):
                acc += W[i, j] * x[j]
            r[i] = acc
        ee = _residual(x, r, lower, upper, e)
        if ee <= tol2 or k == max_iter:
            return k, ee <= tol2
        # (Wᵀ + I)E, whose squared norm is the denominator of ρ, Eq. (21); WᵀE + r is g, Eq. (19).
        dd = 0.0
        for i in range(n):
            acc = e[i]
            for j in range(n):
                acc += W[j, i] * e[j]
            dd += acc * acc
            r[i] += acc - e[i]  # r becomes g = WᵀE + (Wx + z)
        _project(x, ee / dd, r, lower, upper)
    return max_iter, False


@compiled(error_model="numpy")
def e47_identity(W, z, lower, upper, x, tol, max_iter, scratch):
    """[`e47_kernel`][statadj.solvers.e47.e47_kernel] for W = I; W and ``scratch`` are not read
    (None will do for W).

    With W = Wᵀ = I: r = x + z, E = x − P_Ω[x − r] (Eq. 18), g = E + r (Eq. 19),
    ρ = ‖E‖² / ‖2E‖² (Eq. 21), x ← P_Ω[x − ρg] (Eq. 20). Every operation
    [`e47_kernel`][statadj.solvers.e47.e47_kernel] does beyond these is an exact addition of zero or
    multiplication by one when W = I, so both give the same iterates bit for bit; this one is
    several times cheaper at n = 6. Returns ``(iterations, converged)``; ``x`` is first projected
    onto Ω and updated in place.
    """
    n = z.shape[0]
    for i in range(n):
        x[i] = min(max(x[i], lower[i]), upper[i])
    tol2 = tol * tol
    # r and E are recomputed where they are used, not stored: for all the compiler knows a store
    # could change x or the box, which it would then reload (this is 25 % faster per solve).
    for k in range(max_iter + 1):
        ee = 0.0
        dd = 0.0
        for i in range(n):
            xi = x[i]
            ei = xi - min(max(xi - (z[i] + xi), lower[i]), upper[i])
            ee += ei * ei
            d = ei + ei  # (Wᵀ + I)E = 2E
            dd += d * d
        if ee <= tol2 or k == max_iter:
            return k, ee <= tol2
        rho = ee / dd
        for i in range(n):
            xi = x[i]
            ri = z[i] + xi
            ei = xi - min(max(xi - ri, lower[i]), upper[i])
            x[i] = min(max(xi - rho * (ri + ei), lower[i]), upper[i])  # g = E + r
    return max_iter, False


@njit(inline="always", fastmath=False)
def _residual(x, r, lower, upper, e):
    """E(x) = x − P_Ω[x − r] of Eq. (18) into ``e``, with r = Wx + z; returns ‖E‖₂²."""
    ee = 0.0
    for i in range(x.shape[0]):
        e[i] = x[i] - min(max(x[i] - r[i], lower[i]), upper[i])
        ee += e[i] * e[i]
    return ee


@njit(inline="always", fastmath=False)
def _project(x, rho, g, lower, upper):
    """x ← P_Ω[x − ρg], Eq. (20), in place."""
    for i in range(x.shape[0]):
        x[i] = min(max(x[i] - rho * g[i], lower[i]), upper[i])


def engine_kernel(W: np.ndarray, *, varies: bool = False) -> tuple[Callable, np.ndarray]:
    """The kernel the engine runs for this W, and a scratch ready for it: ``(kernel, scratch)``.

    Parameters
    ----------
    W : ndarray, shape (n, n)
        The weight of the QPs (the identity for the paper's W = I).
    varies : bool
        W changes from solve to solve (W(θ), M(θ)): the engine scales it at every step.

    Returns
    -------
    kernel : numba dispatcher
        ``kernel(W, z, lower, upper, x, tol, max_iter, scratch) -> (iterations, converged)``:
        [`e47_identity`][statadj.solvers.e47.e47_identity] for W = I,
        [`e47_kernel`][statadj.solvers.e47.e47_kernel] when W varies, else
        [`e47_prescaled`][statadj.solvers.e47.e47_prescaled] with W's scaling already in
        ``scratch``, as the engine does once per row. Callable from Python and from compiled code
        (pass it in as an argument).
    scratch : ndarray, shape (n + 6, n)
        [`e47_scratch`][statadj.solvers.e47.e47_scratch]; pass it to every call.
    """
    W = np.ascontiguousarray(W, dtype=np.float64)
    n = W.shape[0] if W.ndim == 2 else -1
    if W.shape != (n, n):
        raise InputError(f"W must be square, got shape {W.shape}")
    scratch = e47_scratch(n)
    if not varies and np.array_equal(W, np.eye(n)):
        return e47_identity, scratch
    if varies:
        return e47_kernel, scratch
    jacobi_scale(W, scratch)
    return e47_prescaled, scratch


class E47Solver(Solver):
    """E47 (Eqs. 18–21) behind the common interface, warm-started from the previous step.

    Each solve runs [`e47_kernel`][statadj.solvers.e47.e47_kernel] (for every W, the identity too)
    in the solver's own
    scratch, in place on the previous answer (no allocation but the copy of x it returns).
    ``backend_time`` (and ``solve_time``) is E47's own clock: that kernel call alone; the
    caller's clock around `solve` is the one that ranks. A capped solve (MAX_ITER) is not
    kept: the next starts from x = 0.

    Parameters
    ----------
    tol : float, optional
        Stop when ‖E(x)‖₂ ≤ tol (default: the preset's ε, or
        [`DEFAULT_TOL`][statadj.solvers.e47.DEFAULT_TOL] = 1e-10 at ``default``).
    max_iter : int
        Iteration cap (default [`DEFAULT_MAX_ITER`][statadj.solvers.e47.DEFAULT_MAX_ITER]); hitting
        it gives Status.MAX_ITER.
    preset : str
        Accuracy preset ([`statadj.qp.presets`][statadj.qp.presets]): ``tol``'s default; recorded
        as ``preset``.
    start : str
        ``warm`` (default): each solve starts from the previous solution; ``cold``: from x = 0.
        Recorded as ``start``.

    Raises
    ------
    InputError
        A ``tol`` that is not positive, a ``max_iter`` that is no count, an unknown preset or a
        start other than ``warm`` or ``cold``.
    """

    name = "e47"
    warm_starts = True

    def __init__(
        self,
        tol: float | None = None,
        max_iter: int = DEFAULT_MAX_ITER,
        preset: str = "default",
        start: str = "warm",
    ) -> None:
        eps = PRESETS[check_preset(preset)]
        if tol is None:
            tol = DEFAULT_TOL if eps is None else eps
        self.tol = positive("tol", tol)
        self.max_iter = count("max_iter", max_iter)
        self.preset = preset
        self.start = check_start(self.name, start, ("warm", "cold"))
        self.warm_start = self.warm_starts = self.start == "warm"
        self._x: np.ndarray | None = None
        self._scratch = e47_scratch(0)

    def reset(self) -> None:
        self._x = None

    def engine_settings(self) -> EngineSettings:
        """The engine's compiled loop runs this same iteration: its tol, cap and start."""
        return EngineSettings(tol=self.tol, max_iter=self.max_iter, warm=self.warm_start)

    def solve(self, qp: BoundQP) -> QPResult:
        z, W = qp.z, qp.W
        n = z.shape[0]
        if W.shape != (n, n) or qp.lower.shape != (n,) or qp.upper.shape != (n,):
            raise InputError("malformed BoundQP: call qp.check() to see what is wrong")
        # The kernel iterates in place on the previous answer (kept, never handed out); one of
        # another size (a new problem) must not reach it: it would index past its end.
        x = self._x
        if x is None or x.shape[0] != n or not self.warm_start:
            x = np.zeros(n)
        if self._scratch.shape[1] != n:
            self._scratch = e47_scratch(n)
        t0 = perf_counter()
        iterations, converged = e47_kernel(
            W, z, qp.lower, qp.upper, x, self.tol, self.max_iter, self._scratch
        )
        own = perf_counter() - t0
        if converged:
            self._x, handed = x, x.copy()  # the caller may write into the x it is given
        else:  # a capped iterate is not a warm start: the next solve starts from 0
            self._x, handed = None, x
        # QPResult(...) without the frozen dataclass's per-field object.__setattr__ calls.
        result = object.__new__(QPResult)
        fields = result.__dict__
        fields["x"] = handed
        fields["iterations"] = iterations
        fields["status"] = _SOLVED if converged else _MAX_ITER
        fields["solve_time"] = fields["backend_time"] = own  # its own clock: the kernel call
        return result


_SOLVED, _MAX_ITER = Status.SOLVED, Status.MAX_ITER
