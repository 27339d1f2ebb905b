"""Every bench.csv column means what its name says (issue 22, items 6 and 8): each is recomputed
here independently of measure.py on a short run of each family (``run_one``, 40 steps)."""

import math

import numpy as np
import pytest

from benchmarks.families import family_scenarios
from benchmarks.measure import HIST_EDGES_US, run_one
from benchmarks.results import Results
from benchmarks.summary import correct_rates, rank_by_clock
from statadj import QPResult, Solver, Status
from statadj.model.paper import H
from statadj.solvers import make_solver
from tests.tiers import sized

STEPS = 40
#: One scenario per family (the urdf one needs the robots extra).
NAMES = {
    "paper": "situation-2",
    "weighted": "inertia-situation-2",
    "conditioned": "cond-1e3",
    "urdf": "panda-0-000",
}


def scenario(family: str):
    """The family's scenario of :data:`NAMES`."""
    if family == "urdf":
        pytest.importorskip("pinocchio")
    return {s.name: s for s in family_scenarios([family])}[NAMES[family]]


@pytest.fixture(scope="module", params=list(NAMES))
def e47_run(request):
    """E47 through ``Solver.solve`` at ``high``: its row and its trace (per-step times, error)."""
    run = run_one("e47", "high", scenario(request.param), STEPS, trace=True)
    return run.row.cells(), run.trace


def test_step_time_percentiles_and_max_are_of_the_steps(e47_run):
    row, trace = e47_run
    us = np.sort(trace["solve_time"].astype(np.float64)) * 1e6  # the trace keeps float32
    assert len(us) == row["n_steps"] == STEPS
    # p99.9 by its definition (linear interpolation between the order statistics around it).
    rank = 0.999 * (len(us) - 1)
    lo = int(math.floor(rank))
    p999 = us[lo] + (rank - lo) * (us[min(lo + 1, len(us) - 1)] - us[lo])
    assert row["step_time_p999_us"] == pytest.approx(p999, rel=1e-5)
    assert row["step_time_max_us"] == pytest.approx(us[-1], rel=1e-5)
    assert row["step_time_median_us"] <= row["step_time_p999_us"] <= row["step_time_max_us"]
    assert row["deadline_misses"] == int((us > H * 1e6).sum())


def test_the_step_histogram_counts_every_step_in_its_bin(e47_run):
    row, trace = e47_run
    counts = np.array(row["step_time_hist"].split(), dtype=int)
    assert counts.size == len(HIST_EDGES_US) - 1 and counts.sum() == STEPS
    # Bin k holds 10^(k/4 − 1) ≤ t < 10^((k+1)/4 − 1) µs, counted from the float64 times.
    us = row_times(trace)
    k = np.clip(np.floor(4 * (np.log10(us) + 1)).astype(int), 0, counts.size - 1)
    assert np.array_equal(np.bincount(k, minlength=counts.size), counts)


def row_times(trace) -> np.ndarray:
    """A trace's per-step times in µs, as float64."""
    return trace["solve_time"].astype(np.float64) * 1e6


def test_final_error_is_taken_at_the_time_its_column_says(e47_run):
    row, trace = e47_run
    assert row["final_error_time_s"] == pytest.approx(STEPS * H)  # the cap, not T = τ
    assert row["final_error_time_s"] == pytest.approx(float(trace["t"][-1]))
    assert row["final_error"] == pytest.approx(float(trace["error"][-1]), rel=1e-6)


class _Direct(Solver):
    """A qpsolvers backend called directly, keeping the count its extras carry under ``key``."""

    def __init__(self, backend: str, key: str, options: dict) -> None:
        import qpsolvers

        self.name, self.warm_starts, self.preset = backend, False, "high"
        self.qpsolvers, self.key, self.options, self.counts = qpsolvers, key, options, []

    def solve(self, qp):
        problem = self.qpsolvers.Problem(qp.W, qp.z, lb=qp.lower, ub=qp.upper)
        solution = self.qpsolvers.solve_problem(problem, self.name, **self.options)
        self.counts.append(int(np.ravel(solution.extras[self.key])[0]))
        return QPResult(np.asarray(solution.x, dtype=float), self.counts[-1], Status.SOLVED, 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("family", sized(NAMES))
@pytest.mark.parametrize(("backend", "key"), [("cvxopt", "iterations"), ("ecos", "iter")])
def test_qpsolvers_iterations_are_the_backends_own_counts(family, backend, key):
    sc = scenario(family)
    row = run_one(backend, "high", sc, STEPS, start="cold").row.cells()
    options = make_solver(backend, preset="high", start="cold").options
    direct = _Direct(backend, key, options)
    sc.simulate(direct, STEPS, H, engine="stepwise")
    counts = direct.counts[: STEPS if row["success"] else row["failed_step"]]
    if not row["success"]:
        assert row.get("iterations_mean") is None  # a failed run has no measures
        return
    assert row["iterations_mean"] == pytest.approx(np.mean(counts))
    assert row["iterations_max"] == max(counts) > 0


def test_iterations_are_blank_only_for_a_backend_that_reports_none():
    sc = scenario("paper")
    row = run_one("daqp", "high", sc, STEPS).row.cells()  # qpsolvers' daqp interface keeps no count
    assert row["success"] and row["iterations_mean"] is None and row["iterations_max"] is None
    # The exact oracle's clip takes 0 iterations at every step on W = I: a count, not a blank.
    row = run_one("exact", "high", sc, STEPS).row.cells()
    assert row["iterations_mean"] == 0.0 and row["iterations_max"] == 0


@pytest.fixture(scope="module")
def mixed_rows():
    """Runs whose outcomes differ: piqp claims an answer outside the box at step 0 of
    ``experiment`` at ``high``; quadprog admits it fails at step 0 of cond-1e5; at two presets."""
    paper = {s.name: s for s in family_scenarios(["paper"])}
    cond = {s.name: s for s in family_scenarios(["conditioned"])}
    runs = []
    for preset in ("high", "low"):
        for solver in ("piqp", "quadprog", "daqp.native"):
            for sc in (paper["experiment"], cond["cond-1e5"]):
                replay = 1 if sc.name == "experiment" and preset == "high" else 0
                runs.append(run_one(solver, preset, sc, STEPS, replay_repeats=replay).row.cells())
    return runs


def test_the_correct_rate_is_per_preset_over_problems(mixed_rows):
    rates = {(r.solver, r.preset): r for r in correct_rates(Results.from_rows(mixed_rows))}
    kinds = set()
    for (solver, preset), rate in rates.items():
        mine = [r for r in mixed_rows if r["solver"] == solver and r["preset"] == preset]
        claimed_wrong = sum("invalid answer" in r["failure"] for r in mine)
        admitted = sum(bool(r["failure"]) and "invalid answer" not in r["failure"] for r in mine)
        assert (rate.problems, rate.incorrect, rate.admitted) == (2, claimed_wrong, admitted)
        assert rate.rate == pytest.approx(1 - claimed_wrong / 2)  # an admitted failure: correct
        kinds |= {"wrong"} if claimed_wrong else set()
        kinds |= {"admitted"} if admitted else set()
    assert kinds == {"wrong", "admitted"}, "the sample has both kinds of failure"


def test_the_replay_rankings_count_replayed_scenarios_only(mixed_rows):
    results = Results.from_rows(mixed_rows)
    replayed = {r["scenario"] for r in mixed_rows if (r.get("replay_repeats") or 0) > 0}
    assert replayed == {"experiment"}
    for r in rank_by_clock(results, "high", "replay_wall_median_us"):
        mine = [x for x in mixed_rows if x["solver"] == r.solver and x["preset"] == "high"]
        mine = [x for x in mine if x["scenario"] in replayed]
        assert r.runs == len(mine) == 1  # quadprog's cond-1e5 failure is no replay failure
        assert r.successes == sum(bool(x["success"]) for x in mine)


def test_quadprog_fails_the_ramps_zero_box_as_findings_says():
    quadprog = pytest.importorskip("quadprog")
    sc = {s.name: s for s in family_scenarios(["conditioned"])}["cond-1e5"]
    row = run_one("quadprog", "high", sc, STEPS).row.cells()
    assert not row["success"] and row["failed_step"] == 0
    assert row["failure"].endswith("returned status 'failed'")
    W = np.array(sc.weight)
    z = sc.lam * W @ (np.array(sc.theta0) - np.array(sc.theta_d))
    n = z.size
    # The box [0, 0] as qpsolvers hands it over: 2n opposite inequalities with h = 0.
    C = np.hstack((-np.eye(n), np.eye(n)))
    with pytest.raises(ValueError, match="constraints are inconsistent"):
        quadprog.solve_qp(W, -z, C, np.zeros(2 * n), 0)
    quadprog.solve_qp(np.eye(n), -z, C, np.zeros(2 * n), 0)  # W = I solves
    native = run_one("quadprog.native", "high", sc, STEPS).row.cells()
    assert native["success"]  # one equality per fixed coordinate


def test_findings_name_the_quadprog_route_only():
    from benchmarks.findings import failure_finding, high_failure

    assert "constraints are inconsistent" in failure_finding("quadprog")
    assert failure_finding("quadprog.native") == "" and high_failure("quadprog") == ""
    assert failure_finding("piqp.native") == high_failure("piqp.native") != ""
