"""The QPs a run posed (issue 31, point 3): ``record_qps=True`` keeps, bit for bit, what the solver
was handed (a recording solver says what that was) or what the compiled engine's kernel solved;
the harness and the export read that one record."""

import numpy as np
import pytest

import statadj
from benchmarks.scenarios import conditioned_scenarios, paper_scenarios, weighted_scenarios
from statadj import InputError, simulate
from statadj.engine import state as st
from statadj.engine.resources import run_bytes
from statadj.io.export import qp_sequence
from statadj.model.paper import LAM, THETA0, THETA_D, H
from statadj.qp.problem import BoundQP, QPResult, Solver, project
from statadj.runs.posed import PosedQPs
from statadj.solvers import e47, make_solver
from statadj.solvers.exact import exact_solution

STEPS = 40
#: A constant SPD W, not diagonal, of the MDPR's six joints.
W_CONSTANT = np.array(conditioned_scenarios()[1].weight)
WEIGHTS = {"identity": None, "constant": W_CONSTANT, "inertia": "inertia"}


class Recording(Solver):
    """A solver that keeps a copy of every QP it is handed, then lets ``inner`` solve it."""

    def __init__(self, inner: Solver) -> None:
        self.inner = inner
        self.name, self.preset, self.start = inner.name, inner.preset, inner.start
        self.warm_starts = inner.warm_starts
        self.handed: list[BoundQP] = []

    def reset(self) -> None:
        self.inner.reset()

    def solve(self, qp: BoundQP) -> QPResult:
        self.handed.append(BoundQP(*(np.array(a) for a in (qp.W, qp.z, qp.lower, qp.upper))))
        return self.inner.solve(qp)


def _assert_same(posed: PosedQPs, qps) -> None:
    qps = list(qps)
    assert len(posed) == len(qps)
    for k, qp in enumerate(qps):
        for name in ("W", "z", "lower", "upper"):
            np.testing.assert_array_equal(getattr(posed[k], name), getattr(qp, name), err_msg=name)


def _run(weight, **options):
    return simulate(
        THETA0, THETA_D, tau=10.0, duration=STEPS * H, weight=WEIGHTS[weight], **options
    )


@pytest.mark.parametrize("weight", list(WEIGHTS))
@pytest.mark.parametrize("solver", ["e47", "exact"])
def test_the_solver_loop_records_what_the_solver_was_handed(weight, solver):
    spy = Recording(make_solver(solver))
    traj = _run(weight, solver=spy, engine="stepwise", record_qps=True)
    assert traj.params["engine"] == "solver loop"
    _assert_same(traj.qps, spy.handed)
    assert traj.qps.shared == (weight != "inertia")  # a W kept once unless it changes per step
    assert traj.qps.lower is traj.lower and traj.qps.upper is traj.upper  # not copies


@pytest.mark.parametrize("weight", list(WEIGHTS))
def test_the_compiled_engine_records_the_qps_its_kernel_solved(weight):
    """E47's kernel, run from the previous answer on each recorded QP, gives the engine's
    answers bit for bit: the record is what the kernel solved."""
    traj = _run(weight, record_qps=True)
    assert traj.params["engine"] == "compiled"
    solver = make_solver("e47")
    qps, n = traj.qps, traj.n
    scratch = e47.e47_scratch(n)
    x = np.zeros(n)
    for k, qp in enumerate(qps):
        e47.e47_kernel(qp.W, qp.z, qp.lower, qp.upper, x, solver.tol, solver.max_iter, scratch)
        np.testing.assert_array_equal(x, traj.theta_dot[k], err_msg=f"step {k}")


@pytest.mark.parametrize("weight", ["identity", "constant"])
def test_both_engines_record_the_same_qps_bit_for_bit(weight):
    # Where the answers agree bit for bit (a shared W), so do the QPs of every step.
    compiled = _run(weight, record_qps=True)
    loop = _run(weight, record_qps=True, engine="stepwise")
    np.testing.assert_array_equal(compiled.theta_dot, loop.theta_dot)
    for name in ("W", "z", "lower", "upper"):
        np.testing.assert_array_equal(getattr(compiled.qps, name), getattr(loop.qps, name))


def test_the_per_step_limits_path_records_the_same_qps():
    """A robot whose limits only Python evaluates runs the engine's per-step path: its QPs are
    the compiled path's."""
    robot = statadj.MDPR()

    class PythonLimits(type(robot)):
        def compiled_limits(self):
            return None

        def velocity_limits(self, theta):
            return robot.velocity_limits(theta)

    slow = simulate(THETA0, THETA_D, duration=STEPS * H, robot=PythonLimits(), record_qps=True)
    fast = simulate(THETA0, THETA_D, duration=STEPS * H, robot=robot, record_qps=True)
    assert slow.params["engine"] == "per-step limits"
    for name in ("W", "z", "lower", "upper"):
        np.testing.assert_array_equal(getattr(slow.qps, name), getattr(fast.qps, name))


def test_a_task_run_records_what_the_solver_was_handed():
    pytest.importorskip("pinocchio")
    from benchmarks.task_family import task_scenarios

    scenario = task_scenarios(1)[0]
    spy = Recording(make_solver("exact"))
    traj = scenario.simulate(spy, 20, H)
    assert not traj.qps.shared  # W(θ) = JᵀJ + μI changes every step
    _assert_same(traj.qps, spy.handed)
    _assert_same(traj.qps, scenario.recorded_qps(traj))
    np.testing.assert_array_equal(scenario.exact_velocities(traj), traj.theta_dot)


def test_recording_is_off_by_default_and_allocates_nothing_more():
    traj = _run("inertia")
    assert traj.qps is None
    theta = np.zeros((1, 6))
    assert st.trace(theta, 10, True)[0].shape[0] == len(st.TRACE)  # no z, no W rows
    assert st.trace(theta, 10, True, z=True)[0].shape[0] == len(st.TRACE) + 1
    assert st.trace(theta, 10, True, z=True, W=True)[0].shape[0] == len(st.TRACE) + 1 + 6
    assert run_bytes(1, 6, 10, True) == run_bytes(1, 6, 10, True, qp_rows=0)
    assert run_bytes(1, 6, 10, True, qp_rows=7) > run_bytes(1, 6, 10, True)
    with pytest.raises(InputError, match="record_qps must be True or False"):
        _run("identity", record_qps="yes")


def test_the_harness_reads_the_runs_record():
    scenario = {s.name: s for s in paper_scenarios()}["situation-2"]
    traj = scenario.simulate("e47", STEPS, H)
    qps = scenario.recorded_qps(traj)
    _assert_same(traj.qps, qps)
    assert all(q.W is qps[0].W for q in qps)  # one W object, as the run handed it
    # W = I: the library's clip of −z, which is also what the exact oracle returns.
    x_star = scenario.exact_velocities(traj)
    np.testing.assert_array_equal(x_star, project(-traj.qps.z, traj.lower, traj.upper))
    np.testing.assert_array_equal(x_star, np.stack([exact_solution(q) for q in qps]))
    bare = simulate(THETA0, THETA_D, duration=STEPS * H)
    with pytest.raises(InputError, match="record_qps=True"):
        scenario.recorded_qps(bare)
    weighted = weighted_scenarios()[3]
    traj = weighted.simulate("e47", 10, H)
    assert traj.qps.W.shape == (10, 6, 6)
    _assert_same(traj.qps, weighted.recorded_qps(traj))


def test_the_export_is_the_runs_record():
    seq = qp_sequence("w", THETA0, THETA_D, weight=W_CONSTANT, max_steps=30, stride=3)
    traj = simulate(THETA0, THETA_D, weight=W_CONSTANT, solver="exact", record_qps=True)
    assert seq.steps == list(range(0, 30, 3))
    kept = (a[seq.steps] for a in (traj.qps.z, traj.lower, traj.upper))
    _assert_same(PosedQPs(traj.qps.W, *kept), seq.qps)
    assert all(q.W is seq.qps[0].W for q in seq.qps)


def test_a_malformed_record_is_refused_in_one_line():
    z = np.zeros((3, 2))
    with pytest.raises(InputError, match=r"W of shape \(n, n\) or \(N, n, n\)"):
        PosedQPs(np.eye(3), z, z, z)
    qps = PosedQPs(np.eye(2), z, z, z)
    assert len(qps) == 3 and qps[-1].W is qps[0].W
    with pytest.raises(InputError, match="outside the run's 3 QPs"):
        qps[3]


def test_a_runs_record_replays_through_solve_sequence():
    traj = _run("constant", record_qps=True)
    replay = statadj.solve_sequence(traj.qps, "exact")
    np.testing.assert_array_equal(replay.steps, np.arange(STEPS))
    np.testing.assert_array_equal(replay.x, np.stack([exact_solution(q) for q in traj.qps]))


def test_the_engine_speed_sequence_is_the_runs_record():
    from benchmarks.engine_speed import TOL, situation2_qps

    z, lower, upper = situation2_qps()
    traj = simulate(THETA0, THETA_D, solver=statadj.E47Solver(tol=TOL))
    np.testing.assert_array_equal(z, LAM * (traj.theta[:-1] - THETA_D))
    np.testing.assert_array_equal(lower, traj.lower)
    np.testing.assert_array_equal(upper, traj.upper)
    assert z.flags.c_contiguous
