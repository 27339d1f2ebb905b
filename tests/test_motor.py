"""The MDPR's motor/pulse model: positions, schedules, remainders, and the plant's imperfections."""

import numpy as np
import pytest

import statadj
from statadj import MDPR, InputError, Robot, pulse_schedule
from statadj.model.paper import THETA0_EXPERIMENT, THETA_D_EXPERIMENT
from statadj.plant.motor import (
    MotorModel,
    Motors,
    PulseRounder,
    joint_angles,
    motor_position,
    motor_schedule,
)

ROBOT = MDPR()


@pytest.fixture(scope="module")
def experiment():
    return statadj.simulate(THETA0_EXPERIMENT, THETA_D_EXPERIMENT)


def test_joint_angles_invert_motor_position(rng):
    theta = rng.uniform(ROBOT.theta_lo, ROBOT.theta_hi, size=(50, 6))
    np.testing.assert_allclose(joint_angles(motor_position(theta)), theta, atol=1e-12, rtol=0)


def test_motor_position_is_the_integral_of_eqs_23_24(rng):
    theta = rng.uniform(ROBOT.theta_lo + 0.01, ROBOT.theta_hi - 0.01, size=(20, 6))
    theta_dot = rng.uniform(-0.3, 0.3, size=(20, 6))
    dt = 1e-6
    rate = (motor_position(theta + dt * theta_dot) - motor_position(theta - dt * theta_dot)) / (
        2 * dt
    )
    np.testing.assert_allclose(rate, ROBOT.pulse_rates(theta, theta_dot), rtol=1e-6, atol=1e-6)


def test_schedule_sums_to_the_travel_within_half_a_pulse(experiment, rng):
    lo, hi = ROBOT.theta_lo, ROBOT.theta_hi
    runs = [experiment] + [
        statadj.simulate(rng.uniform(lo, hi), rng.uniform(lo, hi), lam=2.0) for _ in range(3)
    ]
    for traj in runs:
        schedule = motor_schedule(traj)
        travel = motor_position(traj.theta[-1]) - motor_position(traj.theta[0])
        assert schedule.counts.dtype == np.int64
        assert (np.abs(schedule.total - travel) <= 0.5).all()
        # Eqs. (23)-(24) at the midpoint (statadj.pulse_schedule) send the same net pulses within 1.
        assert (np.abs(schedule.total - pulse_schedule(traj).total) <= 1).all()


def test_rounder_carries_remainders_as_the_schedule_does(experiment):
    real = np.diff(motor_position(experiment.theta), axis=0)
    rounder = PulseRounder(6)
    counts = np.array([rounder(r) for r in real])
    np.testing.assert_array_equal(counts, motor_schedule(experiment).counts)
    assert (np.abs(counts.sum(axis=0) - real.sum(axis=0)) <= 0.5).all()
    ideal = PulseRounder(6, integer=False)
    np.testing.assert_array_equal(ideal(real[5]), real[5])


def test_integer_pulses_move_the_motors_exactly():
    plant = Motors(MotorModel(), THETA0_EXPERIMENT, 0.01)
    p0 = motor_position(THETA0_EXPERIMENT)
    counts = np.array([3.0, 0.0, -7.0, 11.0, 1.0, -1.0])
    executed = plant.drive(counts, 0.0)
    np.testing.assert_array_equal(executed, counts)
    np.testing.assert_allclose(motor_position(plant.theta) - p0, counts, atol=1e-8)
    assert plant.theta[1] == THETA0_EXPERIMENT[1]  # no pulse, no motion at all


def test_missed_pulses_stall_and_drift():
    counts = np.full(6, 100.0)
    missing = Motors(MotorModel(miss_rate=0.1, seed=3), THETA0_EXPERIMENT, 0.01)
    lost = counts - np.array([missing.drive(counts, 0.0) for _ in range(50)]).sum(axis=0) / 50
    assert ((lost > 5) & (lost < 15)).all()  # about 10 of every 100
    stalled = Motors(MotorModel(stall=(3, 1.0, 2.0)), THETA0_EXPERIMENT, 0.01)
    assert stalled.drive(counts, 0.5)[2] == 100.0
    before = stalled.theta[2]
    assert stalled.drive(counts, 1.5)[2] == 0.0 and stalled.theta[2] == before
    assert stalled.drive(counts, 2.0)[2] == 100.0
    drifting = Motors(MotorModel(disturbance=1e-3), THETA0_EXPERIMENT, 0.01)
    for _ in range(100):
        drifting.drive(np.zeros(6), 0.0)
    np.testing.assert_allclose(drifting.theta - THETA0_EXPERIMENT, 1e-3, atol=1e-15)


def test_encoder_rounds_and_noise_is_seeded():
    theta = np.array([1.0, 0.3, 0.4, 0.2, 0.2, 0.3])
    coarse = Motors(MotorModel(encoder=8.0), theta, 0.01).measure()
    p = motor_position(coarse)
    np.testing.assert_allclose(p / 8.0, np.rint(p / 8.0), atol=1e-6)
    assert 0 < np.abs(coarse - theta).max() < 1e-3
    noisy = [Motors(MotorModel(noise=1e-4, seed=7), theta, 0.01) for _ in range(2)]
    reads = [np.array([m.measure() for _ in range(400)]) for m in noisy]
    np.testing.assert_array_equal(reads[0], reads[1])
    assert reads[0].std(axis=0) == pytest.approx(np.full(6, 1e-4), rel=0.2)


@pytest.mark.parametrize(
    "model, message",
    [
        (MotorModel(encoder=0.0), "encoder"),
        (MotorModel(noise=-1.0), "noise"),
        (MotorModel(miss_rate=1.0), "miss_rate"),
        (MotorModel(miss_rate=0.1, integer_pulses=False), "integer_pulses"),
        (MotorModel(stall=(7, 0.0, 1.0)), "stall"),
        (MotorModel(stall=(2, 1.0, 1.0)), "stall"),
        (MotorModel(disturbance=(1.0, 2.0)), "disturbance"),
    ],
)
def test_bad_models_say_what_is_allowed(model, message):
    with pytest.raises(InputError, match=message):
        Motors(model, THETA0_EXPERIMENT, 0.01)


def test_only_the_mdpr_has_this_motor_model():
    robot = Robot([0, 0], [1, 1], 1.0)
    with pytest.raises(InputError, match="MDPR"):
        motor_position(np.zeros(2), robot)
