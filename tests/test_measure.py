"""One benchmark run's columns: three clocks, own residuals, the correct-rate flag (issue 10)."""

import numpy as np
import pytest

import statadj
from benchmarks.measure import COLUMNS, E47_CLOCK, clock_of, run_one
from benchmarks.scenarios import paper_scenarios
from statadj import BoundQP, QPResult, Solver, Status
from statadj.solvers import SolverSpec
from statadj.solvers.backends import BACKENDS

SITUATION_2 = {s.name: s for s in paper_scenarios()}["situation-2"]
SOLVERS = [s for s in statadj.available_solvers() if s != "exact"]


def _has_own_clock(name: str) -> bool:
    row = BACKENDS.get(name.removesuffix(".native"))
    if row is None:
        return False
    return bool(row.native_own_clock if name.endswith(".native") else row.qpsolvers_clock)


@pytest.mark.parametrize("name", SOLVERS)
def test_each_backends_own_clock_is_read(name):
    # `low`: the preset at which every solver solves the first steps of Situation 2.
    row, _ = run_one(name, "low", SITUATION_2, 30)
    assert row["success"], row["failure"]
    assert set(row) <= set(COLUMNS)
    assert row["clock"] == clock_of(name)
    own = row.get("backend_time_median_us")
    if name == "e47":
        assert row["clock"] == E47_CLOCK and 0 < row["kernel_time_us"] < row["step_time_median_us"]
    elif _has_own_clock(name):
        assert row["clock"] and own is not None, "the backend keeps a clock, the column shows it"
        # Its own clock runs inside the interface's: the overhead share is in [0, 1].
        assert 0 < own <= row["step_time_median_us"] * 1.05
        assert 0.0 <= row["overhead_share"] <= 1.0
    else:
        assert own is None and row["overhead_share"] is None
    qpsolvers_row = name in BACKENDS
    assert (row.get("qpsolvers_build_median_us") is not None) == qpsolvers_row
    assert (row.get("qpsolvers_solve_median_us") is not None) == qpsolvers_row


@pytest.mark.parametrize("name", ["daqp.native", "osqp.native", "quadprog.native", "daqp"])
def test_own_multipliers_give_small_residuals_at_high(name):
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed")
    row, _ = run_one(name, "high", SITUATION_2, 50)
    assert row["success"], row["failure"]
    for col in ("own_primal_residual_max", "own_dual_residual_max", "own_duality_gap_max"):
        assert 0.0 <= row[col] < 1e-7, col
    # statadj's measures of the same answers sit beside them, within the checks' limit.
    assert 0.0 <= row["check_dual_residual_max"] <= 1e-8 and 0.0 <= row["check_gap_max"] <= 1e-8


def test_replay_columns_only_when_asked():
    row, _ = run_one("daqp.native", "high", SITUATION_2, 40, replay_repeats=2)
    assert row["replay_repeats"] == 2 and row["replay_failures"] == 0
    assert 0 < row["replay_backend_median_us"] <= row["replay_wall_median_us"]
    row, _ = run_one("daqp.native", "high", SITUATION_2, 40)
    assert "replay_wall_median_us" not in row


class _Liar(Solver):
    """Claims to have solved, with an answer just outside the box."""

    name = "liar"

    def __init__(self, preset="default", status=Status.SOLVED):
        self.status = status

    def solve(self, qp: BoundQP) -> QPResult:
        return QPResult(qp.upper + 1e-3, 1, self.status, 0.0)


@pytest.mark.parametrize("status, claimed", [(Status.SOLVED, True), (Status.FAILED, False)])
def test_a_claimed_but_rejected_answer_is_flagged(monkeypatch, status, claimed):
    from statadj import solvers

    spec = SolverSpec("liar", lambda preset="default": _Liar(preset, status), "statadj", "numpy")
    monkeypatch.setitem(solvers._REGISTRY, "liar", spec)
    row, _ = run_one("liar", "high", SITUATION_2, 5)
    assert not row["success"]
    assert row["claimed_but_invalid"] is claimed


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
