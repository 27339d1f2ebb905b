"""The exact oracle: the clip for diagonal W, the dual active-set method for any SPD W."""

import numpy as np
import pytest

from statadj import InputError
from statadj.qp.problem import BoundQP
from statadj.solvers.exact import (
    EXACT_NOT_SPD,
    EXACT_SOLVED,
    ExactSolver,
    box_qp_active_set,
    exact_solution,
    kkt_tolerance,
)

EPS = np.finfo(np.float64).eps


def random_spd(rng, n, cond):
    """A random SPD (n, n) matrix with eigenvalues log-spaced on [1, cond]."""
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    w = (q * np.logspace(0.0, np.log10(cond), n)) @ q.T
    return (w + w.T) / 2


def random_box_qp(rng, n, cond):
    """An SPD box QP whose unconstrained optimum lies well outside the box in some entries."""
    lower = -rng.uniform(0.0, 2.0, n)
    upper = rng.uniform(0.0, 2.0, n)
    return BoundQP(
        random_spd(rng, n, cond), rng.standard_normal(n) * 10 ** rng.uniform(-1, 1), lower, upper
    )


def quadprog_solution(qp):
    """x* by quadprog (Goldfarb–Idnani, Fortran): an independent active-set implementation."""
    quadprog = pytest.importorskip("quadprog")
    n = qp.n
    c = np.hstack([np.eye(n), -np.eye(n)])
    return quadprog.solve_qp(qp.W, -qp.z, c, np.concatenate([qp.lower, -qp.upper]))[0]


def daqp_solution(qp):
    """x* by daqp (a dual active-set method in C) at tolerances tighter than its defaults."""
    daqp = pytest.importorskip("daqp")
    x, _, flag, _ = daqp.solve(
        qp.W,
        qp.z,
        np.zeros((0, qp.n)),
        qp.upper.copy(),
        qp.lower.copy(),
        np.zeros(qp.n, dtype=np.int32),
        primal_tol=1e-14,
        dual_tol=1e-14,
        progress_tol=1e-16,
    )
    assert flag == 1
    return np.asarray(x)


def agreement_tolerance(x):
    """The acceptance's 1e-10, relative to ‖x‖∞ when that exceeds 1 (rounding is relative).

    Both solvers end by solving W_FF x_F = r_F on the same free set; a backward-stable solve is
    accurate to about cond(W_FF)·ε relative, so a priori two correct solvers may differ by a few
    cond·ε·‖x‖: 2.2e-10 at cond 1e6, above 1e-10 beyond cond ≈ 4.5e4. The a-priori bound is a
    worst case; on this seeded set the largest gap is 3.6e-12 (quadprog) and 1.7e-12 (daqp), so
    the acceptance's 1e-10 is asserted at every condition number up to 1e6.
    """
    return 1e-10 * max(1.0, np.abs(x).max())


@pytest.mark.parametrize("reference", [quadprog_solution, daqp_solution])
def test_agrees_with_an_independent_active_set_solver_on_1000_random_qps(reference):
    rng = np.random.default_rng(12)
    for k in range(1000):
        n = int(rng.integers(2, 21))
        cond = 10 ** rng.uniform(0.0, 6.0) if k % 2 else 10 ** rng.uniform(0.0, 4.0)
        qp = random_box_qp(rng, n, cond)
        x, x_ref = exact_solution(qp), reference(qp)
        gap = np.abs(x - x_ref).max()
        assert gap <= agreement_tolerance(x), (k, n, cond, gap)
        # never worse than the reference, up to the rounding of evaluating the objective
        scale = np.abs(qp.W).sum(1).max() * np.abs(x).max() ** 2 + np.abs(qp.z) @ np.abs(x)
        assert qp.objective(x) <= qp.objective(x_ref) + 100 * n * EPS * scale


def test_reaches_machine_precision_on_a_well_conditioned_qp():
    rng = np.random.default_rng(3)
    qp = random_box_qp(rng, 20, 10.0)
    x = exact_solution(qp)
    assert np.abs(qp.natural_residual(x)).max() <= 1e3 * 20 * EPS * 10
    assert np.all(x >= qp.lower) and np.all(x <= qp.upper)


def test_known_two_variable_optimum():
    # min ½xᵀWx + zᵀx, W = [[2, 1], [1, 2]], z = (−4, −4): free optimum (4/3, 4/3); with x2 ≤ 1,
    # x1 = (4 − 1)/2 = 1.5 and the multiplier of x2 ≤ 1 is 4 − 1.5 − 2 = 0.5 > 0.
    qp = BoundQP(
        np.array([[2.0, 1.0], [1.0, 2.0]]),
        np.array([-4.0, -4.0]),
        np.array([-10.0, -10.0]),
        np.array([10.0, 1.0]),
    )
    np.testing.assert_allclose(exact_solution(qp), [1.5, 1.0], rtol=0, atol=1e-15)


def brute_force(qp):
    """The optimum by enumerating every face of the box (3ⁿ): for tiny n only."""
    n = qp.n
    best, best_x = np.inf, None
    for code in np.ndindex(*(3,) * n):
        side = np.array(code) - 1
        if np.any((side < 0) & ~np.isfinite(qp.lower)) or np.any(
            (side > 0) & ~np.isfinite(qp.upper)
        ):
            continue
        x = np.where(side < 0, qp.lower, np.where(side > 0, qp.upper, 0.0))
        f = side == 0
        if f.any():
            x[f] = np.linalg.solve(qp.W[np.ix_(f, f)], -qp.z[f] - qp.W[np.ix_(f, ~f)] @ x[~f])
        if np.all(x >= qp.lower - 1e-12) and np.all(x <= qp.upper + 1e-12):
            if qp.objective(x) < best:
                best, best_x = qp.objective(x), x
    return best_x


def test_matches_enumeration_of_faces_on_small_problems():
    rng = np.random.default_rng(5)
    for _ in range(200):
        n = int(rng.integers(1, 5))
        qp = random_box_qp(rng, n, 10 ** rng.uniform(0, 3))
        np.testing.assert_allclose(exact_solution(qp), brute_force(qp), atol=1e-11)


def test_fixed_and_infinite_bounds():
    rng = np.random.default_rng(8)
    W = random_spd(rng, 5, 100.0)
    lo = np.array([0.2, -np.inf, -1.0, -np.inf, 0.0])
    hi = np.array([0.2, np.inf, 1.0, 0.5, 0.0])
    qp = BoundQP(W, rng.standard_normal(5) * 5, lo, hi)
    x = exact_solution(qp)
    assert x[0] == 0.2 and x[4] == 0.0
    np.testing.assert_allclose(x, quadprog_solution_bounded(qp), atol=1e-11)


def quadprog_solution_bounded(qp):
    """quadprog on the finite bounds only (it takes no infinite rows)."""
    quadprog = pytest.importorskip("quadprog")
    n = qp.n
    rows, b = [], []
    for i in range(n):
        if np.isfinite(qp.lower[i]):
            rows.append(np.eye(n)[i])
            b.append(qp.lower[i])
        if np.isfinite(qp.upper[i]):
            rows.append(-np.eye(n)[i])
            b.append(-qp.upper[i])
    return quadprog.solve_qp(qp.W, -qp.z, np.array(rows).T, np.array(b))[0]


def test_zero_box_gives_zero():
    # s(0) = 0 of Eq. (14): every bound is 0, so is the answer, for any W.
    rng = np.random.default_rng(9)
    qp = BoundQP(random_spd(rng, 6, 1e3), rng.standard_normal(6), np.zeros(6), np.zeros(6))
    np.testing.assert_array_equal(exact_solution(qp), np.zeros(6))


def test_diagonal_w_is_the_clip():
    w = np.array([1.0, 2.0, 4.0])
    qp = BoundQP(np.diag(w), np.array([3.0, -1.0, 8.0]), -np.ones(3), np.ones(3))
    np.testing.assert_array_equal(exact_solution(qp), [-1.0, 0.5, -1.0])
    assert ExactSolver().solve(qp).iterations == 0


def test_compiled_kernel_direct_call():
    rng = np.random.default_rng(1)
    qp = random_box_qp(rng, 7, 1e2)
    x = np.empty(7)
    status, iterations = box_qp_active_set(qp.W, qp.z, qp.lower, qp.upper, x)
    assert status == EXACT_SOLVED and iterations >= 0
    np.testing.assert_allclose(x, quadprog_solution(qp), atol=1e-12)


def test_solver_reports_iterations_for_a_full_w():
    rng = np.random.default_rng(2)
    qp = BoundQP(random_spd(rng, 6, 10.0), 10 * np.ones(6), -np.ones(6), np.ones(6))
    result = ExactSolver().solve(qp)
    assert result.success and result.iterations >= 1
    assert np.abs(qp.natural_residual(result.x)).max() <= kkt_tolerance(qp.W, qp.z, result.x)


@pytest.mark.parametrize(
    "W, match",
    [
        (np.array([[1.0, 2.0], [2.0, 1.0]]), "positive definite"),
        (np.array([[1.0, 0.1], [0.2, 1.0]]), "symmetric"),
        (np.diag([1.0, -1.0]), "positive definite"),
    ],
)
def test_rejects_a_w_that_is_not_spd(W, match):
    qp = BoundQP(W, np.ones(2), -np.ones(2), np.ones(2))
    with pytest.raises(InputError, match=match):
        exact_solution(qp)


def test_kernel_reports_not_spd():
    x = np.empty(2)
    W = np.array([[1.0, 2.0], [2.0, 1.0]])
    assert box_qp_active_set(W, np.ones(2), -np.ones(2), np.ones(2), x)[0] == EXACT_NOT_SPD


def test_huge_finite_bounds_do_not_loosen_the_answer():
    # bounds of ±1e10 stand for "none" in some callers; a violation of 1e-6 elsewhere must still
    # be seen: the unconstrained optimum x_u lies 1e-6 beyond the upper bound of its last entry
    rng = np.random.default_rng(4)
    W = random_spd(rng, 6, 1e2)
    x_u = rng.uniform(-0.5, 0.5, 6)
    lo = np.array([-1e10, -1e10, -1e10, -1e10, -1e10, -1.0])
    hi = np.array([1e10, 1e10, 1e10, 1e10, 1e10, x_u[5] - 1e-6])
    qp = BoundQP(W, -W @ x_u, lo, hi)
    x = exact_solution(qp)
    assert x[5] == hi[5]
    np.testing.assert_allclose(x, quadprog_solution(qp), rtol=0, atol=1e-13)
