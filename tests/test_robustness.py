"""Inputs that once slipped through: each now gives a clear error or the right answer."""

import numpy as np
import pytest

import statadj
from statadj import BoundQP, InputError, Robot, SolverError, make_solver, simulate
from statadj.cli import main
from statadj.model.paper import THETA0, THETA_D
from statadj.qp.check import solve_checked, validate
from statadj.solvers.e47 import E47Solver
from statadj.verify import verify


class CachedLimits(Robot):
    """Returns the same read-only integer arrays at every call."""

    def __init__(self):
        super().__init__([0.0, 0.0], [2.0, 2.0], 1.0)
        self._hi = np.array([1, 1])
        self._hi.setflags(write=False)
        self._lo = -self._hi
        self._lo.setflags(write=False)

    def velocity_limits(self, theta):
        return self._lo, self._hi


def test_scheme_never_writes_into_a_robots_limits():
    robot = CachedLimits()
    traj = simulate([0.5, 0.5], [1.5, 1.0], robot=robot, tau=2.0)
    np.testing.assert_array_equal(robot._hi, [1, 1])
    assert (traj.final_error < traj.error[0] / 2).all()  # it moved: its limits were not zeroed
    reference = simulate([0.5, 0.5], [1.5, 1.0], robot=Robot([0, 0], [2, 2], 1.0), tau=2.0)
    np.testing.assert_array_equal(traj.theta, reference.theta)


def test_velocity_limits_of_the_wrong_shape_are_an_input_error():
    class Wrong(Robot):
        def velocity_limits(self, theta):
            return -np.ones(3), np.ones(3)

    with pytest.raises(InputError, match="velocity_limits returned shapes"):
        simulate([0.5, 0.5], [1.0, 1.0], robot=Wrong([0, 0], [2, 2], 1.0), tau=1.0)


def test_unbounded_velocity_starts_at_rest_under_the_ramp():
    robot = Robot([-np.inf, -np.inf], [np.inf, np.inf], np.inf)
    traj = simulate([0.0, 0.0], [0.8, -0.3], robot=robot, tau=1.0)
    assert not (np.isnan(traj.lower).any() or np.isnan(traj.upper).any())
    np.testing.assert_array_equal(traj.theta_dot[0], 0.0)


def test_nan_bounds_never_validate():
    qp = BoundQP(np.eye(1), np.array([-0.8]), np.array([np.nan]), np.array([np.nan]))
    with pytest.raises(SolverError, match="non-finite"):
        validate(qp, np.array([0.8]), 1e-9, solver="x")


def test_malformed_qp_is_refused_before_the_compiled_checks():
    qp = BoundQP(np.eye(1), np.zeros(50), np.zeros(50), np.ones(50))
    with pytest.raises(InputError, match="malformed"):
        solve_checked(make_solver("exact"), qp)


def test_returned_x_is_not_the_warm_start_buffer():
    qp = BoundQP(np.eye(3), np.array([0.3, -0.2, 0.1]), -np.ones(3), np.ones(3))
    solver = E47Solver()
    first = solver.solve(qp)
    first.x[:] = 100.0
    assert solver.solve(qp).iterations == 0


def test_published_numbers_are_read_only():
    with pytest.raises(ValueError, match="read-only"):
        statadj.THETA0[0] = 4.0
    with pytest.raises(TypeError):
        statadj.PRESETS["high"] = 1.0


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"ramp": "no"}, "ramp must be True or False"),
        ({"lam": True}, "lam must be a positive number"),
        ({"robot": "mdpr"}, "robot must be a statadj.Robot"),
        ({"tau": 0.005}, "tau \\(the duration by default\\)"),
    ],
)
def test_simulate_rejects(kwargs, match):
    with pytest.raises(InputError, match=match):
        simulate(THETA0, THETA_D, **kwargs)


def test_bad_solver_options_are_input_errors():
    with pytest.raises(InputError, match="does not take the options"):
        make_solver("exact", tol=1e-3)
    with pytest.raises(InputError, match="max_iter"):
        E47Solver(max_iter=True)


def test_robot_with_a_velocity_limit_of_the_wrong_length():
    with pytest.raises(InputError, match="dtheta_hi"):
        Robot([0, 0], [1, 1], [1, 2, 3])


def test_trajectory_time_outside_is_an_input_error():
    with pytest.raises(InputError, match="outside the run"):
        simulate(THETA0, THETA_D, tau=0.5).at(2.0)


def test_cli_unwritable_output_is_one_line(tmp_path, capsys):
    assert main(["simulate", "--tau", "0.1", "--out", str(tmp_path / "no" / "such.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("statadj: error: ") and len(err.splitlines()) == 1


def test_verify_rejects_a_negative_seed():
    with pytest.raises(InputError, match="seed"):
        verify(1, seed=-1)
