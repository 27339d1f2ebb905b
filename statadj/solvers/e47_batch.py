"""The E47 iteration of Eqs. (18)–(21) over a batch of independent bound QPs sharing one W.

Rows run in parallel (numba ``prange``), each with its own stopping test ‖E(x_p)‖₂ ≤ tol,
iteration count and converged flag. :func:`e47_batch_kernel` serves any SPD W and
:func:`e47_batch_identity_kernel` W = I (bit-identical there, cheaper per iteration);
:func:`e47_batch` validates shapes and picks one. See README, *How each part works: Solvers and
adapters*.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from statadj.exceptions import InputError
from statadj.solvers.e47 import DEFAULT_MAX_ITER, DEFAULT_TOL, e47_identity, e47_kernel
from statadj.validation import count, positive

__all__ = ["e47_batch", "e47_batch_kernel", "e47_batch_identity_kernel"]


@njit(parallel=True, cache=True, fastmath=False)
def e47_batch_kernel(W, z, lower, upper, x, tol, max_iter, iterations, converged):
    """Eqs. (18)–(21) on every row of ``x`` (shape (m, n), updated in place), W of shape (n, n).

    Row p is the single-QP :func:`~statadj.solvers.e47.e47_kernel` on its own: it stops when
    ‖E(x_p)‖₂ ≤ tol or after ``max_iter`` updates of Eq. (20); its count of updates goes to
    ``iterations[p]`` and whether it met the tolerance to ``converged[p]``.
    """
    for p in prange(z.shape[0]):
        iterations[p], converged[p] = e47_kernel(W, z[p], lower[p], upper[p], x[p], tol, max_iter)


@njit(parallel=True, cache=True, fastmath=False)
def e47_batch_identity_kernel(z, lower, upper, x, tol, max_iter, iterations, converged):
    """:func:`~statadj.solvers.e47.e47_identity` (W = I) on every row of ``x`` (m, n), in place.

    Outputs as :func:`e47_batch_kernel`.
    """
    m, n = z.shape
    for p in prange(m):
        r = np.empty(n)
        e = np.empty(n)
        iterations[p], converged[p] = e47_identity(
            z[p], lower[p], upper[p], x[p], tol, max_iter, r, e
        )


def e47_batch(
    z: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    x: np.ndarray | None = None,
    *,
    W: np.ndarray | None = None,
    tol: float = DEFAULT_TOL,
    max_iter: int = DEFAULT_MAX_ITER,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve m bound QPs with E47, Eqs. (18)–(21), one per row, in parallel.

    Parameters
    ----------
    z, lower, upper : ndarray, shape (m, n)
        Linear terms and bounds of the m QPs; ``lower <= upper`` (entries may be ±inf).
    x : ndarray, shape (m, n), optional
        Starting points (warm start), float64 C-contiguous; updated in place and returned.
        Defaults to zeros.
    W : ndarray, shape (n, n), optional
        Symmetric positive-definite Hessian shared by every row; None means W = I and selects
        :func:`e47_batch_identity_kernel`.
    tol : float
        Stop a row when ‖E(x)‖₂ ≤ tol (default 1e-10).
    max_iter : int
        Iteration cap per row (default :data:`~statadj.solvers.e47.DEFAULT_MAX_ITER`, 100 000).

    Returns
    -------
    x : ndarray, shape (m, n)
        The iterates (meaningful where ``converged``).
    iterations : ndarray of int64, shape (m,)
        Updates of Eq. (20) per row.
    converged : ndarray of bool, shape (m,)
        Whether each row met the tolerance within ``max_iter``.

    Raises
    ------
    InputError
        Mismatched shapes, a non-finite z, NaN or crossed bounds (naming the first bad row),
        or a bad tol / max_iter / x.
    """
    z = np.ascontiguousarray(z, dtype=np.float64)
    lower = np.ascontiguousarray(lower, dtype=np.float64)
    upper = np.ascontiguousarray(upper, dtype=np.float64)
    if z.ndim != 2 or lower.shape != z.shape or upper.shape != z.shape:
        raise InputError(
            "z, lower and upper must all have one shape (m, n), got "
            f"{z.shape}, {lower.shape}, {upper.shape}"
        )
    m, n = z.shape
    tol = positive("tol", tol)
    max_iter = count("max_iter", max_iter)
    for name, bad in (
        ("z is not finite", ~np.isfinite(z)),
        ("a bound is NaN", np.isnan(lower) | np.isnan(upper)),
        ("lower > upper", lower > upper),
    ):
        rows = np.flatnonzero(bad.any(axis=1))
        if rows.size:
            raise InputError(f"row {int(rows[0])} of the batch is invalid: {name}")
    if x is None:
        x = np.zeros((m, n))
    elif (
        not isinstance(x, np.ndarray)
        or x.shape != (m, n)
        or x.dtype != np.float64
        or not x.flags.c_contiguous
        or not x.flags.writeable
    ):
        raise InputError(f"x must be a writeable C-contiguous float64 array of shape {(m, n)}")
    iterations = np.empty(m, dtype=np.int64)
    converged = np.empty(m, dtype=np.bool_)
    if W is None:
        e47_batch_identity_kernel(z, lower, upper, x, tol, int(max_iter), iterations, converged)
    else:
        W = np.ascontiguousarray(W, dtype=np.float64)
        if W.shape != (n, n) or not np.isfinite(W).all():
            raise InputError(f"W must be a finite array of shape {(n, n)}, got shape {W.shape}")
        e47_batch_kernel(W, z, lower, upper, x, tol, int(max_iter), iterations, converged)
    return x, iterations, converged
