import numpy as np
import pytest

from statadj import BoundQP, InputError, Status, make_solver
from statadj.solvers.e47 import E47Solver, e47_kernel, e47_scratch
from statadj.solvers.exact import ExactSolver, exact_solution

from .reference import enumerate_active_sets, random_box_qp


@pytest.mark.parametrize("seed", range(40))
def test_e47_matches_exact_for_identity(seed):
    rng = np.random.default_rng(seed)
    qp = random_box_qp(rng, int(rng.integers(1, 12)), spd=False)
    res = E47Solver().solve(qp)
    assert res.status is Status.SOLVED
    np.testing.assert_allclose(res.x, exact_solution(qp), atol=1e-8, rtol=0)


@pytest.mark.parametrize("seed", range(40))
def test_e47_matches_reference_for_spd(seed):
    rng = np.random.default_rng(1000 + seed)
    qp = random_box_qp(rng, int(rng.integers(1, 6)), spd=True)
    res = E47Solver(tol=1e-12, max_iter=200_000).solve(qp)
    assert res.status is Status.SOLVED
    np.testing.assert_allclose(res.x, enumerate_active_sets(qp), atol=1e-8, rtol=0)


def test_e47_stops_on_the_natural_residual():
    rng = np.random.default_rng(7)
    qp = random_box_qp(rng, 5, spd=True)
    res = E47Solver(tol=1e-7).solve(qp)
    assert np.linalg.norm(qp.natural_residual(res.x)) <= 1e-7


def test_hitting_the_cap_is_a_failure():
    rng = np.random.default_rng(3)
    qp = random_box_qp(rng, 5, spd=True)
    res = E47Solver(max_iter=2).solve(qp)
    assert res.status is Status.MAX_ITER
    assert not res.success
    assert res.iterations == 2


def test_warm_start_reuses_previous_solution():
    qp = BoundQP(np.eye(3), np.array([0.3, -0.2, 0.1]), -np.ones(3), np.ones(3))
    s = E47Solver()
    cold = s.solve(qp)
    warm = s.solve(qp)
    assert cold.iterations > 10
    assert warm.iterations == 0
    s.reset()
    assert s.solve(qp).iterations == cold.iterations
    assert E47Solver(start="cold").solve(qp).iterations == cold.iterations


def test_failed_solve_is_not_kept_for_warm_start():
    qp = BoundQP(np.eye(2), np.array([0.5, -0.5]), -np.ones(2), np.ones(2))
    s = E47Solver(max_iter=1)
    assert not s.solve(qp).success
    assert s._x is None


def test_kernel_counts_updates():
    x = np.zeros(2)
    k, ok = e47_kernel(
        np.eye(2), np.array([-0.5, 0.5]), -np.ones(2), np.ones(2), x, 1e-12, 100, e47_scratch(2)
    )
    assert ok and 30 < k < 50
    np.testing.assert_allclose(x, [0.5, -0.5], atol=1e-12)


@pytest.mark.parametrize(
    "kwargs", [{"tol": 0.0}, {"tol": float("nan")}, {"max_iter": 0}, {"max_iter": 1.5}]
)
def test_bad_e47_options(kwargs):
    with pytest.raises(InputError):
        E47Solver(**kwargs)


def test_exact_solves_a_full_w():
    # no longer diagonal-only (issue 12): both at upper, where W·1 + z = (−1, −1) points outward
    qp = BoundQP(np.array([[2.0, 1.0], [1.0, 2.0]]), -4 * np.ones(2), -np.ones(2), np.ones(2))
    np.testing.assert_allclose(ExactSolver().solve(qp).x, [1.0, 1.0])


def test_exact_with_diagonal_w():
    qp = BoundQP(np.diag([2.0, 4.0]), np.array([-1.0, 8.0]), -np.ones(2), np.ones(2))
    np.testing.assert_allclose(make_solver("exact").solve(qp).x, [0.5, -1.0])


@pytest.mark.parametrize(
    "qp",
    [
        BoundQP(np.eye(2), np.zeros(3), np.zeros(2), np.ones(2)),
        BoundQP(np.eye(2), np.array([np.nan, 0]), np.zeros(2), np.ones(2)),
        BoundQP(np.eye(2), np.zeros(2), np.array([1.0, 0]), np.zeros(2)),
        BoundQP(np.eye(2), np.zeros(2), np.array([np.nan, 0]), np.ones(2)),
        BoundQP(np.array([[1.0, 2.0], [0.0, 1.0]]), np.zeros(2), np.zeros(2), np.ones(2)),
    ],
)
def test_boundqp_check_rejects_malformed(qp):
    with pytest.raises(InputError):
        qp.check()


def test_warm_start_ignores_a_previous_solution_of_another_size():
    s = E47Solver()
    s.solve(BoundQP(np.eye(2), np.array([0.3, -0.2]), -np.ones(2), np.ones(2)))
    qp = BoundQP(np.eye(4), np.array([0.3, -0.2, 0.1, 0.4]), -np.ones(4), np.ones(4))
    res = s.solve(qp)
    assert res.success
    np.testing.assert_allclose(res.x, exact_solution(qp), atol=1e-9)


def test_malformed_qp_never_reaches_the_kernel():
    with pytest.raises(InputError, match="malformed"):
        E47Solver().solve(BoundQP(np.eye(3), np.zeros(3), np.zeros(2), np.ones(3)))


def test_a_warm_start_outside_the_new_box_is_projected_first():
    # The previous answer sits 5e-10 below the new lower bound, within tol of optimal: without
    # the projection it would be returned as it is, outside the box.
    s = E47Solver(tol=1e-9)
    s.solve(BoundQP(np.eye(1), np.array([5e-10]), np.array([-1.0]), np.array([1.0])))
    qp = BoundQP(np.eye(1), np.array([5e-10]), np.array([0.0]), np.array([1.0]))
    res = s.solve(qp)
    assert res.success and res.x[0] >= 0.0
