"""The trapezoid baseline of Appendix A, Eq. (25), against the paper's printed numbers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from statadj import MDPR, InputError
from statadj.baselines import dtheta_min_plus, trapezoid
from statadj.model.paper import (
    DTHETA_MIN_PLUS,
    T1_INC,
    THETA0,
    THETA_D,
    TRAPEZOID_ERRORS,
    TRAPEZOID_FINAL_STATE,
)

from .conftest import paper_run


def test_dtheta_min_plus_is_eq_16_at_zero_as_printed():
    vmin = dtheta_min_plus(MDPR())
    np.testing.assert_allclose(vmin[1:], DTHETA_MIN_PLUS[1:], atol=5e-6, rtol=0)
    assert vmin[0] == pytest.approx(25 * np.pi / 24) and round(vmin[0], 2) == DTHETA_MIN_PLUS[0]


def test_t1_inc_before_rounding_is_the_papers():
    traj = trapezoid(THETA0, THETA_D, dtheta_min=DTHETA_MIN_PLUS, round_t_inc=False)
    assert traj.params["t_inc"][0] == pytest.approx(T1_INC, abs=1e-12)


def test_final_state_matches_every_printed_digit():
    traj = trapezoid(THETA0, THETA_D, dtheta_min=DTHETA_MIN_PLUS)
    np.testing.assert_allclose(traj.params["t_inc"], [0.47, 0, 0.79, 0.70, 0.75, 0.74], atol=1e-12)
    np.testing.assert_allclose(traj.theta[-1], TRAPEZOID_FINAL_STATE, atol=5e-6, rtol=0)


def test_final_error_is_100_times_the_qp_schemes_and_near_the_papers():
    traj = trapezoid(THETA0, THETA_D)  # the library's own θ̇min+ (joint 1: 25π/24, unrounded)
    qp = paper_run(1.0, 10.0, True)  # Situation 2
    assert traj.final_error.max() >= 100 * qp.final_error.max()
    joints = [0, 3, 4, 5]
    ratio = traj.final_error[joints] / TRAPEZOID_ERRORS[joints]
    assert ((ratio > 1 / 3) & (ratio < 3)).all(), ratio


def test_profile_shape_and_record():
    traj = trapezoid(THETA0, THETA_D, dtheta_min=DTHETA_MIN_PLUS)
    h, tau = traj.params["h"], traj.params["tau"]
    assert traj.t[-1] == pytest.approx(tau) and traj.theta_dot.shape == (1000, 6)
    np.testing.assert_array_equal(traj.theta_dot[0], 0.0)
    np.testing.assert_array_equal(traj.theta[:, 1], THETA0[1])  # joint 2 is already at θd
    # Joint 1, t_inc = 47 h: ramp k·slope·h for k < 47, 94 cruise samples, ramp down to 0.
    v1 = -traj.theta_dot[:, 0] / (4 * DTHETA_MIN_PLUS[0] / tau * h)
    np.testing.assert_allclose(v1[:47], np.arange(47), atol=1e-9)
    np.testing.assert_allclose(v1[47:141], 47, atol=1e-9)
    np.testing.assert_allclose(v1[141:188], np.arange(46, -1, -1), atol=1e-9)
    np.testing.assert_array_equal(v1[188:], 0.0)
    assert (np.abs(traj.theta_dot) <= traj.upper + 1e-15).all()
    np.testing.assert_array_equal(traj.lower, -traj.upper)
    np.testing.assert_array_equal(traj.upper[0], DTHETA_MIN_PLUS)
    assert traj.params["planner"] == "trapezoid"
    assert not traj.iterations.any() and not traj.solve_time.any()


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0, 1), min_size=6, max_size=6),
    st.lists(st.floats(0, 1), min_size=6, max_size=6),
    st.booleans(),
)
def test_each_joint_moves_monotonically_by_the_closed_form(u0, ud, round_t_inc):
    robot = MDPR()
    span = robot.theta_hi - robot.theta_lo
    theta0 = robot.theta_lo + np.array(u0) * span
    theta_d = robot.theta_lo + np.array(ud) * span
    traj = trapezoid(theta0, theta_d, round_t_inc=round_t_inc)
    step = np.diff(traj.theta, axis=0) * np.sign(theta_d - theta0)
    assert (step >= 0).all()
    t_inc = np.array(traj.params["t_inc"])
    if round_t_inc:
        np.testing.assert_allclose(t_inc / 0.01, np.round(t_inc / 0.01), atol=1e-9)
    moved = 0.4 * dtheta_min_plus(robot) * t_inc * (3 * t_inc - 0.01)
    if round_t_inc:  # on the grid the Riemann sum is the closed form exactly
        np.testing.assert_allclose(np.abs(traj.theta[-1] - theta0), moved, atol=1e-12)
    assert (np.abs(traj.theta_dot) <= dtheta_min_plus(robot) + 1e-12).all()


def test_too_short_tau_names_the_joint_and_the_tau_it_needs():
    match = r"joint 1 needs t_inc .* tau must be at least .* = 0\.35588"
    with pytest.raises(InputError, match=match):
        trapezoid(THETA0, THETA_D, tau=0.3, dtheta_min=DTHETA_MIN_PLUS, round_t_inc=False)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"dtheta_min": [1, 1, 1, 0, 1, 1]}, r"dtheta_min\[3\] must be > 0"),
        ({"dtheta_min": [1, 1]}, r"dtheta_min must have shape \(6,\)"),
        ({"tau": 10.005}, "must be a positive whole multiple of h"),
        ({"h": 0}, "h must be a finite number > 0"),
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(InputError, match=message):
        trapezoid(THETA0, THETA_D, **kwargs)


def test_theta_outside_the_limits_is_refused():
    with pytest.raises(InputError, match=r"theta_d\[0\] = 5 rad is outside"):
        trapezoid(THETA0, [5, 0.3, 0.3, 0.3, 0.3, 0.3])
