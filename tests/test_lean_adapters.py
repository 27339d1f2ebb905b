"""The lean native adapters (issue 29): what their QPResult still carries, what they no longer
compute on the call, the JAX natives' one compile per shape, and the per-step loop's outside
clock. No timing asserts but one that a sleep is seen (a lower bound the sleep itself sets)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import statadj
from statadj import BoundQP, QPResult, Solver, Status
from statadj.model.paper import THETA0, THETA_D
from statadj.solvers import solver_specs
from statadj.solvers.backends import BACKENDS
from statadj.solvers.backends.result import AdapterResult
from statadj.solvers.own_residuals import own_residuals

PRESET = "high"
NATIVES = sorted(
    s.name
    for s in solver_specs()
    if s.name.endswith(".native") and not s.slow and s.name in statadj.available_solvers()
)


def _qps(k: int = 5, n: int = 6) -> list[BoundQP]:
    rng = np.random.default_rng(29)
    return [
        BoundQP(np.eye(n), rng.normal(size=n), -0.5 * np.ones(n), 0.5 * np.ones(n))
        for _ in range(k)
    ]


@pytest.mark.parametrize("name", NATIVES)
def test_a_native_result_carries_its_backends_own_clock(name):
    row = BACKENDS[name.removesuffix(".native")]
    solver = statadj.make_solver(name, preset=PRESET)
    for qp in _qps():
        result = solver.solve(qp)
        assert isinstance(result, QPResult) and result.status is Status.SOLVED
        assert result.bad_times() is None
        if row.native_own_clock:
            assert 0.0 < result.backend_time < math.inf, (name, result.backend_time)
        else:
            assert math.isnan(result.backend_time)


@pytest.mark.parametrize("name", NATIVES)
def test_own_residuals_are_computed_when_read_and_equal_the_eager_ones(name):
    solver = statadj.make_solver(name, preset=PRESET)
    qp = _qps(1)[0]
    result = solver.solve(qp)
    pending = result.__dict__.get("_residuals_of")
    if pending is None:  # a backend that returns no multipliers (gurobi, jaxopt_osqp)
        assert math.isnan(result.primal_residual) and math.isnan(result.duality_gap)
        return
    assert "primal_residual" not in result.__dict__  # not computed by the call
    _, x, z_box = pending
    z_box = z_box() if callable(z_box) else z_box
    expected = own_residuals(qp, result.x, np.asarray(z_box, dtype=np.float64))
    solver.solve(_qps(2)[1])  # another solve first: the result's own arrays must not change
    got = (result.primal_residual, result.dual_residual, result.duality_gap)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)
    assert result.dual_residual < 1e-6
    assert "_residuals_of" not in result.__dict__  # computed once, then kept


def test_a_native_result_is_frozen_and_compares_like_a_qpresult():
    result = statadj.make_solver("daqp.native", preset=PRESET).solve(_qps(1)[0])
    assert type(result) is AdapterResult
    with pytest.raises(AttributeError):
        result.x = np.zeros(6)
    assert result == result
    assert math.isnan(result.build_time) and math.isnan(result.backend_solve_time)


@pytest.mark.parametrize(
    "name, start",
    [(n, None) for n in ("daqp.native", "osqp.native", "proxqp.native", "pyqpmad.native", "e47")]
    + [("daqp.native", "cold"), ("osqp.native", "warm")],
)
def test_writing_into_the_x_handed_over_spoils_no_later_answer(name, start):
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed")
    qps = _qps(4)
    kept, fresh = (statadj.make_solver(name, preset=PRESET, start=start) for _ in range(2))
    for qp in qps:
        a, b = kept.solve(qp), fresh.solve(qp)
        np.testing.assert_allclose(a.x, b.x, atol=1e-9, rtol=0)
        a.x[:] = 1e3  # the caller's x; a warm start the solver reads is its own


def test_the_kept_x_is_handed_over_only_where_no_solve_reads_it_again():
    qp = _qps(1)[0]
    for name in ("daqp.native", "osqp.native", "pyqpmad.native"):  # each solve: a new x
        if name in statadj.available_solvers():
            hot = statadj.make_solver(name, preset=PRESET)
            assert hot.solve(qp).x is hot._x
    for name, start in (("daqp.native", "cold"), ("osqp.native", "warm"), ("proxqp.native", None)):
        if name not in statadj.available_solvers():
            continue
        solver = statadj.make_solver(name, preset=PRESET, start=start)
        result = solver.solve(qp)
        assert result.x is not solver._x and not np.shares_memory(result.x, solver._x)


def test_osqps_hot_arm_set_up_again_for_another_pattern_reads_no_x_of_the_callers():
    """A W with a nonzero where the set-up W had none: OSQP is set up again, warm-started from
    its multipliers alone, since the x it was handed last is the caller's to write into."""
    if "osqp.native" not in statadj.available_solvers():
        pytest.skip("osqp.native is not installed")
    qps = _qps(2)
    dense = np.full((6, 6), 0.1) + np.eye(6)
    second = BoundQP(dense, qps[1].z, qps[1].lower, qps[1].upper)
    hot, fresh = (statadj.make_solver("osqp.native", preset=PRESET) for _ in range(2))
    hot.solve(qps[0]).x[:] = np.nan  # the caller's x
    got = hot.solve(second)
    assert got.status is Status.SOLVED and hot._key is not None
    np.testing.assert_allclose(got.x, fresh.solve(second).x, atol=1e-6, rtol=0)


@pytest.mark.parametrize("name", ["pyqpmad.native"])
def test_after_a_failed_solve_the_next_answers_as_a_fresh_solver(name):
    """pyqpmad drops its model on a failure: the next call must set one up again, not take the
    kept model's one-test path."""
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed")
    W = np.eye(2)
    ok = BoundQP(W, np.array([0.5, -0.5]), -np.ones(2), np.ones(2))
    infeasible = BoundQP(W, np.array([0.5, -0.5]), np.ones(2), -np.ones(2))
    solver = statadj.make_solver(name, preset=PRESET)
    assert solver.solve(ok).status is Status.SOLVED
    assert solver.solve(infeasible).status is Status.FAILED
    again = solver.solve(ok)
    assert again.status is Status.SOLVED
    np.testing.assert_allclose(again.x, np.clip(-ok.z, ok.lower, ok.upper), atol=1e-9)


@pytest.mark.parametrize("name", NATIVES)
def test_the_hot_arms_kept_model_answers_as_a_fresh_one_through_a_new_w(name):
    """The one-test path (the same W array, the same n) and the general one (a new W array, a
    new n) both answer each QP as a solver that sees it first."""
    rng = np.random.default_rng(3)
    W2 = np.diag(rng.uniform(0.5, 2.0, 6))
    qps = _qps(3)
    qps += [BoundQP(W2, q.z, q.lower, q.upper) for q in _qps(3)]
    qps += _qps(2, n=4)
    solver = statadj.make_solver(name, preset=PRESET)
    for qp in qps:
        got = solver.solve(qp)
        want = statadj.make_solver(name, preset=PRESET).solve(qp)
        assert got.status is Status.SOLVED, (name, got.status)
        np.testing.assert_allclose(got.x, want.x, atol=1e-6, rtol=0)


def test_e47_reports_its_kernel_clock_as_its_own_and_drops_a_capped_iterate():
    solver = statadj.make_solver("e47", preset=PRESET)
    result = solver.solve(_qps(1)[0])
    assert result.backend_time == result.solve_time and 0.0 < result.backend_time < math.inf
    capped = statadj.E47Solver(max_iter=1)
    qp = BoundQP(np.eye(2), np.array([0.5, -0.5]), -np.ones(2), np.ones(2))
    assert capped.solve(qp).status is Status.MAX_ITER and capped._x is None


class _Sleeper(Solver):
    """Sleeps 2 ms a call and reports a nanosecond: the outside clock must see the sleep."""

    name = "sleeper"

    def __init__(self) -> None:
        self.inner = statadj.make_solver("exact")
        self.preset = "default"

    def solve(self, qp):
        time.sleep(0.002)
        r = self.inner.solve(qp)
        return QPResult(r.x, r.iterations, r.status, 1e-9, backend_time=1e-9)


def test_the_per_step_loop_records_the_outside_clock_not_the_report():
    traj = statadj.simulate(THETA0, THETA_D, solver=_Sleeper(), duration=0.05)
    assert (traj.solve_time >= 0.002).all(), traj.solve_time


def test_a_sequence_run_records_the_outside_clock_not_the_report():
    run = statadj.solve_sequence(_qps(3), _Sleeper())
    assert (run.solve_time >= 0.002).all() and (run.backend_time == 1e-9).all(), run.solve_time


def test_a_task_run_records_the_outside_clock_not_the_report():
    pytest.importorskip("pinocchio")
    from statadj.model.urdf import named_robot
    from statadj.runs.task_run import simulate_task

    panda = named_robot("panda")
    theta0 = (panda.theta_lo + panda.theta_hi) / 2
    run = simulate_task(panda, "panda_hand_tcp", np.array([0.4, 0.1, 0.5]), theta0,
                        solver=_Sleeper(), duration=0.05, position_only=True)  # fmt: skip
    assert (run.solve_time >= 0.002).all(), run.solve_time


@pytest.mark.integration
@pytest.mark.parametrize("name", ["qpax.native", "jaxopt_osqp.native"])
def test_a_jax_native_compiles_once_per_shape(name):
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed")
    import importlib

    module = importlib.import_module(f"statadj.solvers.backends.{name.removesuffix('.native')}_")
    preset = "mid"  # qpax does not converge at high (1e-9) here
    traces = module.TRACES
    first = statadj.make_solver(name, preset=preset)
    first.solve(_qps(1, n=5)[0])  # traced here unless an earlier test traced this shape
    after_first = sum(traces.values())
    for solver in (first, statadj.make_solver(name, preset=preset)):  # a new adapter too
        for qp in _qps(3, n=5):
            result = solver.solve(qp)
            assert result.status is Status.SOLVED
            np.testing.assert_allclose(result.x, np.clip(-qp.z, qp.lower, qp.upper), atol=1e-4)
    assert sum(traces.values()) == after_first  # every later call ran the compiled function
    statadj.make_solver(name, preset=preset).solve(_qps(1, n=2)[0])  # a shape no test uses
    assert sum(traces.values()) == after_first + 1


@pytest.mark.integration
def test_qtqp_native_exists_and_solves():
    if "qtqp.native" not in statadj.available_solvers():
        pytest.skip("qtqp is not installed")
    solver = statadj.make_solver("qtqp.native", preset=PRESET)
    for qp in _qps(3):
        result = solver.solve(qp)
        assert result.status is Status.SOLVED
        np.testing.assert_allclose(result.x, np.clip(-qp.z, qp.lower, qp.upper), atol=1e-6)


def test_osqp_without_its_compiled_solver_answers_through_the_class(monkeypatch):
    """An osqp whose OSQP class keeps no compiled solver with the calls each step makes is driven
    through the class's update and solve, to the same answers."""
    if "osqp.native" not in statadj.available_solvers():
        pytest.skip("osqp.native is not installed")
    from statadj.solvers.backends import osqp_

    qps = _qps(4)
    lean = statadj.make_solver("osqp.native", preset=PRESET)
    lean_x = [lean.solve(qp).x for qp in qps]
    assert lean._core is not None  # this osqp has one
    monkeypatch.setattr(osqp_, "_compiled_solver", lambda model: None)
    through = statadj.make_solver("osqp.native", preset=PRESET)
    for qp, x in zip(qps, lean_x, strict=True):
        np.testing.assert_allclose(through.solve(qp).x, x, atol=1e-9, rtol=0)
    assert through._core is None


def test_osqps_compiled_path_clips_infinite_bounds_as_the_class_does():
    if "osqp.native" not in statadj.available_solvers():
        pytest.skip("osqp.native is not installed")
    W = np.eye(3)
    lower, upper = np.array([-np.inf, -1.0, 0.2]), np.array([1.0, np.inf, np.inf])
    solver = statadj.make_solver("osqp.native", preset=PRESET)
    for z in (np.array([-3.0, 2.0, 0.5]), np.array([5.0, -7.0, -1.0])):
        qp = BoundQP(W, z, lower, upper)
        result = solver.solve(qp)
        assert result.status is Status.SOLVED
        np.testing.assert_allclose(result.x, np.clip(-z, lower, upper), atol=1e-6, rtol=0)
