"""Defects 4 and 5 of issue 20: a solver that fools the checks (by writing into its QP or its
clocks), and a robot whose position limits are changed after construction."""

import numpy as np
import pytest

import statadj
from benchmarks.measure import run_one
from benchmarks.scenarios import paper_scenarios
from statadj import MDPR, BoundQP, InputError, QPResult, Solver, SolverError, Status
from statadj.model.paper import THETA0, THETA_D
from statadj.solvers import SolverSpec, make_solver
from tests.solver_registry import with_solvers

SITUATION_2 = {s.name: s for s in paper_scenarios()}["situation-2"]


class Vandal(Solver):
    """Zeroes the bounds and z of the QP it is handed, then answers x = 0: the optimum of what
    it left."""

    name = "vandal"

    def __init__(self, preset="default"):
        self.preset = preset

    def solve(self, qp: BoundQP) -> QPResult:
        for a in (qp.z, qp.lower, qp.upper):
            a.flags.writeable = True  # even a solver that insists changes only its own copy
            a[:] = 0.0
        return QPResult(np.zeros(qp.n), 1, Status.SOLVED, 1e-6)


class BadClock(Solver):
    """The exact oracle's answers, with a clock that lies."""

    name = "badclock"

    def __init__(self, preset="default", field="solve_time", value=-1.0):
        self.preset, self.field, self.value = preset, field, value
        self.inner = make_solver("exact")

    def solve(self, qp: BoundQP) -> QPResult:
        r = self.inner.solve(qp)
        times = {"solve_time": r.solve_time, self.field: self.value}
        return QPResult(r.x, r.iterations, r.status, **times)


def test_defect_4_a_solver_writing_into_its_qp_fails_the_check():
    with pytest.raises(SolverError) as info:
        statadj.simulate(THETA0, THETA_D, solver=Vandal(), duration=0.5)
    assert info.value.status == "invalid"
    # Step 0's box is [0, 0] (the ramp), where x = 0 is the optimum; step 1's is not.
    assert str(info.value).startswith("solver 'vandal' at step 1: invalid answer: complementarity")
    # The QP the error carries (the one `statadj replay` saves) is the engine's, untouched.
    assert np.abs(info.value.qp.z).max() > 0 and (info.value.qp.lower < 0).any()


def test_defect_4_the_engine_judges_its_own_copy():
    qp = BoundQP(np.eye(3), np.array([0.5, -3.0, 2.0]), -np.ones(3), np.ones(3))
    kept = [a.copy() for a in (qp.W, qp.z, qp.lower, qp.upper)]
    with pytest.raises(SolverError, match="invalid answer"):
        statadj.solve_checked(Vandal(), qp, eps=1e-9)
    for a, b in zip((qp.W, qp.z, qp.lower, qp.upper), kept, strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("solve_time", -1.0, "reported solve_time = -1.0 s; allowed: a finite time >= 0"),
        ("solve_time", float("nan"), "reported solve_time = nan s; allowed: a finite time >= 0"),
        ("solve_time", float("inf"), "reported solve_time = inf s; allowed: a finite time >= 0"),
        ("solve_time", "fast", "reported solve_time = 'fast' s; allowed: a finite time >= 0"),
        (
            "backend_time",
            -1e-3,
            "reported backend_time = -0.001 s; allowed: a finite time >= 0, or NaN",
        ),
    ],
)
def test_defect_4_a_solver_time_that_is_not_a_time_is_its_failure(field, value, message):
    with pytest.raises(SolverError) as info:
        statadj.simulate(THETA0, THETA_D, solver=BadClock(field=field, value=value), duration=0.1)
    assert str(info.value) == f"solver 'badclock' at step 0: {message}"
    assert info.value.status == "bad time"


def test_defect_4_an_answer_that_is_not_a_qpresult_is_a_failure():
    class Tuple(Vandal):
        def solve(self, qp):
            return (np.zeros(qp.n), 0)

    with pytest.raises(SolverError, match="returned tuple, not a QPResult"):
        statadj.solve_checked(Tuple(), BoundQP(np.eye(1), np.ones(1), -np.ones(1), np.ones(1)))


@pytest.mark.parametrize(
    "factory, failure",
    [
        (lambda preset="default": Vandal(preset), "at step 1: invalid answer: complementarity gap"),
        (
            lambda preset="default": BadClock(preset, "solve_time", float("nan")),
            "reported solve_time = nan s; allowed: a finite time >= 0",
        ),
    ],
)
def test_defect_4_the_benchmark_records_a_cheat_as_a_failure(monkeypatch, factory, failure):

    spec = SolverSpec("cheat", factory, "statadj", "numpy", description="test only")
    with_solvers(monkeypatch, spec)
    row = run_one("cheat", "high", SITUATION_2, 30).row.cells()
    assert row["success"] is False and failure in row["failure"]
    assert row["max_dev_exact"] is None and row["step_time_median_us"] is None


@pytest.mark.parametrize(
    "side, joint, value, message",
    [
        ("theta_lo", 0, np.nan, "theta_lo = nan, theta_hi = 4.587"),
        ("theta_hi", 3, np.nan, "theta_lo = 0.052, theta_hi = nan"),
        ("theta_hi", 2, -1.0, "theta_lo = 0.035, theta_hi = -1.0"),
    ],
)
def test_defect_5_nan_position_limits_are_refused(side, joint, value, message):
    robot = MDPR()
    getattr(robot, side)[joint] = value
    for run in (
        lambda: statadj.simulate(THETA0, THETA_D, robot=robot),
        lambda: statadj.simulate(THETA0, THETA_D, robot=robot, solver="exact", duration=0.1),
        lambda: statadj.simulate_batch(THETA0[None], THETA_D, robot=robot),
    ):
        with pytest.raises(InputError) as info:
            run()
        text = str(info.value)
        assert text.startswith(f"MDPR joint {joint} has the position limits {message}")
        assert text.endswith("rad; each joint needs theta_lo < theta_hi, neither NaN")


def test_defect_5_limits_replaced_by_a_wrong_shape_are_refused():
    robot = MDPR()
    robot.theta_hi = np.ones(3)
    with pytest.raises(InputError, match=r"MDPR.theta_hi must be a float64 array of shape \(6,\)"):
        statadj.simulate(THETA0, THETA_D, robot=robot)


@pytest.mark.parametrize(
    "weight, message",
    [
        (np.eye(6) * (1 + 1e-3j), "weight must be real, got a complex array"),
        (1e-17 * np.eye(6), "weight's largest eigenvalue is 1e-17; allowed: 1e-06 to 1e+06"),
        (1e7 * np.eye(6), "weight's largest eigenvalue is 1e+07; allowed: 1e-06 to 1e+06"),
        (np.diag([1.0, 1, 1, 1, 1, 1e-13]), "weight's condition number is 1e+13; allowed: at most"),
    ],
)
def test_minor_a_complex_or_meaningless_w_is_refused(weight, message):
    with pytest.raises(InputError) as info:
        statadj.simulate(THETA0, THETA_D, weight=weight, duration=0.1)
    assert str(info.value).startswith(message)
