import numpy as np
import pytest

from statadj import MDPR, InputError, Robot, Scheme
from statadj.model.paper import THETA0, THETA_D


def test_eta_combines_joint_and_velocity_limits():
    robot = Robot([0.0, 0.0], [1.0, 1.0], [2.0, 2.0])
    s = Scheme(robot, [0.5, 0.5], kappa=4.0, ramp=False)
    lo, hi = s.eta(np.array([0.1, 0.95]))
    # Joint 1 near its lower limit: κ(θ− − θ) = −0.4 binds; joint 2 near its upper: κ·0.05 = 0.2.
    np.testing.assert_allclose(lo, [-0.4, -2.0])
    np.testing.assert_allclose(hi, [2.0, 0.2])


def test_qp_without_ramp_is_eqs_11_12():
    s = Scheme(MDPR(), THETA_D, lam=2.0, ramp=False)
    qp = s.qp(3.0, THETA0)
    np.testing.assert_array_equal(qp.W, np.eye(6))
    np.testing.assert_allclose(qp.z, 2.0 * (THETA0 - THETA_D))
    lo, hi = s.eta(THETA0)
    np.testing.assert_array_equal(qp.lower, lo)
    np.testing.assert_array_equal(qp.upper, hi)


def test_ramp_is_eq_14():
    s = Scheme(MDPR(), THETA_D, tau=10.0)
    assert s.ramp_factor(0.0) == 0.0
    assert s.ramp_factor(5.0) == pytest.approx(np.sin(np.pi / 4))
    assert s.ramp_factor(10.0) == 1.0
    assert s.ramp_factor(12.0) == 1.0  # held after τ
    qp = s.qp(5.0, THETA0)
    np.testing.assert_allclose(qp.upper, np.sin(np.pi / 4) * s.eta(THETA0)[1])
    z = s.qp(0.0, THETA0)
    np.testing.assert_array_equal(z.lower, 0.0)
    np.testing.assert_array_equal(z.upper, 0.0)


def test_scheme_rejects_bad_parameters():
    with pytest.raises(InputError, match="lam"):
        Scheme(MDPR(), THETA_D, lam=0.0)
    with pytest.raises(InputError, match="theta_d"):
        Scheme(MDPR(), THETA_D + 10)


def test_step_poses_every_rows_qp_as_qp_does():
    rng = np.random.default_rng(2)
    robot = MDPR()
    theta = rng.uniform(robot.theta_lo, robot.theta_hi, size=(4, 6))
    theta_d = rng.uniform(robot.theta_lo, robot.theta_hi, size=(4, 6))
    s = Scheme(robot, theta_d, lam=[0.5, 1.0, 2.0, 3.0], tau=[1.0, 2.0, 3.0, 4.0])
    lo, hi, z = s.step(1.5, theta)
    for p in range(4):
        qp = s.qp(1.5, theta[p], row=p)
        np.testing.assert_array_equal(lo[p], qp.lower)
        np.testing.assert_array_equal(hi[p], qp.upper)
        np.testing.assert_array_equal(z[p], qp.z)
    with pytest.raises(InputError, match="scheme's shape"):
        s.step(0.0, theta[:2])


def test_posed_is_the_qp_and_the_limits_it_was_built_from():
    robot = MDPR()
    scheme = Scheme(robot, 0.5 * (robot.theta_lo + robot.theta_hi), lam=1.0, tau=10.0)
    theta = robot.theta_lo + 0.3 * (robot.theta_hi - robot.theta_lo)
    qp, dlo, dhi = scheme.posed(2.0, theta)
    ref = scheme.qp(2.0, theta)
    for got, want in ((qp.W, ref.W), (qp.z, ref.z), (qp.lower, ref.lower), (qp.upper, ref.upper)):
        np.testing.assert_array_equal(got, want)
    want_lo, want_hi = scheme.velocity_limits(theta)
    np.testing.assert_array_equal(dlo, want_lo)
    np.testing.assert_array_equal(dhi, want_hi)
    assert (dlo < 0).all() and (dhi > 0).all()
