"""The replay: recorded QP sequences, per-QP minima, E47's kernel in a compiled loop (issue 10)."""

import numpy as np
import pytest

import statadj
from benchmarks.sequence_replay import _e47_sequence, e47_kernel_time, recorded_qps, replay
from statadj.model.paper import THETA0, THETA_D
from statadj.model.robot import MDPR
from statadj.scheme.adjustment import Scheme


@pytest.fixture(scope="module")
def run():
    return statadj.simulate(THETA0, THETA_D, lam=1.0, tau=10.0, duration=2.0, preset="high")


def test_recorded_qps_are_the_runs_qps_bit_for_bit(run):
    scheme = Scheme(MDPR(), THETA_D, lam=1.0, tau=10.0)
    qps = recorded_qps(run, 1.0)
    assert len(qps) == run.theta_dot.shape[0]
    assert all(q.W is qps[0].W for q in qps)  # one W array, as the scheme passes it
    for k in (0, 1, 57, len(qps) - 1):
        ref = scheme.qp(run.t[k], run.theta[k])
        for a, b in ((qps[k].z, ref.z), (qps[k].lower, ref.lower), (qps[k].upper, ref.upper)):
            np.testing.assert_array_equal(a, b)


def test_e47_compiled_loop_gives_the_runs_answers(run):
    qps = recorded_qps(run, 1.0)
    z = np.stack([q.z for q in qps])
    lower = np.stack([q.lower for q in qps])
    upper = np.stack([q.upper for q in qps])
    solver = statadj.make_solver("e47", preset="high")
    x = _e47_sequence(qps[0].W, z, lower, upper, solver.tol, solver.max_iter)
    np.testing.assert_array_equal(x, run.theta_dot)  # the same kernel from the same warm starts
    per_qp = e47_kernel_time(qps, solver.tol, solver.max_iter, repeats=2)
    assert 0 < per_qp < 1e-3
    assert np.isnan(e47_kernel_time([], solver.tol, solver.max_iter, repeats=2))


@pytest.mark.parametrize("name", ["daqp.native", "quadprog.native", "exact"])
def test_replay_keeps_per_qp_minima_of_each_clock(run, name):
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed")
    qps = recorded_qps(run, 1.0)[:50]
    rep = replay(name, "high", qps, repeats=3)
    assert rep.repeats == 3 and rep.failures == 0
    assert rep.wall.shape == (50,) and (rep.wall > 0).all() and np.isfinite(rep.wall).all()
    if name == "daqp.native":  # DAQP keeps a clock of its own, inside the interface's
        assert np.isfinite(rep.backend).all() and (rep.backend <= rep.wall).all()
    else:
        assert np.isnan(rep.backend).all()
