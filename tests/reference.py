"""An independent bound-QP reference: enumerate active sets and keep the one satisfying KKT.

Exact up to linear-solve round-off, and independent of every solver under test; 3^n active sets,
so for small n only.
"""

from __future__ import annotations

import itertools

import numpy as np

from statadj import BoundQP


def enumerate_active_sets(qp: BoundQP, tol: float = 1e-10) -> np.ndarray:
    n = qp.n
    for pattern in itertools.product((-1, 0, 1), repeat=n):
        p = np.array(pattern)
        fixed = p != 0
        x = np.where(p < 0, qp.lower, np.where(p > 0, qp.upper, 0.0))
        if not np.isfinite(x[fixed]).all():
            continue
        free = ~fixed
        if free.any():
            rhs = -qp.z[free] - qp.W[np.ix_(free, fixed)] @ x[fixed]
            x[free] = np.linalg.solve(qp.W[np.ix_(free, free)], rhs)
        if (x < qp.lower - tol).any() or (x > qp.upper + tol).any():
            continue
        grad = qp.W @ x + qp.z
        # KKT: gradient ≥ 0 where x sits at its lower bound, ≤ 0 at its upper, 0 where free.
        if (grad[p < 0] >= -tol).all() and (grad[p > 0] <= tol).all():
            return x
    raise AssertionError("no active set satisfies the KKT conditions")


def random_box_qp(rng: np.random.Generator, n: int, spd: bool) -> BoundQP:
    """A random bound QP with equal, one-sided and infinite bounds mixed in."""
    if spd:
        a = rng.normal(size=(n, n))
        W = a @ a.T + 0.5 * np.eye(n)
    else:
        W = np.eye(n)
    z = rng.normal(scale=3.0, size=n)
    lower = rng.uniform(-2, 0.5, size=n)
    upper = lower + rng.uniform(0, 2, size=n)
    kind = rng.integers(0, 5, size=n)
    upper = np.where(kind == 1, lower, upper)  # lower == upper
    lower = np.where(kind == 2, -np.inf, lower)
    upper = np.where(kind == 3, np.inf, upper)
    return BoundQP(W, z, lower, upper).check()
