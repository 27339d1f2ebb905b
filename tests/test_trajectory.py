import numpy as np
import pytest

from statadj import simulate
from statadj.model.paper import THETA0, THETA_D


@pytest.fixture(scope="module")
def traj():
    return simulate(THETA0, THETA_D, tau=2.0)


def test_shapes(traj):
    n_steps = 200
    assert traj.t.shape == (n_steps + 1,)
    assert traj.theta.shape == (n_steps + 1, 6)
    for a in (traj.theta_dot, traj.lower, traj.upper):
        assert a.shape == (n_steps, 6)
    assert traj.iterations.shape == traj.solve_time.shape == (n_steps,)
    assert traj.params["solver"] == "e47" and traj.params["tau"] == 2.0
    np.testing.assert_allclose(traj.t[-1], 2.0)


def test_integration_is_forward_euler(traj):
    np.testing.assert_allclose(np.diff(traj.theta, axis=0), 0.01 * traj.theta_dot, atol=1e-15)


def test_final_error_and_delta(traj):
    np.testing.assert_array_equal(traj.final_error, np.abs(traj.theta[-1] - THETA_D))
    assert traj.delta[0] == 1.0
    assert traj.delta[-1] == pytest.approx(
        np.linalg.norm(traj.theta[-1] - THETA_D) / np.linalg.norm(THETA0 - THETA_D)
    )


def test_delta_is_zero_when_starting_at_the_goal():
    traj = simulate(THETA_D, THETA_D, tau=0.5)
    np.testing.assert_array_equal(traj.delta, 0.0)
    np.testing.assert_array_equal(traj.theta_dot, 0.0)


def test_at_rejects_times_outside(traj):
    with pytest.raises(ValueError, match="outside"):
        traj.at(3.0)


def test_frame_and_csv_agree(traj, tmp_path):
    frame = traj.to_frame()
    assert len(frame) == traj.t.size
    assert {"t", "theta_1", "theta_dot_6", "lower_3", "upper_3", "iterations"} <= set(frame)
    assert np.isnan(frame["theta_dot_1"].iloc[-1])
    path = traj.to_csv(tmp_path / "traj.csv")
    back = np.genfromtxt(path, delimiter=",", names=True)
    np.testing.assert_array_equal(back["theta_4"], traj.theta[:, 3])
    np.testing.assert_array_equal(back["theta_dot_2"][:-1], traj.theta_dot[:, 1])
