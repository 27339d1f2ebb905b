"""Pulse rates of Eqs. (23)–(24) and the pulse schedule that drives a motion card."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from statadj import MDPR, InputError, Robot, pulse_schedule, simulate, trapezoid
from statadj.cli import main
from statadj.model.paper import THETA0, THETA_D

from .conftest import paper_run


def test_eq_23_and_24_on_points_worked_by_hand():
    theta = np.array([0.3, np.pi / 6, 0.3, 0.3, 0.3, 0.0])
    theta_dot = np.array([1.0, 0.1, 0.0, 0.0, 0.0, -0.2])
    pps = MDPR().pulse_rates(theta, theta_dot)
    # Eq. (23): 3.2e5 · 1 / (2π) = 50929.58 pulses/s.
    assert pps[0] == pytest.approx(50929.58, abs=0.01)
    # Eq. (24), joint 2 (a = 0.25, b = 0.08) at θ = π/6: √(0.0625 + 0.0064 + 0.02) = 0.298161,
    # 6400 · 0.02 · 0.1 · 0.866025 / (2.5e-3 · 0.298161) = 11.085125 / 7.454025e-4 = 14871.33.
    assert pps[1] == pytest.approx(14871.33, abs=0.01)
    # Joint 6 (a = 0.174) at θ = 0: √(0.030276 + 0.0064) = 0.191510,
    # 6400 · 0.01392 · (−0.2) / (2.5e-3 · 0.191510) = −17.8176 / 4.78775e-4 = −37215.02.
    assert pps[5] == pytest.approx(-37215.02, abs=0.01)
    np.testing.assert_array_equal(pps[2:5], 0.0)


def motor_travel(theta0: np.ndarray, theta1: np.ndarray) -> np.ndarray:
    """Exact pulses between two configurations: γΔθ1/2π, and 6400/s per metre of push rod."""
    robot = MDPR()
    rod = np.sqrt(robot.a**2 + robot.b**2 + 2 * robot.a * robot.b * np.sin(theta1[1:]))
    rod0 = np.sqrt(robot.a**2 + robot.b**2 + 2 * robot.a * robot.b * np.sin(theta0[1:]))
    return np.r_[3.2e5 * (theta1[0] - theta0[0]) / (2 * np.pi), 6400 / 2.5e-3 * (rod - rod0)]


@pytest.mark.parametrize("lam,tau,ramp", [(1.0, 10.0, True), (2.0, 10.0, False)])
def test_schedule_conserves_pulses(lam, tau, ramp):
    traj = paper_run(lam, tau, ramp)
    schedule = pulse_schedule(traj)
    assert schedule.counts.dtype == np.int64 and schedule.counts.shape == traj.theta_dot.shape
    np.testing.assert_array_equal(schedule.t, traj.t[:-1])
    travel = motor_travel(traj.theta[0], traj.theta[-1])
    assert (np.abs(schedule.total - travel) <= 1).all(), schedule.total - travel
    # Carrying the remainder: no sample is more than one pulse off its real-valued share.
    h = traj.params["h"]
    real = h * MDPR().pulse_rates(0.5 * (traj.theta[:-1] + traj.theta[1:]), traj.theta_dot)
    assert (np.abs(schedule.counts - real) < 1).all()
    assert (np.abs(np.cumsum(schedule.counts - real, axis=0)) <= 0.5 + 1e-9).all()


def test_schedule_of_the_trapezoid_conserves_pulses():
    traj = trapezoid(THETA0, THETA_D)
    travel = motor_travel(traj.theta[0], traj.theta[-1])
    assert (np.abs(pulse_schedule(traj).total - travel) <= 1).all()


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(0.05, 0.95), min_size=12, max_size=12), st.floats(0.5, 3.0))
def test_schedule_conserves_pulses_on_any_run(u, lam):
    robot = MDPR()
    span = robot.theta_hi - robot.theta_lo
    theta0 = robot.theta_lo + np.array(u[:6]) * span
    theta_d = robot.theta_lo + np.array(u[6:]) * span
    traj = simulate(theta0, theta_d, lam=lam, tau=2.0)
    travel = motor_travel(traj.theta[0], traj.theta[-1])
    assert (np.abs(pulse_schedule(traj).total - travel) <= 1).all()


def test_a_run_at_rest_sends_no_pulses():
    traj = simulate(THETA_D, THETA_D, tau=1.0)
    np.testing.assert_array_equal(pulse_schedule(traj).counts, 0)


def test_robot_without_a_pulse_model_is_refused():
    traj = paper_run(1.0, 10.0, True)
    robot = Robot(MDPR.THETA_LO, MDPR.THETA_HI, 1.0)
    with pytest.raises(InputError, match="Robot has no pulse model"):
        pulse_schedule(traj, robot)


def test_csv_round_trip(tmp_path):
    schedule = pulse_schedule(paper_run(1.0, 10.0, True))
    data = np.genfromtxt(schedule.to_csv(tmp_path / "p.csv"), delimiter=",", names=True)
    assert data.dtype.names == ("t",) + tuple(f"pulses_{i}" for i in range(1, 7))
    np.testing.assert_array_equal(data["pulses_3"], schedule.counts[:, 2])
    np.testing.assert_allclose(data["t"], schedule.t, atol=1e-12)


def test_cli_writes_the_schedule(tmp_path, capsys):
    out = tmp_path / "pulses.csv"
    assert main(["pulses", "--lam", "2", "--tau", "2", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    totals = [int(line.split()[1]) for line in printed.splitlines() if line.strip()[:1].isdigit()]
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (200, 7)
    np.testing.assert_array_equal(data[:, 1:].sum(axis=0), totals)
    traj = simulate(THETA0, THETA_D, lam=2.0, tau=2.0)
    np.testing.assert_array_equal(data[:, 1:], pulse_schedule(traj).counts)
