"""One benchmark run's columns: the clocks, own residuals, the correct-rate flag (issue 10);
E47 through Solver.solve and in the compiled engine, timed as each runs (issue 19); one outside
clock for every solver, the own clock beside it and flagged when it cannot be true (issue 29)."""

import numpy as np
import pytest

import statadj
from benchmarks.bench_entries import E47_CLOCK, E47_ENGINE, E47_ENGINE_CLOCK, NO_CALL_CLOCK, entry
from benchmarks.measure import COLUMNS, run_one
from benchmarks.scenarios import conditioned_scenarios, paper_scenarios
from statadj import BoundQP, QPResult, Solver, Status
from statadj.solvers import SolverSpec
from statadj.solvers.backends import BACKENDS
from statadj.solvers.backends.shared import jax_float64
from statadj.solvers.e47 import E47Solver
from tests.solver_registry import with_solvers
from tests.tiers import sized

SITUATION_2 = {s.name: s for s in paper_scenarios()}["situation-2"]
SOLVERS = [s for s in statadj.available_solvers() if s != "exact"] + [E47_ENGINE]


def _has_own_clock(name: str) -> bool:
    row = BACKENDS.get(name.removesuffix(".native"))
    if row is None:
        return False
    return bool(row.native_own_clock if name.endswith(".native") else row.clocks.qpsolvers)


def _steps(name: str) -> int:
    """30 steps, but 5 for a JAX backend: jaxopt compiles its solve anew at every qpsolvers call
    (about 2 s a step here), and 5 steps show its clock as well."""
    row = BACKENDS.get(name.removesuffix(".native"))
    return 5 if row is not None and row.identity.prepare is jax_float64 else 30


@pytest.mark.slow
@pytest.mark.parametrize("name", sized(SOLVERS))
def test_each_backends_own_clock_is_read(name):
    # `low`: the preset at which every solver solves the first steps of Situation 2.
    steps = _steps(name)
    row = run_one(name, "low", SITUATION_2, steps).row.cells()
    assert row["success"], row["failure"]
    assert set(row) <= set(COLUMNS)
    assert row["clock"] == entry(name).clock
    own = row.get("backend_time_median_us")
    if entry(name).solver == "e47":
        assert row["clock"] == (E47_CLOCK if name == "e47" else E47_ENGINE_CLOCK)
        # E47's own clock, its kernel per QP, is a column like any backend's.
        assert 0 < own and row["backend_time_max_us"] >= own
    elif _has_own_clock(name):
        assert row["clock"] and own is not None, "the backend keeps a clock, the column shows it"
        # Its own clock runs inside the outside clock's call.
        assert 0 < own <= row["step_time_median_us"]
    else:
        assert own is None and row["backend_time_max_us"] is None
    if name != E47_ENGINE:  # a clock timed inside the call: never above the outside clock
        assert row["own_clock_flag"] == "", row["own_clock_flag"]
    qpsolvers_row = name in BACKENDS  # E47_ENGINE is no registry name, so no qpsolvers row
    # pyqpmad's qpsolvers adapter records none
    qpsolvers_row = qpsolvers_row and BACKENDS[name].clocks.qpsolvers_times
    assert (row.get("qpsolvers_build_median_us") is not None) == qpsolvers_row
    assert (row.get("qpsolvers_solve_median_us") is not None) == qpsolvers_row


@pytest.mark.parametrize("name", ["daqp.native", "osqp.native", "quadprog.native", "daqp"])
def test_own_multipliers_give_small_residuals_at_high(name):
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed")
    row = run_one(name, "high", SITUATION_2, 50).row.cells()
    assert row["success"], row["failure"]
    for col in ("own_primal_residual_max", "own_dual_residual_max", "own_duality_gap_max"):
        assert 0.0 <= row[col] < 1e-7, col
    # statadj's measures of the same answers sit beside them, within the checks' limit.
    assert 0.0 <= row["check_dual_residual_max"] <= 1e-8 and 0.0 <= row["check_gap_max"] <= 1e-8


class _Calls:
    """Wraps E47Solver.solve to keep the solve_time of each call."""

    def __init__(self, monkeypatch):
        self.times = []
        solve = E47Solver.solve

        def spy(solver, qp):
            result = solve(solver, qp)
            self.times.append(result.solve_time)
            return result

        monkeypatch.setattr(E47Solver, "solve", spy)


def test_e47s_per_call_row_is_timed_from_outside_each_solver_solve_call(monkeypatch):
    calls = _Calls(monkeypatch)
    run = run_one("e47", "high", SITUATION_2, 40, trace=True)
    row, trace = run.row.cells(), run.trace
    assert row["success"], row["failure"]
    # One outside time per step, each at least the kernel call the solver timed inside it.
    assert len(calls.times) == 40 and trace["solve_time"].shape == (40,)
    assert (trace["solve_time"] >= np.array(calls.times)).all()
    assert row["step_time_median_us"] == pytest.approx(1e6 * np.median(trace["solve_time"]))
    # The own clock is the kernel calls' own times, the same statistic as the outside clock's.
    assert row["backend_time_median_us"] == pytest.approx(1e6 * np.median(calls.times))
    assert row["backend_time_median_us"] <= row["step_time_median_us"]
    assert row["own_clock_flag"] == ""


def test_e47_engine_row_is_a_share_of_the_compiled_run(monkeypatch):
    calls = _Calls(monkeypatch)
    run = run_one(E47_ENGINE, "high", SITUATION_2, 40, trace=True, replay_repeats=2)
    row, trace = run.row.cells(), run.trace
    assert row["success"], row["failure"]
    assert calls.times == []  # the engine never goes through Solver.solve
    share = trace["solve_time"]
    assert (share == share[0]).all() and share.shape == (40,)  # the run's wall time / steps
    assert row["step_time_median_us"] == row["step_time_p99_us"] == row["step_time_max_us"]
    assert row["clock"] == E47_ENGINE_CLOCK and row["clock"].startswith(NO_CALL_CLOCK)
    assert row["package"] == "statadj" and row["backend_time_median_us"] > 0
    assert row["replay_wall_median_us"] is None  # no per-QP call to replay


def test_e47_engine_own_clock_is_the_kernel_for_the_runs_w(monkeypatch):
    import benchmarks.measure as measure

    seen = []

    def kernel_times(qps, kind, tol, max_iter, repeats):
        seen.append((kind, qps[0].W))
        return np.full(len(qps), 1e-7)

    monkeypatch.setattr(measure, "e47_kernel_times", kernel_times)
    cond = conditioned_scenarios()[0]
    for scenario, kind in ((SITUATION_2, "identity"), (cond, "constant")):
        row = run_one(E47_ENGINE, "high", scenario, 20).row.cells()
        assert row["success"] and row["backend_time_median_us"] == pytest.approx(0.1)
        assert seen[-1][0] == kind
        W = np.eye(6) if scenario.weight is None else np.array(scenario.weight)
        np.testing.assert_array_equal(seen[-1][1], W)


def test_replay_columns_only_when_asked(monkeypatch):
    import sys
    import types

    # The binding floors (benchmarks.floors) are another test's: here none, so blank columns.
    import benchmarks

    fake = types.SimpleNamespace(has_floor=lambda solver: False, floor=None)
    monkeypatch.setitem(sys.modules, "benchmarks.floors", fake)
    monkeypatch.setattr(benchmarks, "floors", fake, raising=False)  # once imported, read here
    row = run_one("daqp.native", "high", SITUATION_2, 40, replay_repeats=2).row.cells()
    assert row["floor_median_us"] is None and row["adapter_overhead_us"] is None
    assert row["replay_repeats"] == 2 and row["replay_failures"] == 0
    assert 0 < row["replay_backend_median_us"] <= row["replay_wall_median_us"]
    assert row["load_1min"] >= 0
    row = run_one("daqp.native", "high", SITUATION_2, 40).row.cells()
    assert row["replay_wall_median_us"] is None


class _Liar(Solver):
    """Claims to have solved, with an answer just outside the box."""

    name = "liar"

    def __init__(self, preset="default", status=Status.SOLVED):
        self.preset, self.status = preset, status

    def solve(self, qp: BoundQP) -> QPResult:
        return QPResult(qp.upper + 1e-3, 1, self.status, 0.0)


@pytest.mark.parametrize("status, claimed", [(Status.SOLVED, True), (Status.FAILED, False)])
def test_a_claimed_but_rejected_answer_is_flagged(monkeypatch, status, claimed):

    spec = SolverSpec("liar", lambda preset="default": _Liar(preset, status), "statadj", "numpy")
    with_solvers(monkeypatch, spec)
    row = run_one("liar", "high", SITUATION_2, 5).row.cells()
    assert not row["success"]
    assert row["claimed_but_invalid"] is claimed


def test_a_failed_row_is_text_and_its_qp_travels_beside_it(monkeypatch):
    """A failure is text in the row; the SolverError with the failing QP is the RunResult's own
    field (the store saves it for ``statadj replay``); ``after_run`` is called once, when the
    timed simulation ends, whether it returned or raised."""
    liar = SolverSpec(
        "liar", lambda preset="default": _Liar(preset, Status.SOLVED), "statadj", "numpy"
    )
    with_solvers(monkeypatch, liar)
    ended = []
    failed = run_one("liar", "high", SITUATION_2, 5, after_run=lambda: ended.append("liar"))
    assert not failed.row.success and isinstance(failed.row.failure, str)
    assert "error" not in failed.row.cells() and failed.trace is None
    assert isinstance(failed.failure, statadj.SolverError) and failed.failure.qp is not None
    assert str(failed.failure) == failed.row.failure
    solved = run_one("exact", "high", SITUATION_2, 5, after_run=lambda: ended.append("exact"))
    assert solved.row.success and solved.failure is None
    assert ended == ["liar", "exact"]


def test_residuals_of_own_multipliers_match_qpsolvers():
    qpsolvers = pytest.importorskip("qpsolvers")
    from statadj.solvers.own_residuals import own_residuals

    rng = np.random.default_rng(4)
    W = np.diag(rng.uniform(0.5, 2.0, 5))
    z, lower, upper = rng.normal(size=5), -rng.uniform(0, 1, 5), rng.uniform(0, 1, 5)
    lower[1] = -np.inf
    x = rng.normal(size=5)
    z_box = rng.normal(size=5)
    sol = qpsolvers.Solution(qpsolvers.Problem(W, z, lb=lower, ub=upper))
    sol.found, sol.x, sol.z_box = True, x, z_box
    sol.y, sol.z = np.empty(0), np.empty(0)
    ours = own_residuals(BoundQP(W, z, lower, upper), x, z_box)
    theirs = (sol.primal_residual(), sol.dual_residual(), sol.duality_gap())
    np.testing.assert_allclose(ours, theirs, rtol=1e-12)
