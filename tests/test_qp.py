"""BoundQP ↔ qpsolvers.Problem and QPResult → qpsolvers.Solution (issue 13)."""

import numpy as np
import pytest

qpsolvers = pytest.importorskip("qpsolvers")
spa = pytest.importorskip("scipy.sparse")

from statadj import BoundQP, InputError, QPResult, Status  # noqa: E402
from statadj.model.paper import THETA0, THETA_D  # noqa: E402
from statadj.model.robot import MDPR  # noqa: E402
from statadj.qp.check import residuals  # noqa: E402
from statadj.scheme.adjustment import Scheme  # noqa: E402


def _qp(rng, n=6, dense=True):
    A = rng.standard_normal((n, n))
    W = A @ A.T + n * np.eye(n) if dense else np.diag(rng.uniform(0.5, 2.0, n))
    lower = -rng.uniform(0.1, 1.0, n)
    upper = rng.uniform(0.1, 1.0, n)
    return BoundQP(W, 3 * rng.standard_normal(n), lower, upper)


def test_boundqp_round_trip_through_problem(rng):
    qp = _qp(rng)
    problem = qp.to_qpsolvers()
    assert isinstance(problem, qpsolvers.Problem)
    assert problem.G is None and problem.A is None
    np.testing.assert_array_equal(problem.P, qp.W)
    np.testing.assert_array_equal(problem.q, qp.z)
    problem.q[0] += 1.0  # a copy: the Problem does not alias the QP
    assert problem.q[0] != qp.z[0]
    back = BoundQP.from_qpsolvers(qp.to_qpsolvers())
    for name in ("W", "z", "lower", "upper"):
        np.testing.assert_array_equal(getattr(back, name), getattr(qp, name))


def test_from_qpsolvers_sparse_p_and_missing_bounds():
    problem = qpsolvers.Problem(spa.csc_matrix(np.eye(2)), np.array([1.0, -1.0]), ub=np.ones(2))
    qp = BoundQP.from_qpsolvers(problem)
    np.testing.assert_array_equal(qp.W, np.eye(2))
    np.testing.assert_array_equal(qp.lower, [-np.inf, -np.inf])
    np.testing.assert_array_equal(qp.upper, [1.0, 1.0])


@pytest.mark.parametrize(
    ("extra", "says"),
    [
        ({"G": np.eye(2), "h": np.ones(2)}, "sets G, h"),
        ({"A": np.ones((1, 2)), "b": np.ones(1)}, "sets A, b"),
    ],
)
def test_from_qpsolvers_rejects_linear_constraints(extra, says):
    problem = qpsolvers.Problem(np.eye(2), np.zeros(2), **extra)
    with pytest.raises(InputError, match=says):
        BoundQP.from_qpsolvers(problem)


def test_from_qpsolvers_rejects_an_empty_box():
    problem = qpsolvers.Problem(np.eye(2), np.zeros(2), lb=np.ones(2), ub=np.zeros(2))
    with pytest.raises(InputError, match="empty box"):
        BoundQP.from_qpsolvers(problem)


def test_solution_of_the_optimum_is_optimal_and_matches_a_solver_s_duals():
    scheme = Scheme(MDPR(), THETA_D)
    qp = scheme.qp(1.0, np.asarray(THETA0))  # early in the ramp: some bounds active, some not
    x = np.clip(-qp.z, qp.lower, qp.upper)
    assert 0 < np.sum(x != -qp.z) < qp.n
    solution = QPResult(x, 7, Status.SOLVED, 1e-6).to_solution(qp)
    assert solution.found and solution.is_optimal(1e-12)
    assert solution.primal_residual() == 0.0 and solution.dual_residual() == 0.0
    assert solution.duality_gap() < 1e-15
    assert solution.obj == pytest.approx(qp.objective(x))
    assert solution.extras == {"iterations": 7, "status": "solved"}
    daqp = qpsolvers.solve_problem(qp.to_qpsolvers(), "daqp")
    np.testing.assert_allclose(solution.z_box, daqp.z_box, atol=1e-12)
    np.testing.assert_allclose(solution.x, daqp.x, atol=1e-12)


def test_solution_measures_what_check_measures(rng):
    qp = _qp(rng)
    x_star = qpsolvers.solve_problem(qp.to_qpsolvers(), "daqp", primal_tol=1e-14).x
    for x in (x_star, x_star + 1e-4 * rng.standard_normal(qp.n)):
        solution = QPResult(x, 0, Status.SOLVED, 0.0).to_solution(qp)
        violation, dual, gap, *_ = residuals(qp.W, qp.z, qp.lower, qp.upper, x, 0.0)
        assert solution.primal_residual() == pytest.approx(violation, abs=1e-15)
        assert solution.dual_residual() == pytest.approx(dual, abs=1e-15)  # 0: all bounds finite
        assert solution.duality_gap() <= gap + 1e-12
    assert QPResult(x_star, 0, Status.SOLVED, 0.0).to_solution(qp).is_optimal(1e-9)
    assert not QPResult(x, 0, Status.SOLVED, 0.0).to_solution(qp).is_optimal(1e-6)


def test_missing_bound_leaves_the_gradient_in_the_dual_residual():
    qp = BoundQP(np.eye(2), np.array([1.0, 0.0]), np.array([0.5, -1.0]), np.array([2.0, 1.0]))
    qp = BoundQP(qp.W, qp.z, np.array([-np.inf, -1.0]), qp.upper)
    x = np.array([0.0, 0.0])  # g = (1, 0): needs the missing lower bound of x_1
    solution = QPResult(x, 0, Status.SOLVED, 0.0).to_solution(qp)
    assert solution.z_box[0] == 0.0 and solution.dual_residual() == pytest.approx(1.0)
    assert not solution.is_optimal(1e-3)


@pytest.mark.parametrize("status", [Status.FAILED, Status.MAX_ITER])
def test_failed_result_is_not_found(status):
    qp = BoundQP(np.eye(2), np.ones(2), -np.ones(2), np.ones(2))
    solution = QPResult(np.full(2, np.nan), 0, status, 0.1).to_solution(qp)
    assert solution.found is False and solution.x is None
    assert solution.primal_residual() == np.inf and not solution.is_optimal(1.0)
