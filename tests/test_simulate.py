"""The paper's Section 4 numbers, as final-error regression bounds (issue: core acceptance)."""

import numpy as np
import pytest

from statadj import MDPR
from statadj.model.paper import (
    DELTA_PERCENT,
    DTHETA_HI_THETA0,
    TABLE_II,
    TABLE_III,
    THETA0,
    THETA_D,
    THETA_DOT0_LAM1,
    THETA_DOT0_LAM2_EQ6,
)

from .conftest import PAPER_RUNS, paper_run


@pytest.mark.parametrize("t", sorted(TABLE_II))
def test_table_ii(t):
    np.testing.assert_allclose(paper_run(1.0, 30.0, False).at(t), TABLE_II[t], atol=5e-5, rtol=0)


@pytest.mark.parametrize("t,percent", sorted(DELTA_PERCENT.items()))
def test_delta_section_4_1(t, percent):
    traj = paper_run(1.0, 30.0, False)
    assert round(100 * traj.delta[traj.index(t)], 2) == percent


def test_initial_velocity_lambda_one():
    x0 = paper_run(1.0, 30.0, False).theta_dot[0]
    np.testing.assert_array_equal(np.round(x0, 4), THETA_DOT0_LAM1)


def test_initial_velocity_clamped_at_vjvl_lambda_two():
    traj = paper_run(2.0, 10.0, False)
    x0 = traj.theta_dot[0]
    np.testing.assert_array_equal(np.round(x0[3:], 4), DTHETA_HI_THETA0)
    # Unclamped Eq. (6) would give 0.4014, 0.4538, 0.4538: the VJVL binds exactly.
    np.testing.assert_array_equal(x0[3:], traj.upper[0, 3:])
    assert (-2.0 * (THETA0 - THETA_D))[3:] == pytest.approx(THETA_DOT0_LAM2_EQ6, abs=1e-4)


def test_situation_2_final_errors_within_3_percent():
    err = paper_run(1.0, 10.0, True).final_error
    paper = TABLE_III[(1.0, 10.0)]
    joints = [0, 2, 3, 4, 5]
    np.testing.assert_allclose(err[joints], paper[joints], rtol=0.03)


@pytest.mark.parametrize("lam,tau", [(1.0, 30.0), (2.0, 10.0)])
def test_situations_1_and_3_at_most_the_paper(lam, tau):
    err = paper_run(lam, tau, True).final_error
    assert (err <= TABLE_III[(lam, tau)]).all(), err


@pytest.mark.parametrize("lam,tau", [(1.0, 30.0), (1.0, 10.0), (2.0, 10.0)])
def test_ramp_starts_at_rest_and_joint_2_never_moves(lam, tau):
    traj = paper_run(lam, tau, True)
    np.testing.assert_array_equal(traj.theta_dot[0], 0.0)
    np.testing.assert_array_equal(traj.theta[:, 1], THETA0[1])


@pytest.mark.parametrize("lam,tau,ramp", PAPER_RUNS)
def test_every_step_inside_every_limit(lam, tau, ramp):
    traj = paper_run(lam, tau, ramp)
    robot = MDPR()
    assert (traj.theta >= robot.theta_lo - 1e-12).all()
    assert (traj.theta <= robot.theta_hi + 1e-12).all()
    vlo, vhi = robot.velocity_limits(traj.theta[:-1])
    assert (traj.theta_dot >= vlo - 1e-12).all() and (traj.theta_dot <= vhi + 1e-12).all()
    assert (traj.theta_dot >= traj.lower - 1e-12).all()
    assert (traj.theta_dot <= traj.upper + 1e-12).all()
    if ramp:
        s = np.sin(np.pi * np.minimum(traj.t[:-1], tau) / (2 * tau))[:, None]
        assert (np.abs(traj.theta_dot) <= s * vhi + 1e-12).all()


def test_duration_beyond_tau_holds_the_ramp():
    traj = paper_run(1.0, 10.0, True)
    from statadj import simulate

    longer = simulate(THETA0, THETA_D, tau=10.0, duration=12.0)
    assert longer.t[-1] == pytest.approx(12.0)
    np.testing.assert_array_equal(longer.theta[: traj.t.size], traj.theta)
    assert longer.final_error.max() < traj.final_error.max()


def test_e47_trajectory_matches_exact():
    e47 = paper_run(1.0, 10.0, True, "e47")
    exact = paper_run(1.0, 10.0, True, "exact")
    np.testing.assert_allclose(e47.theta, exact.theta, atol=1e-9, rtol=0)
