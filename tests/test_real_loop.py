"""The real loop: the QP scheme closed loop on the measured θ, and open-loop replays of plans."""

import numpy as np
import pytest

import statadj
from statadj.baselines import ruckig_profile
from statadj.model.paper import THETA0, THETA0_EXPERIMENT, THETA_D, THETA_D_EXPERIMENT
from statadj.plant.motor import MotorModel, joint_angles, motor_position
from statadj.plant.real_loop import closed_loop, open_loop

IDEAL = MotorModel(integer_pulses=False)
TASKS = [(THETA0_EXPERIMENT, THETA_D_EXPERIMENT), (THETA0, THETA_D)]


@pytest.fixture(scope="module")
def experiment():
    return statadj.simulate(THETA0_EXPERIMENT, THETA_D_EXPERIMENT)


@pytest.mark.parametrize("theta0, theta_d", TASKS)
def test_closed_loop_without_imperfections_is_the_ideal_run(theta0, theta_d):
    ideal = statadj.simulate(theta0, theta_d)
    run = closed_loop(theta0, theta_d, IDEAL)
    assert np.abs(run.trajectory.theta - ideal.theta).max() <= 1e-12
    assert np.abs(run.trajectory.theta_dot - ideal.theta_dot).max() <= 1e-10
    np.testing.assert_array_equal(run.measured, run.trajectory.theta)


def test_open_replay_without_imperfections_is_the_plan(experiment):
    run = open_loop(experiment, IDEAL)
    assert np.abs(run.trajectory.theta - experiment.theta).max() <= 1e-12


def test_integer_pulses_sum_to_the_commanded_travel_within_half_a_pulse(experiment):
    run = closed_loop(THETA0_EXPERIMENT, THETA_D_EXPERIMENT)
    assert (run.sent == np.rint(run.sent)).all()
    assert (np.abs(run.sent.sum(axis=0) - run.commanded.sum(axis=0)) <= 0.5).all()
    np.testing.assert_array_equal(run.executed, run.sent)
    moved = motor_position(run.trajectory.theta[-1]) - motor_position(THETA0_EXPERIMENT)
    np.testing.assert_allclose(moved, run.sent.sum(axis=0), atol=1e-6)
    replay = open_loop(experiment)
    travel = np.diff(motor_position(experiment.theta[[0, -1]]), axis=0)[0]
    assert (np.abs(replay.sent.sum(axis=0) - travel) <= 0.5).all()
    # Whole pulses cost at most half a pulse of angle more than the ideal run's error.
    p_d = motor_position(THETA_D_EXPERIMENT)
    half_pulse = np.abs(joint_angles(p_d + 0.5) - THETA_D_EXPERIMENT) * 1.01
    for r in (run, replay):
        assert (r.trajectory.final_error <= experiment.final_error + half_pulse).all()


def test_closed_loop_recovers_from_a_stall_that_open_loops_do_not():
    model = MotorModel(stall=(3, 0.5, 1.5))
    closed = closed_loop(THETA0_EXPERIMENT, THETA_D_EXPERIMENT, model)
    replay = open_loop(statadj.simulate(THETA0_EXPERIMENT, THETA_D_EXPERIMENT), model)
    ruckig = open_loop(ruckig_profile(THETA0_EXPERIMENT, THETA_D_EXPERIMENT, duration=10.0), model)
    assert closed.trajectory.final_error[2] < 2e-4
    assert replay.trajectory.final_error[2] > 1e-2 and ruckig.trajectory.final_error[2] > 1e-2
    assert (closed.executed[50:150, 2] == 0).all()


def test_closed_loop_noise_is_seeded_and_feeds_back():
    model = MotorModel(encoder=4.0, noise=1e-5, seed=11)
    a = closed_loop(THETA0_EXPERIMENT, THETA_D_EXPERIMENT, model, duration=2.0)
    b = closed_loop(THETA0_EXPERIMENT, THETA_D_EXPERIMENT, model, duration=2.0)
    np.testing.assert_array_equal(a.trajectory.theta, b.trajectory.theta)
    assert np.abs(a.measured - a.trajectory.theta).max() > 0
    assert a.trajectory.params["driver"] == "closed loop" and a.trajectory.params["seed"] == 11


def test_closed_loop_checks_its_arguments():
    with pytest.raises(statadj.InputError, match="kappa"):
        closed_loop(THETA0, THETA_D, kappa=200.0)
    with pytest.raises(statadj.InputError, match="theta0"):
        closed_loop(THETA0 + 9, THETA_D)
