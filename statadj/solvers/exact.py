"""The ground-truth oracle: the exact optimum of a bound QP with any symmetric positive-definite W.

For diagonal W the projection x* = P_Ω[−W⁻¹z] (Eq. 17); for any other SPD W the dual active-set
method of Goldfarb and Idnani on the bounds
([`box_qp_active_set`][statadj.solvers.exact.box_qp_active_set], compiled), which terminates
finitely, recomputes x* from its active set by one Cholesky solve and verifies KKT. See
docs/theory.md (*The exact oracle*).
"""

from __future__ import annotations

import time

import numpy as np

from statadj.compiled import compiled
from statadj.exceptions import InputError, SolverError
from statadj.qp.presets import check_preset
from statadj.qp.problem import BoundQP, QPResult, Solver, Status, project
from statadj.solvers.backends.facts import check_start

__all__ = [
    "ExactSolver",
    "exact_solution",
    "box_qp_active_set",
    "EXACT_SOLVED",
    "EXACT_MAX_ITER",
    "EXACT_NOT_SPD",
]

#: Status codes of [`box_qp_active_set`][statadj.solvers.exact.box_qp_active_set].
EXACT_SOLVED = 0
EXACT_MAX_ITER = 1
EXACT_NOT_SPD = 2

#: A free x_i violates a bound b_i only by more than this many ε·(‖x‖∞ + |b_i|): rounding of
#: the subspace solve alone must not add a bound.
_VIOL_ULPS = 64.0
#: The KKT check accepts a natural residual (Eq. 18) of up to this many n·ε·(‖W‖ ‖x‖ + ‖z‖): the
#: rounding of one backward-stable Cholesky solve.
_KKT_ULPS = 1000.0


def exact_solution(qp: BoundQP) -> np.ndarray:
    """x* of ``qp``, shape (n,).

    Raises [`InputError`][statadj.exceptions.InputError] unless W is symmetric positive definite,
    and [`SolverError`][statadj.exceptions.SolverError] if the active-set method fails its KKT check
    (it has not in any test).
    """
    x, _ = _solve(qp)
    return x


def _solve(qp: BoundQP) -> tuple[np.ndarray, int]:
    """(x*, iterations): the clip for a diagonal positive W, else the compiled active set."""
    W = np.ascontiguousarray(qp.W, dtype=np.float64)
    w = np.diag(W).copy()
    if not np.count_nonzero(W - np.diag(w)):
        if not (w > 0).all():
            raise InputError("W must be positive definite: its diagonal has an entry <= 0")
        return project(-qp.z / w, qp.lower, qp.upper), 0
    if not np.array_equal(W, W.T):
        raise InputError("the exact solver needs a symmetric W (W == W.T entrywise)")
    z = np.ascontiguousarray(qp.z, dtype=np.float64)
    lo = np.ascontiguousarray(qp.lower, dtype=np.float64)
    hi = np.ascontiguousarray(qp.upper, dtype=np.float64)
    x = np.empty(z.shape[0])
    status, iterations = box_qp_active_set(W, z, lo, hi, x)
    if status == EXACT_NOT_SPD:
        raise InputError(
            "W must be symmetric positive definite (its Cholesky factorisation failed)"
        )
    if status != EXACT_SOLVED:
        raise SolverError(
            f"the active-set method stopped after {iterations} iterations without an optimum",
            solver="exact",
            qp=qp,
            status="max_iter",
        )
    residual = float(np.max(np.abs(qp.natural_residual(x))))
    tol = kkt_tolerance(W, z, x)
    if not residual <= tol:
        raise SolverError(
            f"KKT check failed: natural residual {residual:.3g} > {tol:.3g}",
            solver="exact",
            qp=qp,
            status="kkt",
        )
    return x, iterations


def kkt_tolerance(W: np.ndarray, z: np.ndarray, x: np.ndarray) -> float:
    """The natural residual ‖E(x)‖∞ (Eq. 18) that rounding alone can leave at x*, for the check."""
    eps = np.finfo(np.float64).eps
    scale = np.abs(W).sum(axis=1).max() * np.abs(x).max() + np.abs(z).max()
    return float(_KKT_ULPS * z.shape[0] * eps * max(scale, np.finfo(np.float64).tiny))


class ExactSolver(Solver):
    """The oracle: closed-form clip for diagonal W, a finite dual active-set method otherwise.

    Parameters
    ----------
    preset : str
        Accuracy preset ([`statadj.qp.presets`][statadj.qp.presets]), recorded as ``preset``: it
        is exact at every one.
    start : str
        ``cold``, its one start arm (it keeps nothing between solves); recorded as ``start``.
    """

    name = "exact"

    def __init__(self, preset: str = "default", start: str = "cold") -> None:
        self.preset = check_preset(preset)
        self.start = check_start(self.name, start, ("cold",))

    def solve(self, qp: BoundQP) -> QPResult:
        t0 = time.perf_counter()
        x, iterations = _solve(qp)
        return QPResult(x, iterations, Status.SOLVED, time.perf_counter() - t0)


@compiled
def _cholesky_solve_free(W, free, nf, idx, rhs, L, out):
    """Solve W_FF out_F = rhs_F for the free set F (``idx[:nf]``) by Cholesky; False if not PD.

    ``rhs`` and ``out`` are (n,) indexed by variable; ``L`` is an (n, n) scratch.
    """
    for a in range(nf):
        ia = idx[a]
        for b in range(a + 1):
            s = W[ia, idx[b]]
            for c in range(b):
                s -= L[a, c] * L[b, c]
            if a == b:
                if not s > 0.0:
                    return False
                L[a, a] = np.sqrt(s)
            else:
                L[a, b] = s / L[b, b]
    # forward then backward substitution, in place in ``out`` over the free indices
    for a in range(nf):
        s = rhs[idx[a]]
        for c in range(a):
            s -= L[a, c] * out[idx[c]]
        out[idx[a]] = s / L[a, a]
    for a in range(nf - 1, -1, -1):
        s = out[idx[a]]
        for c in range(a + 1, nf):
            s -= L[c, a] * out[idx[c]]
        out[idx[a]] = s / L[a, a]
    return True


@compiled
def _free_indices(side, idx):
    """Fill ``idx`` with the free variables (side == 0) first; return how many are free."""
    nf = 0
    for i in range(side.shape[0]):
        if side[i] == 0:
            idx[nf] = i
            nf += 1
    return nf


@compiled
def _subspace_optimum(W, z, lo, hi, side, idx, L, rhs, x, u):
    """x on the active bounds, x_F = W_FF⁻¹(−z_F − W_FA x_A), u_j = ±(Wx + z)_j; False if not PD."""
    n = z.shape[0]
    for i in range(n):
        if side[i] < 0:
            x[i] = lo[i]
        elif side[i] > 0:
            x[i] = hi[i]
    nf = _free_indices(side, idx)
    for a in range(nf):
        i = idx[a]
        s = -z[i]
        for j in range(n):
            if side[j] != 0:
                s -= W[i, j] * x[j]
        rhs[i] = s
    if not _cholesky_solve_free(W, side, nf, idx, rhs, L, x):
        return False
    for j in range(n):
        if side[j] == 0:
            u[j] = 0.0
        else:
            g = z[j]
            for i in range(n):
                g += W[j, i] * x[i]
            u[j] = g if side[j] < 0 else -g  # lower bound: u = g ≥ 0; upper: u = −g ≥ 0
    return True


@compiled
def _most_violated(x, lo, hi, side):
    """(index, side) of the most violated free variable's bound beyond rounding, or (−1, 0).

    x_i violates a bound b_i when it lies beyond it by more than _VIOL_ULPS·ε·(‖x‖∞ + |b_i|): the
    rounding of the subspace solve, which is relative to the whole of x.
    """
    best = -1
    sign = 0
    worst = 0.0
    eps = 2.220446049250313e-16
    xmax = 0.0
    for i in range(x.shape[0]):
        xmax = max(xmax, abs(x[i]))
    for i in range(x.shape[0]):
        if side[i] != 0:
            continue
        v = lo[i] - x[i]
        if v > _VIOL_ULPS * eps * (xmax + abs(lo[i])) and v > worst:
            best, sign, worst = i, -1, v
        v = x[i] - hi[i]
        if v > _VIOL_ULPS * eps * (xmax + abs(hi[i])) and v > worst:
            best, sign, worst = i, 1, v
    return best, sign


@compiled
def _partial_step(W, side, nf, idx, dx, u, du):
    """du_j = ν_j (W dx)_j on the active set, into ``du``; returns (the longest step t that keeps
    every active multiplier u_j + t du_j ≥ 0, the bound that reaches 0 there) or (inf, −1)."""
    t_part = np.inf
    drop = -1
    for j in range(side.shape[0]):
        if side[j] == 0:
            du[j] = 0.0
            continue
        g = 0.0
        for a in range(nf):
            g += W[j, idx[a]] * dx[idx[a]]
        du[j] = -side[j] * g
        if du[j] < 0.0:
            t = u[j] / -du[j]
            if t < t_part:
                t_part, drop = t, j
    return t_part, drop


@compiled
def box_qp_active_set(W, z, lo, hi, x):
    """Minimize ½ xᵀWx + zᵀx on lo ≤ x ≤ hi for SPD W (n, n): Goldfarb–Idnani on bounds.

    Compiled, for calls from a compiled loop. Writes x* (n,) into ``x`` and returns
    ``(status, iterations)``: [`EXACT_SOLVED`][statadj.solvers.exact.EXACT_SOLVED],
    [`EXACT_MAX_ITER`][statadj.solvers.exact.EXACT_MAX_ITER] (cap of 10 n + 50 steps, never reached
    in the tests) or [`EXACT_NOT_SPD`][statadj.solvers.exact.EXACT_NOT_SPD] (a Cholesky factor
    failed). ``lo``/``hi`` may hold ±inf and lo == hi; no argument is checked here (lo ≤ hi is
    assumed).

    ``side[i]`` is −1 (at lower), +1 (at upper) or 0 (free); ``u`` the bounds' multipliers ≥ 0.
    Bound j reads ν_j x_j ≥ ν_j b_j with normal ν_j = −side[j], and stationarity is
    Wx + z = Σ_A u_j ν_j e_j. With bound p being added with multiplier t, the primal direction is
    dx_F = ν_p W_FF⁻¹ e_p over the free set F ∋ p (dx_A = 0), and the multipliers move by
    du_j = ν_j (W dx)_j on the active set A; the step is
    the smaller of the full step (p becomes active) and the partial one (an active multiplier
    reaches 0 and that bound is dropped).
    """
    n = z.shape[0]
    side = np.zeros(n, dtype=np.int64)
    idx = np.empty(n, dtype=np.int64)
    L = np.empty((n, n))
    rhs = np.empty(n)
    u = np.zeros(n)
    dx = np.empty(n)
    du = np.empty(n)
    e = np.zeros(n)
    if not _subspace_optimum(W, z, lo, hi, side, idx, L, rhs, x, u):
        return EXACT_NOT_SPD, 0
    max_iter = 10 * n + 50
    it = 0
    while True:
        p, sp = _most_violated(x, lo, hi, side)
        if p < 0:
            break
        up = 0.0  # the multiplier of bound p while it is being added
        while True:
            it += 1
            if it > max_iter:
                return EXACT_MAX_ITER, it
            # dx_F = ν_p W_FF⁻¹ e_p with p still free, dx_A = 0; ν = −side is the bound's normal
            nf = _free_indices(side, idx)
            for i in range(n):
                e[i] = 0.0
                dx[i] = 0.0
            e[p] = -float(sp)
            if not _cholesky_solve_free(W, side, nf, idx, e, L, dx):
                return EXACT_NOT_SPD, it
            curv = -sp * dx[p]  # = (W_FF⁻¹)_pp > 0
            viol = (lo[p] - x[p]) if sp < 0 else (x[p] - hi[p])
            t_full = viol / curv if curv > 0.0 else np.inf
            t_part, drop = _partial_step(W, side, nf, idx, dx, u, du)
            t = min(t_full, t_part)
            if not np.isfinite(t):
                return EXACT_NOT_SPD, it
            for i in range(n):
                x[i] += t * dx[i]
                if side[i] != 0:
                    u[i] = max(u[i] + t * du[i], 0.0)
            up += t
            if t_part < t_full:
                side[drop] = 0
                u[drop] = 0.0
            else:
                side[p] = sp
                u[p] = up
                break
        # the iterate is the optimum over the new active set: recompute it from that set alone
        if not _subspace_optimum(W, z, lo, hi, side, idx, L, rhs, x, u):
            return EXACT_NOT_SPD, it
    # free entries are inside their bounds up to rounding: put them exactly inside
    for i in range(n):
        if side[i] == 0:
            x[i] = min(max(x[i], lo[i]), hi[i])
    return EXACT_SOLVED, it
