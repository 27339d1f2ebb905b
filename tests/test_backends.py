"""Every solver behind the common interface, validated independently (issue 3 acceptance)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import statadj
from statadj import BoundQP, QPResult, Solver, SolverError, Status
from statadj.model.paper import THETA0, THETA_D
from statadj.model.robot import MDPR
from statadj.qp.check import OPTIMALITY_SLACK, residuals, solve_checked
from statadj.qp.presets import PRESETS, acceptance
from statadj.scheme.adjustment import Scheme
from statadj.solvers import solver_specs
from statadj.solvers.backends import BACKENDS
from statadj.solvers.exact import exact_solution
from tests.tiers import sized

from .conftest import paper_run
from .test_simulate import TABLE_III

#: Every installed solver but those whose calls are slow (their backend says why: JAX compiling or
#: tracing again, an interior point in numpy: seconds a QP for some), too slow for these sweeps.
SLOW = {s.name for s in solver_specs() if s.slow and s.installed}
SOLVERS = [s for s in statadj.available_solvers() if s not in SLOW]

#: Solvers that must pass every random QP at a preset (the others must pass or raise SolverError).
#: Measured, not hoped for: ecos refuses infinite bounds; quadprog (through qpsolvers) fails on some
#: lower == upper boxes, which quadprog.native hands over as equalities; the first-order solvers
#: (osqp, proxqp, qpalm, scs and their natives) miss 1e-6 at their own defaults, as cvxopt does
#: once; qpalm and qpalm.native hit their iteration cap on 3 QPs at `high`; highs and highs.native
#: regularize the Hessian by 1e-7, which `high` sees.
_ALWAYS = {
    "e47",
    "exact",
    "daqp",
    "clarabel",
    "piqp",
    "piqp.native",
    "clarabel.native",
    "daqp.native",
    "quadprog.native",
    "gurobi",
    "gurobi.native",
    "pyqpmad",
    "pyqpmad.native",
}
_ACCURATE = _ALWAYS | {
    "cvxopt",
    "osqp",
    "proxqp",
    "scs",
    "osqp.native",
    "proxqp.native",
    "scs.native",
}
_MODERATE = {"highs", "qpalm", "highs.native", "qpalm.native"}
MUST_PASS_RANDOM = {
    "default": _ALWAYS | {"highs", "highs.native"},
    "high": _ACCURATE,
    "mid": _ACCURATE | _MODERATE,
    "low": _ACCURATE | _MODERATE,
}
#: Solvers that must run Situation 2 at ``high`` (the others must run it or raise SolverError):
#: every installed one but ecos (it solves the QP as an SOCP through qpsolvers and stalls at a gap
#: of about 1e-6 near the degenerate steps) and highs (its QP solver leaves coordinates whose
#: gradient is below about 1e-4 at zero once its 1e-7 Hessian regularization is lifted, and misses
#: 1e-9 with it); highs.native, HiGHS's own API, for the same reason (the Hessian regularization
#: leaves a complementarity gap of 1e-8 at step 136 at `high`, and 4e-5 once `mid` stops early).
MUST_PASS_SITUATION_2 = set(SOLVERS) - {"ecos", "highs", "highs.native"}
NATIVE_PAIRS = [(b.name, b.native_name) for b in BACKENDS.values() if b.identity.native]
#: How far a pair's raw answers may be apart on a QP of the exact run (1e-6 unless said): QTQP's
#: interior point, warm-started in qtqp.native and cold through qpsolvers, stops at another ε-KKT
#: point near a degenerate vertex (1.5e-6 apart with qtqp 0.0.7; their runs agree within 1e-6).
RAW_PAIR_ATOL = {"qtqp": 1e-5}


def random_bound_qp(rng: np.random.Generator, n: int) -> BoundQP:
    """Diagonal W; boxes mixing lower == upper, one-sided and two-sided infinite bounds, optima on
    the bounds and inside, and |z| up to 1e3."""
    w = np.where(rng.random() < 0.5, 1.0, rng.uniform(0.5, 2.0, size=n))
    z = rng.normal(scale=3.0, size=n) * np.where(rng.random(n) < 0.2, 300.0, 1.0)
    lower = rng.uniform(-2.0, 0.5, size=n)
    upper = lower + rng.uniform(0.0, 2.0, size=n)
    kind = rng.integers(0, 6, size=n)
    upper = np.where(kind == 1, lower, upper)
    lower = np.where((kind == 2) | (kind == 4), -np.inf, lower)
    upper = np.where((kind == 3) | (kind == 4), np.inf, upper)
    # kind 5: the unconstrained optimum exactly on a bound (a degenerate vertex).
    z = np.where(kind == 5, -w * lower, z)
    return BoundQP(np.diag(w * np.ones(n)), z, lower, upper).check()


@functools.cache
def random_qps() -> tuple[BoundQP, ...]:
    rng = np.random.default_rng(3)
    return tuple(random_bound_qp(rng, n) for n in [1, 2, 3, 6, 6, 6, 10, 17, 30, 50] * 3)


@pytest.mark.slow
@pytest.mark.parametrize("preset", sized(PRESETS))
@pytest.mark.parametrize("name", sized(SOLVERS))
def test_random_qps_solved_within_tolerance_or_reported(name, preset):
    solver = statadj.make_solver(name, preset=preset)
    eps = acceptance(preset)
    failures = []
    for i, qp in enumerate(random_qps()):
        solver.reset()  # independent problems: each one a new sequence
        try:
            result = solve_checked(solver, qp, step=i)
        except SolverError as err:
            assert err.solver == name and err.step == i and err.qp is qp
            failures.append(str(err))
            continue
        # Checked again here, independently of statadj.qp.check: inside the box to ε, and, by
        # convexity, f(x) − f(x*) ≤ gᵀ(x − x*) ≤ limit · (1 + ‖x − x*‖₁) for an ε-KKT point.
        x, x_star = result.x, exact_solution(qp)
        limit = OPTIMALITY_SLACK * eps * max(1.0, np.abs(qp.z).max())
        assert result.success
        assert (x >= qp.lower - eps).all() and (x <= qp.upper + eps).all()
        excess = qp.objective(x) - qp.objective(x_star)
        roundoff = 1e-13 * max(1.0, abs(qp.objective(x_star)))
        assert excess <= limit * (1.0 + np.abs(x - x_star).sum()) + roundoff
    if name in MUST_PASS_RANDOM[preset]:
        assert not failures, failures[:3]


@functools.cache
def situation_2(name: str) -> statadj.Trajectory:
    return statadj.simulate(THETA0, THETA_D, lam=1.0, tau=10.0, solver=name, preset="high")


@pytest.mark.slow
@pytest.mark.parametrize("name", sized(SOLVERS))
def test_situation_2_at_high_matches_exact_or_reports(name):
    try:
        traj = situation_2(name)
    except SolverError as err:
        assert name not in MUST_PASS_SITUATION_2, str(err)
        assert err.solver == name and err.step is not None and err.qp is not None
        return
    assert traj.params["preset"] == "high"
    joints = [0, 2, 3, 4, 5]
    np.testing.assert_allclose(traj.final_error[joints], TABLE_III[(1.0, 10.0)][joints], rtol=0.03)
    exact = paper_run(1.0, 10.0, True, "exact")
    np.testing.assert_allclose(traj.theta, exact.theta, atol=1e-6, rtol=0)


@functools.cache
def situation_2_qps() -> list[BoundQP]:
    exact = paper_run(1.0, 10.0, True, "exact")
    scheme = Scheme(MDPR(), THETA_D, lam=1.0, tau=10.0)
    return [scheme.qp(t, theta) for t, theta in zip(exact.t[:-1], exact.theta[:-1], strict=True)]


@pytest.mark.slow
@pytest.mark.parametrize("base,native", sized(NATIVE_PAIRS))
def test_native_and_qpsolvers_counterpart_agree_at_high(base, native):
    if base not in SOLVERS or native not in SOLVERS:
        pytest.skip(f"{base} or {native} is not installed or is slow (seconds a call: SLOW)")
    # Same trajectories: where both pass validation, compare the runs ...
    runs = {}
    for name in (base, native):
        try:
            runs[name] = situation_2(name).theta
        except SolverError as err:
            runs[name] = err.step
    if isinstance(runs[base], np.ndarray) and isinstance(runs[native], np.ndarray):
        np.testing.assert_allclose(runs[native], runs[base], atol=1e-6, rtol=0)
    else:
        assert runs[base] == runs[native], runs  # both fail, at the same step
    # ... and compare their raw answers on every QP of the exact run, validated or not.
    a, b = (statadj.make_solver(name, preset="high") for name in (base, native))
    for qp in situation_2_qps():
        xa, xb = a.solve(qp), b.solve(qp)
        assert xa.success and xb.success
        np.testing.assert_allclose(xb.x, xa.x, atol=RAW_PAIR_ATOL.get(base, 1e-6), rtol=0)


def test_proxqp_native_is_not_stale_after_bound_changes():
    """proxsuite's warm start from its previous result can return a stale x: ours may not."""
    if "proxqp.native" not in SOLVERS:
        pytest.skip("proxsuite is not installed")
    solver = statadj.make_solver("proxqp.native", preset="high")
    rng = np.random.default_rng(7)
    W = np.eye(6)
    for step in range(200):
        lower = rng.uniform(-1.0, 0.0, size=6) * (step % 3 != 0)
        upper = lower + rng.uniform(0.0, 1.0, size=6)
        qp = BoundQP(W, rng.normal(size=6), lower, upper)
        x = solve_checked(solver, qp, step=step).x
        np.testing.assert_allclose(x, exact_solution(qp), atol=1e-8, rtol=0)


class _Fixed(Solver):
    """Returns a fixed answer, or raises, whatever the QP."""

    name = "fixed"

    def __init__(self, answer):
        self.answer = answer

    def solve(self, qp):
        if isinstance(self.answer, Exception):
            raise self.answer
        x = self.answer(qp) if callable(self.answer) else self.answer
        return QPResult(x, 1, Status.SOLVED, 0.0)


BAD_ANSWERS = {
    "None": (None, "no answer"),
    "NaN": (lambda qp: np.full(qp.n, np.nan), "invalid"),
    "wrong shape": (np.zeros(3), "no answer"),
    "outside the bounds": (lambda qp: qp.upper + 1e-3, "invalid"),
    "wrong optimum": (lambda qp: np.clip(-qp.z, qp.lower, qp.upper) * 0.99, "invalid"),
    "raises": (RuntimeError("backend exploded"), "raised"),
}


@pytest.mark.parametrize("case", sorted(BAD_ANSWERS))
def test_every_bad_answer_is_a_solver_error(case):
    answer, status = BAD_ANSWERS[case]
    with pytest.raises(SolverError) as info:
        # No ramp, so that the bounds and the optimum are nonzero at step 0.
        statadj.simulate(THETA0, THETA_D, solver=_Fixed(answer), ramp=False, duration=0.1)
    err = info.value
    assert err.solver == "fixed" and err.step == 0 and err.qp is not None and err.qp.n == 6
    assert err.status == status


def test_a_wrong_answer_within_high_tolerance_is_accepted_only_there():
    qp = BoundQP(np.eye(3), np.array([0.5, -3.0, 0.1]), -np.ones(3), np.ones(3))
    close = _Fixed(lambda qp: exact_solution(qp) + np.array([5e-9, 0.0, 0.0]))
    assert solve_checked(close, qp, eps=1e-9).success
    close.answer = lambda qp: exact_solution(qp) + np.array([5e-7, 0.0, 0.0])
    with pytest.raises(SolverError, match="complementarity gap .* distance to the exact optimum"):
        solve_checked(close, qp, eps=1e-9)


def test_residuals_kernel_matches_numpy(rng):
    for n in [2, 6, 20]:
        for diagonal in (True, False):
            a = rng.normal(size=(n, n))
            W = np.diag(rng.uniform(0.5, 2.0, n)) if diagonal else a @ a.T + np.eye(n)
            qp = BoundQP(W, rng.normal(size=n), -rng.uniform(0, 1, n), rng.uniform(0, 1, n))
            qp = BoundQP(qp.W, qp.z, np.where(rng.random(n) < 0.2, -np.inf, qp.lower), qp.upper)
            x = rng.normal(size=n)
            tol = 0.3
            violation, dual, gap, kkt, distance, limit = residuals(
                qp.W, qp.z, qp.lower, qp.upper, x, tol
            )
            assert limit == tol * max(1.0, np.abs(qp.z).max())
            assert violation == pytest.approx(max(0.0, qp.bound_violation(x)))
            assert kkt == pytest.approx(np.abs(qp.natural_residual(x)).max())
            g = qp.W @ x + qp.z
            needs = np.abs(g) > limit  # these need the multiplier of the bound g points to
            slack = np.where(g > 0, x - qp.lower, qp.upper - x)
            unbalanced = needs & np.isinf(slack)
            assert dual == (np.abs(g[unbalanced]).max() if unbalanced.any() else 0.0)
            balanced = needs & ~np.isinf(slack)
            assert gap == pytest.approx((np.abs(g) * np.maximum(slack, 0))[balanced].sum())
            if diagonal:
                assert distance == pytest.approx(np.abs(x - exact_solution(qp)).max())
            else:
                assert distance == -1.0


def test_a_degenerate_interior_point_answer_is_accepted():
    # x*_1 on its lower bound with a zero multiplier: an answer √ε inside is an ε-solution.
    qp = BoundQP(np.eye(2), np.array([0.0, -0.5]), np.zeros(2), np.ones(2))
    near = _Fixed(lambda qp: np.array([3e-5, 0.5]))
    assert solve_checked(near, qp, eps=1e-9).success
    near.answer = lambda qp: np.array([3e-4, 0.5])  # its gap 9e-8 is beyond 10ε
    with pytest.raises(SolverError, match="complementarity gap"):
        solve_checked(near, qp, eps=1e-9)


def test_a_wrong_answer_for_a_general_spd_w_is_caught_by_the_kkt_residual():
    W = np.array([[2.0, 1.0], [1.0, 2.0]])
    qp = BoundQP(W, np.array([0.3, -0.3]), -np.ones(2), np.ones(2))
    x_star = np.linalg.solve(W, -qp.z)  # inside the box
    assert solve_checked(_Fixed(lambda qp: x_star), qp, eps=1e-9).success
    with pytest.raises(SolverError, match="complementarity gap"):
        solve_checked(_Fixed(lambda qp: x_star + 1e-6), qp, eps=1e-9)


@pytest.mark.parametrize("row", list(BACKENDS.values()), ids=list(BACKENDS))
def test_backend_table_drives_both_adapters(row):
    """The table's time limit, tolerances and options reach the qpsolvers and native adapters."""
    from statadj.solvers.backends import STEP_TIME_LIMIT, backend_options

    limit = row.options.time_limit_options(STEP_TIME_LIMIT)
    tolerances = backend_options(row.name, "high")
    wanted = {
        row.name: (
            {**row.options.qpsolvers, **limit, **tolerances},
            row.starts.qpsolvers.warm_primal,
        ),
        row.native_name: ({**limit, **tolerances}, row.native_warm),
    }
    for name, (expected, warm) in wanted.items():
        if not name:
            continue  # no native adapter
        if name not in statadj.available_solvers():  # building one is cheap, even a SLOW one
            pytest.skip(f"{name} is not installed")
        solver = statadj.make_solver(name, preset="high")
        options = solver.settings if name.endswith(".native") else solver.options
        assert {k: options.get(k) for k in expected} == expected, name
        assert solver.warm_starts == warm, name


def test_daqp_native_is_hot_started_from_the_previous_active_set():
    if "daqp.native" not in SOLVERS:
        pytest.skip("daqp is not installed")
    import daqp

    rng = np.random.default_rng(0)
    n = 30
    a = rng.normal(size=(n, n))
    W = a @ a.T + np.eye(n)
    z0 = 5.0 * rng.normal(size=n)
    solver = statadj.make_solver("daqp.native", preset="high")
    hot, cold = [], []
    for k in range(60):  # a slowly drifting z: the active set changes little from step to step
        qp = BoundQP(W, z0 + 0.01 * k * rng.normal(size=n), -np.ones(n), np.ones(n))
        result = solve_checked(solver, qp, step=k)
        hot.append(result.iterations)
        x, _, _, info = daqp.solve(W, qp.z, np.zeros((0, n)), qp.upper, qp.lower)
        cold.append(info["iterations"])
        np.testing.assert_allclose(result.x, x, atol=1e-9)
    assert np.mean(hot[1:]) < 0.8 * np.mean(cold[1:])
