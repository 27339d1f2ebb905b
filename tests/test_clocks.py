"""The outside clock ranks every solver alike; what a solver reports of itself is held against
it and flagged (issue 29); the deadline, the binding floor's columns and the slices."""

from __future__ import annotations

import sys
import time
import types

import numpy as np
import pytest

import benchmarks
import benchmarks.measure as measure
from benchmarks.__main__ import main
from benchmarks.clocks import OutsideClock, StepClocks, own_flag, own_times
from benchmarks.matrix import SLICE_PRESET, SLICE_STEPS, Matrix, slices
from benchmarks.options import default_solvers
from benchmarks.policy import Treatment, reason
from benchmarks.scenarios import paper_scenarios
from statadj import QPResult, Solver, Status
from statadj.solvers import SolverSpec, make_solver, solver_specs
from tests.solver_registry import with_solvers

SITUATION_2 = {s.name: s for s in paper_scenarios()}["situation-2"]


class _Sleeper(Solver):
    """Answers the exact clip (W = I), sleeping 2 ms a call and reporting 1 ns."""

    name = "sleeper"

    def __init__(self, preset="default"):
        self.preset = preset

    def solve(self, qp):
        time.sleep(2e-3)
        return QPResult(np.clip(-qp.z, qp.lower, qp.upper), 1, Status.SOLVED, 1e-9)


@pytest.fixture
def sleeper(monkeypatch):

    spec = SolverSpec("sleeper", _Sleeper, "statadj", "numpy", description="test only: sleeps")
    with_solvers(monkeypatch, spec)


def test_a_solver_that_sleeps_and_reports_a_nanosecond_is_timed_by_its_sleep(sleeper):
    row = measure.run_one("sleeper", "high", SITUATION_2, 10).row.cells()
    assert row["success"], row["failure"]
    assert row["step_time_median_us"] >= 2000.0  # the outside clock sees the sleep
    assert row["own_clock_flag"] == "far below outside clock (10 steps)"
    # It reports no backend clock: its own-clock columns are blank, its report is flagged.
    assert row["backend_time_median_us"] is None


def test_a_deadline_below_every_step_misses_every_step(sleeper):
    row = measure.run_one("sleeper", "high", SITUATION_2, 10, deadline=1e-3).row.cells()
    assert row["deadline_misses"] == 10 and row["deadline_us"] == pytest.approx(1000.0)
    row = measure.run_one("sleeper", "high", SITUATION_2, 10, deadline=1.0).row.cells()
    assert row["deadline_misses"] == 0


def test_e47s_outside_clock_is_at_least_its_kernel_report_on_every_call():
    timed = OutsideClock(make_solver("e47", preset="high"))
    traj = SITUATION_2.simulate(timed, 40, 0.01, engine="stepwise")
    clocks = own_times(timed.results, "e47", timed.outside)
    assert clocks.outside.shape == clocks.own.shape == (40,)
    assert (clocks.outside >= clocks.own).all() and (clocks.own > 0).all()
    assert own_flag(clocks) == ""
    np.testing.assert_array_equal(np.array([r.x for r in timed.results]), traj.theta_dot)


def _clocks(solve, backend, outside):
    return StepClocks(
        np.array(outside, float), np.array(backend, float), np.column_stack([solve, backend])
    )


@pytest.mark.parametrize(
    "solve, backend, flag",
    [
        ([1e-6, 2e-6, 1e-6], [np.nan] * 3, ""),  # no backend clock is no fault
        ([1e-6, 2e-6, 1e-6], [5e-7, 5e-7, 5e-7], ""),
        ([1e-6, 2e-6, 1e-6], [5e-7, -1e-7, 5e-7], "negative (1 step)"),
        ([1e-6, 2e-6, 1e-6], [5e-7, np.inf, np.inf], "not finite (2 steps)"),
        ([np.nan, 2e-6, 1e-6], [np.nan] * 3, "not finite (1 step)"),
        ([1e-6, 2e-5, 1e-6], [5e-7, 5e-7, 3e-5], "above outside clock (2 steps)"),
        ([1e-9, 1e-9, 2e-6], [np.nan] * 3, "far below outside clock (2 steps)"),
        ([1e-9, 1e-9, 1e-9], [-1.0, 1e-9, 1e-9], "negative (1 step); far below outside clock"),
    ],
)
def test_own_flag_names_each_report_that_cannot_be_true(solve, backend, flag):
    got = own_flag(_clocks(solve, backend, [1e-5, 1e-5, 1e-5]))
    assert got.startswith(flag) and (flag != "" or got == "")


def test_e47s_own_clock_is_its_solve_time_and_a_backends_its_backend_time(sleeper):
    results = [QPResult(np.zeros(1), 1, Status.SOLVED, 3e-6, backend_time=1e-6)]
    assert own_times(results, "daqp.native", [4e-6]).own[0] == 1e-6
    bare = [QPResult(np.zeros(1), 1, Status.SOLVED, 3e-6)]
    assert own_times(bare, "e47", [4e-6]).own[0] == 3e-6
    assert np.isnan(own_times(bare, "sleeper", [4e-6]).own[0])


def test_the_floor_and_the_adapter_go_in_turn_over_the_same_qps(monkeypatch):
    """The floors module (benchmarks.floors) replaced by one that records its calls: A, B, A, B;
    the adapter's side is the replay's hot pass (its answers checked after the pass)."""
    order = []
    hot_pass = measure.replay

    def replay(solver, preset, qps, repeats):
        order.append("adapter")
        return hot_pass(solver, preset, qps, repeats)

    def floor(solver, qps, preset):
        order.append("floor")
        return types.SimpleNamespace(solver=solver, times=np.full(len(qps), 1e-6), what="fake")

    fake = types.SimpleNamespace(has_floor=lambda s: s == "e47", floor=floor)
    monkeypatch.setitem(sys.modules, "benchmarks.floors", fake)
    monkeypatch.setattr(benchmarks, "floors", fake, raising=False)
    monkeypatch.setattr(measure, "replay", replay)
    qps = SITUATION_2.recorded_qps(SITUATION_2.simulate("e47", 20, 0.01))
    order.clear()
    got = measure._floor_measures("e47", "high", qps, 2)
    assert order == ["floor", "adapter", "floor", "adapter"]
    assert got["floor_median_us"] == pytest.approx(1.0)
    assert got["adapter_overhead_us"] > -1.0  # the adapter's median minus the floor's
    assert measure._floor_measures("daqp.native", "high", qps, 2) == {}  # no floor: blank


@pytest.mark.parametrize(
    "value", ["0", "-0.01", "nan", "inf", "61", "ten", "1e400"], ids=lambda v: f"deadline={v}"
)
def test_a_bad_deadline_is_one_line_and_exit_2(value, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--deadline", value, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "--deadline" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_a_slow_backend_runs_a_labelled_slice_and_the_rest_are_whole():
    slow = sorted(slices([s.name for s in solver_specs()]))
    # Every backend the policy says is too slow for the whole matrix (qpax, jaxopt_osqp, qtqp,
    # ...: benchmarks/policy.py), and no other.
    assert slow and all(reason(s, Treatment.SLICE) for s in slow)
    assert "e47" not in slow and "daqp.native" not in slow
    scenarios = tuple(paper_scenarios())
    matrix = Matrix(("e47", slow[0]), ("default", "high", "low"), scenarios, slices=frozenset(slow))
    keys = [k for k in matrix.keys() if k[0] == slow[0]]
    assert len(keys) == 2 and {k[1] for k in keys} == {SLICE_PRESET}
    assert all(k[3] <= SLICE_STEPS for k in keys)
    assert matrix.slice_label(slow[0]).startswith("first ") and matrix.slice_label("e47") == ""
    assert len([k for k in matrix.keys() if k[0] == "e47"]) > len(keys)


def test_the_default_matrix_has_every_installed_solver_but_the_oracle():
    listed = [s.name for s in solver_specs() if s.installed and not s.unusable_reason]
    ours = set(default_solvers())
    missing = [s for s in listed if s != "exact" and s not in ours]
    discovered = {s.name for s in solver_specs() if s.discovered}
    assert set(missing) <= discovered, missing


def test_the_deadline_option_reaches_every_run_of_the_matrix():
    from benchmarks.__main__ import _matrix
    from benchmarks.options import parser

    p = parser()
    args = ["--deadline", "0.002", "--solvers", "e47", "--presets", "high"]
    matrix = _matrix(p, p.parse_args(args))
    assert matrix.deadline == 0.002 and matrix.describe()["deadline"] == 0.002
    default = _matrix(p, p.parse_args(["--solvers", "e47", "--presets", "high"]))
    assert default.deadline == 0.01  # h


class _FailsSecond(_Sleeper):
    """Sleeps 2 ms a call; its second answer is outside the box."""

    name = "fails-second"

    def __init__(self, preset="default"):
        super().__init__(preset)
        self.calls = 0

    def solve(self, qp):
        result = super().solve(qp)
        self.calls += 1
        if self.calls == 2:
            return QPResult(qp.upper + 1.0, 1, Status.SOLVED, 1e-9)
        return result


def test_a_failed_slice_keeps_the_time_of_its_calls(monkeypatch):

    spec = SolverSpec("fails-second", _FailsSecond, "statadj", "numpy", description="test only")
    with_solvers(monkeypatch, spec)
    row = measure.run_one(
        "fails-second", "high", SITUATION_2, 10, slice_label="first 10 steps"
    ).row.cells()
    assert not row["success"] and row["failed_step"] == 1 and row["slice"] == "first 10 steps"
    assert row["step_time_median_us"] >= 2000.0  # two calls, the failing one included
    whole = measure.run_one("fails-second", "high", SITUATION_2, 10).row.cells()
    assert not whole["success"] and whole["step_time_median_us"] is None  # no slice: no time
