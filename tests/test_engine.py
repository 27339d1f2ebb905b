"""The engine: one loop for simulate and simulate_batch, its paths, its robot checks and guards."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from numba import njit

from statadj import MDPR, InputError, Robot, SolverError, simulate, simulate_batch
from statadj.engine import resources
from statadj.model.paper import THETA0, THETA_D
from statadj.solvers.e47 import E47Solver

ROBOT = MDPR()


def random_states(rng, m, robot=ROBOT):
    return rng.uniform(robot.theta_lo, robot.theta_hi, size=(m, robot.n))


# --- one engine, three paths -----------------------------------------------------------------


def test_simulate_is_the_compiled_engine_and_equals_the_step_by_step_solver():
    fast = simulate(THETA0, THETA_D, lam=1.0, tau=10.0)
    slow = simulate(THETA0, THETA_D, lam=1.0, tau=10.0, engine="stepwise")
    assert fast.params["engine"] == "compiled" and slow.params["engine"] == "solver loop"
    np.testing.assert_allclose(fast.theta, slow.theta, atol=1e-12, rtol=0)
    np.testing.assert_array_equal(fast.iterations, slow.iterations)
    np.testing.assert_array_equal(fast.lower, slow.lower)


def test_simulate_batch_rows_are_simulate_bit_for_bit():
    rng = np.random.default_rng(21)
    theta0, theta_d = random_states(rng, 24), random_states(rng, 24)  # > 16 rows: in parallel
    lam = rng.uniform(0.5, 5.0, size=24)
    batch = simulate_batch(theta0, theta_d, lam=lam, tau=0.5)
    for p in (0, 7, 23):
        one = simulate(theta0[p], theta_d[p], lam=lam[p], tau=0.5)
        np.testing.assert_array_equal(batch.trajectory(p).theta, one.theta)


@pytest.mark.slow
def test_per_step_path_equals_the_compiled_loop():
    rng = np.random.default_rng(3)
    theta0, theta_d = random_states(rng, 20), random_states(rng, 20)
    tau = rng.choice([0.3, 0.5, 0.8], size=20)
    fast = simulate_batch(theta0, theta_d, lam=2.0, tau=tau)
    slow = simulate_batch(theta0, theta_d, lam=2.0, tau=tau, engine="stepwise")
    assert fast.compiled and not slow.compiled
    np.testing.assert_allclose(fast.theta, slow.theta, atol=1e-12, rtol=0)
    np.testing.assert_array_equal(fast.iterations, slow.iterations)
    for name in ("final_error", "convergence_time", "velocity_violation", "iterations"):
        np.testing.assert_array_equal(getattr(fast.summary, name), getattr(slow.summary, name))


class PythonLimits(Robot):
    """Constant limits through a Python override: the engine evaluates them once per step."""

    def __init__(self, lo=-0.5, hi=0.5):
        super().__init__([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], 1.0)
        self.lo, self.hi = lo, hi

    def velocity_limits(self, theta):
        theta = np.asarray(theta)
        return np.full(theta.shape, self.lo), np.full(theta.shape, self.hi)


@njit
def _half_speed_near_zero(theta, params, lo, hi):
    for i in range(theta.shape[0]):
        hi[i] = params[0] * (1.0 + theta[i] * theta[i])
        lo[i] = -hi[i]


class CompiledLimits(Robot):
    """θ-dependent limits supplied as a compiled function: the whole loop runs compiled."""

    def __init__(self, scale=0.4):
        super().__init__([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], 1.0)
        self.params = np.array([scale])

    def compiled_limits(self):
        return _half_speed_near_zero, self.params


class SameInPython(CompiledLimits):
    def compiled_limits(self):
        return None

    def velocity_limits(self, theta):
        hi = self.params[0] * (1.0 + np.asarray(theta) ** 2)
        return -hi, hi


def test_a_robots_compiled_limits_run_compiled_and_equal_its_python_limits():
    rng = np.random.default_rng(5)
    robot = CompiledLimits()
    theta0, theta_d = random_states(rng, 4, robot), random_states(rng, 4, robot)
    fast = simulate_batch(theta0, theta_d, tau=1.0, robot=robot, engine="compiled")
    slow = simulate_batch(theta0, theta_d, tau=1.0, robot=SameInPython())
    assert fast.compiled and not slow.compiled
    np.testing.assert_allclose(fast.theta, slow.theta, atol=1e-12, rtol=0)
    assert simulate(theta0[0], theta_d[0], tau=1.0, robot=robot).params["engine"] == "compiled"
    with pytest.raises(InputError, match="engine=.compiled. needs compiled velocity limits"):
        simulate_batch(theta0, theta_d, tau=1.0, robot=SameInPython(), engine="compiled")


def test_a_python_robot_still_runs_and_keeps_its_limits():
    robot = PythonLimits()
    traj = simulate([0.5, -0.2, 0.0], [-0.5, 0.4, 0.9], robot=robot, lam=5.0, tau=1.0, duration=5.0)
    assert traj.params["engine"] == "per-step limits"
    assert np.abs(traj.theta_dot).max() <= 0.5 and traj.final_error.max() < 1e-3


def test_a_solver_that_misses_tol_is_a_solver_error_with_its_step_and_qp():
    with pytest.raises(SolverError, match="max_iter") as info:
        simulate(THETA0, THETA_D, solver=E47Solver(max_iter=1))
    err = info.value
    assert err.solver == "e47" and err.step >= 1 and err.qp.n == 6
    assert err.qp.lower.shape == (6,)


# --- robots' limits are checked where they enter ---------------------------------------------


@njit
def _nan_past_half(theta, params, lo, hi):
    for i in range(theta.shape[0]):
        lo[i] = -1.0
        hi[i] = np.nan if (i == params[0] and theta[i] > 0.5) else 1.0


class CompiledNaN(Robot):
    def __init__(self):
        super().__init__([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], 1.0)

    def compiled_limits(self):
        return _nan_past_half, np.array([1.0])


class WrongShape(PythonLimits):
    def velocity_limits(self, theta):
        return -np.ones(2), np.ones(2)


BAD_ROBOTS = [
    (PythonLimits(lo=np.nan), r"joint 0 the limits \[nan, 0.5\]"),
    (PythonLimits(lo=0.6, hi=0.4), r"joint 0 the limits \[0.6, 0.4\]"),
    (PythonLimits(lo=-0.5, hi=-0.1), r"joint 0 the limits \[-0.5, -0.1\]"),
    (CompiledNaN(), r"CompiledNaN.velocity_limits at theta = \[.*\] rad gives joint 1"),
    (WrongShape(), r"WrongShape.velocity_limits returned shapes"),
]


@pytest.mark.parametrize("robot,match", BAD_ROBOTS, ids=lambda v: type(v).__name__)
def test_bad_robot_limits_are_refused_by_simulate_and_simulate_batch(robot, match):
    # Joint 1 travels from 0 to 0.9 rad: the compiled robot's NaN appears past 0.5 rad.
    theta0, theta_d = np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.9, 0.0])
    with pytest.raises(InputError, match=match):
        simulate(theta0, theta_d, robot=robot, lam=5.0, tau=0.5, duration=2.0)
    with pytest.raises(InputError, match="row 0: " + match if robot.compiled_limits() else match):
        simulate_batch([theta0], [theta_d], robot=robot, lam=5.0, tau=0.5, duration=2.0)


def test_unbounded_velocity_is_allowed():
    robot = Robot([-np.inf, -np.inf], [np.inf, np.inf], np.inf)
    traj = simulate([0.0, 0.0], [0.8, -0.3], robot=robot, tau=1.0)
    np.testing.assert_array_equal(traj.theta_dot[0], 0.0)


# --- resources ---------------------------------------------------------------------------------


def test_absurd_step_counts_are_refused_at_once():
    t0 = time.perf_counter()
    with pytest.raises(InputError, match="steps per run.*larger h"):
        simulate(THETA0, THETA_D, h=1e-9)
    with pytest.raises(InputError, match="steps per run.*larger h"):
        simulate_batch(np.tile(THETA0, (2, 1)), np.tile(THETA_D, (2, 1)), h=1e-9)
    assert time.perf_counter() - t0 < 1.0


def test_a_run_that_would_not_fit_in_memory_is_refused(monkeypatch):
    monkeypatch.setattr(resources, "MEMORY_SHARE", 1e-9)
    with pytest.raises(InputError, match=r'needs .* GiB.*keep="summary", fewer rows or a larger h'):
        simulate_batch(np.tile(THETA0, (2, 1)), np.tile(THETA_D, (2, 1)))
    with pytest.raises(InputError, match="GiB"):
        simulate(THETA0, THETA_D)


def test_progress_goes_to_stderr(capsys):
    rng = np.random.default_rng(0)
    simulate_batch(random_states(rng, 40), random_states(rng, 40), tau=0.2, progress=True)
    err = capsys.readouterr().err
    assert "100.0% (40/40 rows)" in err and "ETA" in err


@pytest.mark.integration
def test_sigint_stops_verify_with_status_130_and_no_traceback(tmp_path):
    main = "import sys; from statadj.cli import main; sys.exit(main(sys.argv[1:]))"
    cmd = [sys.executable, "-c", main, "verify", "--n", "200000"]
    proc = subprocess.Popen(
        [*cmd, "--out", str(tmp_path)],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        cwd=os.path.dirname(os.path.dirname(__file__)),
    )
    try:
        first = proc.stderr.readline()  # the progress line: the run is under way
        assert "rows" in first, first
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130
    assert "Traceback" not in err and "statadj: interrupted" in err


def test_the_bare_reference_loop_of_make_engine_follows_the_engine():
    """engine_speed's bare loop is a fair measuring stick: the engine's run, unchecked."""
    from benchmarks.engine_speed import STEPS, _mdpr_args, bare_row
    from statadj.model.paper import KAPPA, LAM, TAU, H

    traj = simulate(THETA0, THETA_D)
    theta = THETA0.copy()
    tol = E47Solver().tol
    iterations = bare_row(theta, THETA_D, LAM, TAU, KAPPA, H, STEPS, *_mdpr_args(), tol)
    np.testing.assert_allclose(theta, traj.theta[-1], rtol=0, atol=1e-12)
    assert abs(iterations - int(traj.iterations.sum())) <= STEPS // 100
