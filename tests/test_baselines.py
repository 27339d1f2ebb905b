"""ruckig and TOPP-RA baselines: they respect their stated limits, start at rest and reach θd."""

import sys

import numpy as np
import pytest

from statadj import MDPR, InputError
from statadj.baselines import A_MAX, J_MAX, dtheta_min_plus, ruckig_profile, toppra_profile
from statadj.model.paper import THETA0, THETA0_EXPERIMENT, THETA_D, THETA_D_EXPERIMENT

ROBOT = MDPR()


def pairs(seed: int, m: int):
    rng = np.random.default_rng(seed)
    lo, hi = ROBOT.theta_lo, ROBOT.theta_hi
    cases = [(THETA0, THETA_D), (THETA0_EXPERIMENT, THETA_D_EXPERIMENT)]
    return cases + [(rng.uniform(lo, hi), rng.uniform(lo, hi)) for _ in range(m)]


def derivatives(traj):
    """Velocity, acceleration and jerk of the samples, at rest before t = 0 and after T."""
    h = traj.params["h"]
    zero = np.zeros((1, traj.n))
    v = np.vstack([zero, traj.theta_dot, zero])
    acc = np.diff(v, axis=0) / h
    return traj.theta_dot, acc, np.diff(acc, axis=0) / h


def vjvl_both_ends(traj):
    """θ̇+ at the smaller of its values at θ_k and θ_k+1: the limit over the whole sample."""
    return np.minimum(
        ROBOT.velocity_limits(traj.theta[:-1])[1], ROBOT.velocity_limits(traj.theta[1:])[1]
    )


def check_common(traj, theta0, theta_d):
    np.testing.assert_array_equal(traj.theta[0], theta0)
    np.testing.assert_allclose(traj.theta[-1], theta_d, atol=1e-12, rtol=0)
    # θ_{k+1} = θ_k + h θ̇_k, as statadj's runs are recorded
    h = traj.params["h"]
    np.testing.assert_allclose(traj.theta[1:], traj.theta[:-1] + h * traj.theta_dot, atol=1e-14)
    assert (traj.theta >= ROBOT.theta_lo).all() and (traj.theta <= ROBOT.theta_hi).all()
    # The true VJVL of Eqs. (15)-(16), over every whole sample.
    assert (np.abs(traj.theta_dot) <= vjvl_both_ends(traj) + 1e-12).all()


@pytest.mark.parametrize("theta0, theta_d", pairs(14, 6))
def test_ruckig_respects_its_limits_starts_at_rest_and_reaches_theta_d(theta0, theta_d):
    traj = ruckig_profile(theta0, theta_d)
    check_common(traj, theta0, theta_d)
    v, acc, jerk = derivatives(traj)
    assert (np.abs(v) <= dtheta_min_plus(ROBOT) + 1e-12).all()
    assert np.abs(acc).max() <= A_MAX * (1 + 1e-8)
    assert np.abs(jerk).max() <= J_MAX * (1 + 1e-8)
    # At rest at t = 0: the first sample is the jerk ramp's j t³/6 over h.
    assert np.abs(v[0]).max() <= J_MAX * traj.params["h"] ** 2 / 6 * (1 + 1e-8)
    assert traj.params["planner"] == "ruckig" and traj.t[-1] >= traj.params["plan_duration"]


@pytest.mark.parametrize("theta0, theta_d", pairs(41, 6))
def test_toppra_respects_the_true_vjvl_and_its_acceleration_limit(theta0, theta_d):
    traj = toppra_profile(theta0, theta_d)
    check_common(traj, theta0, theta_d)
    v, acc, _ = derivatives(traj)
    assert np.abs(acc).max() <= A_MAX * (1 + 1e-8)
    assert np.abs(v[0]).max() <= A_MAX * traj.params["h"] / 2 * (1 + 1e-8)  # from rest
    # On the straight path every joint keeps the sign of its displacement (no overshoot).
    assert (v * np.sign(theta_d - theta0) >= -1e-12).all()
    np.testing.assert_array_equal(traj.upper, ROBOT.velocity_limits(traj.theta[:-1])[1])


def test_toppra_rides_the_vjvl_where_acceleration_allows():
    # Joint 3 moving 0.5 rad down at a fast acceleration limit: its speed reaches the VJVL.
    theta0 = np.array([1.0, 0.3, 0.6, 0.3, 0.3, 0.3])
    theta_d = np.array([1.0, 0.3, 0.1, 0.3, 0.3, 0.3])
    traj = toppra_profile(theta0, theta_d, a_max=5.0)
    slack = vjvl_both_ends(traj)[:, 2] - np.abs(traj.theta_dot[:, 2])
    assert slack.min() < 2e-3 * ROBOT.velocity_limits(theta_d)[1][2]


def test_tighter_limits_take_longer_and_duration_pads_at_rest():
    fast = ruckig_profile(THETA0, THETA_D)
    slow = ruckig_profile(THETA0, THETA_D, a_max=0.2, j_max=1.0, duration=10.0)
    assert slow.params["plan_duration"] > fast.params["plan_duration"]
    assert slow.t[-1] == pytest.approx(10.0)
    k = int(np.ceil(slow.params["plan_duration"] / 0.01))
    np.testing.assert_array_equal(slow.theta_dot[k:], 0.0)
    assert (
        toppra_profile(THETA0, THETA_D, a_max=0.2).params["plan_duration"]
        > (toppra_profile(THETA0, THETA_D).params["plan_duration"])
    )


def test_a_pair_already_at_its_target_stays_at_rest():
    for plan in (ruckig_profile, toppra_profile):
        traj = plan(THETA_D, THETA_D, duration=1.0)
        np.testing.assert_array_equal(traj.theta_dot, 0.0)
        np.testing.assert_array_equal(traj.theta[-1], THETA_D)


@pytest.mark.parametrize("plan", [ruckig_profile, toppra_profile])
def test_bad_arguments_say_what_is_allowed(plan):
    with pytest.raises(InputError, match=r"a_max\[2\] must be > 0"):
        plan(THETA0, THETA_D, a_max=[1, 1, -1, 1, 1, 1])
    with pytest.raises(InputError, match="theta_d"):
        plan(THETA0, THETA_D + 5)
    with pytest.raises(InputError, match="shorter than the plan"):
        plan(THETA0, THETA_D, duration=0.5)
    with pytest.raises(InputError, match="multiple of h"):
        plan(THETA0, THETA_D, duration=10.005)


@pytest.mark.parametrize("plan, package", [(ruckig_profile, "ruckig"), (toppra_profile, "toppra")])
def test_a_missing_package_names_the_extra(plan, package, monkeypatch):
    monkeypatch.setitem(sys.modules, package, None)  # makes `import package` fail
    with pytest.raises(ImportError, match=r"statadj\[baselines\]"):
        plan(THETA0, THETA_D)
