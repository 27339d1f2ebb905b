"""motion_metrics: one definition of what a run did, checked on runs whose answers are known."""

import numpy as np
import pytest

import statadj
from statadj import InputError, Trajectory
from statadj.model.paper import THETA0, THETA_D
from statadj.runs.metrics import motion_metrics, settle_time


def made_up(theta_dot: np.ndarray, theta0: np.ndarray, h: float = 0.01) -> Trajectory:
    """A trajectory integrated θ_{k+1} = θ_k + h θ̇_k from given velocities (N, 6)."""
    theta = np.vstack([theta0, theta0 + h * np.cumsum(theta_dot, axis=0)])
    n_steps = theta_dot.shape[0]
    t = np.arange(n_steps + 1) * h
    zeros = np.zeros_like(theta_dot)
    return Trajectory(t, theta, theta_dot, zeros, zeros, np.zeros(n_steps, int),
                      np.zeros(n_steps), theta[-1].copy())  # fmt: skip


def test_the_paper_runs():
    ramp = motion_metrics(statadj.simulate(THETA0, THETA_D))
    jump = motion_metrics(statadj.simulate(THETA0, THETA_D, ramp=False))
    assert ramp.from_rest and ramp.first_speed == 0.0
    assert not jump.from_rest and jump.first_speed == pytest.approx(0.8728, abs=1e-4)
    assert jump.peak_acceleration == pytest.approx(87.28, abs=0.01)  # 0.8728 rad/s in one sample
    for m in (ramp, jump):
        assert m.vjvl_violation == 0.0 and m.joint_violation == 0.0 and m.motor_rate < 1
    assert ramp.settle_time == pytest.approx(9.70) and ramp.final_error < 1e-4


def test_violations_accelerations_and_settling_of_a_made_up_run():
    v = np.zeros((100, 6))
    v[10:20, 2] = 1.0  # joint 3 at 1 rad/s, far above its VJVL of about 0.33 rad/s
    theta0 = np.array([1.0, 0.3, 0.55, 0.3, 0.3, 0.3])
    m = motion_metrics(made_up(v, theta0))
    vjvl = statadj.MDPR().velocity_limits(theta0 + 0.01 * np.cumsum(v, axis=0)[9])[1][2]
    assert m.vjvl_violation == pytest.approx(1.0 - vjvl, rel=0.05)
    assert 2 < m.motor_rate < 1.0 / vjvl  # the limit grows along the way (Eq. 16)
    assert m.joint_violation == pytest.approx(0.55 + 0.1 - 0.621, abs=1e-12)  # θ3+ = 0.621
    assert m.peak_acceleration == pytest.approx(100.0) and m.peak_jerk == pytest.approx(1e4)
    assert m.from_rest and m.final_error == 0.0 and m.settle_time == pytest.approx(0.2)


def test_settle_time_is_inf_when_never_within_tolerance():
    traj = statadj.trapezoid(THETA0, THETA_D)
    assert settle_time(traj, 1e-4) == np.inf and settle_time(traj, 0.1) < 10
    with pytest.raises(InputError, match="tol"):
        motion_metrics(traj, tol=0.0)
