"""M(θ) of the planar chain: symmetric positive definite, and ½θ̇ᵀMθ̇ is the kinetic energy."""

import numpy as np
import pytest

from statadj import MDPR, InputError, Robot, URDFRobot
from statadj.model.inertia import bar_inertias, planar_inertia, planar_inertia_into

from .planar_urdf import planar_chain_urdf


def kinetic_energy_by_finite_differences(robot, theta, dtheta, h=1e-6):
    """T = ½ Σ m_i ‖v_i‖² + ½ Σ I_i φ̇_i², the centre-of-mass velocities v_i by central
    differences of the forward kinematics along θ̇ (independent of Eqs. I1–I3)."""
    fk_plus = robot.forward_kinematics(theta + h * dtheta)
    fk_minus = robot.forward_kinematics(theta - h * dtheta)
    com = lambda p: (p[:-1] + p[1:]) / 2  # noqa: E731 - the midpoint of each link
    v = (com(fk_plus) - com(fk_minus)) / (2 * h)
    phidot = np.cumsum(dtheta)
    return 0.5 * np.sum(robot.link_masses * np.sum(v**2, axis=1)) + 0.5 * np.sum(
        robot.link_inertias * phidot**2
    )


def test_mdpr_inertia_symmetric_positive_definite_and_shapes():
    r = MDPR()
    rng = np.random.default_rng(0)
    theta = rng.uniform(r.theta_lo, r.theta_hi, size=(50, 6))
    m = r.inertia(theta)
    assert m.shape == (50, 6, 6)
    np.testing.assert_array_equal(m, np.swapaxes(m, 1, 2))
    assert np.linalg.eigvalsh(m).min() > 0
    np.testing.assert_array_equal(r.inertia(theta[7]), m[7])


def test_mdpr_inertia_is_the_kinetic_energy():
    r = MDPR()
    rng = np.random.default_rng(1)
    for _ in range(20):
        theta = rng.uniform(r.theta_lo, r.theta_hi)
        dtheta = rng.standard_normal(6)
        expected = kinetic_energy_by_finite_differences(r, theta, dtheta)
        assert 0.5 * dtheta @ r.inertia(theta) @ dtheta == pytest.approx(expected, rel=1e-8)


def test_inertia_does_not_depend_on_joint_one():
    r = MDPR()
    theta = np.array([0.3, 0.4, 0.2, 0.3, 0.1, 0.2])
    shifted = theta + np.array([2.0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(r.inertia(theta), r.inertia(shifted), rtol=1e-13, atol=1e-16)


def test_single_rod_about_its_end():
    # one slender rod about its end: m l² / 3
    m = planar_inertia([0.7], [2.0], [3.0])
    assert m.shape == (1, 1) and m[0, 0] == pytest.approx(3.0 * 4.0 / 3)


def test_two_link_closed_form():
    # the textbook two-link arm: M11 = I1 + I2 + m1 c1² + m2 (l1² + c2² + 2 l1 c2 cos θ2), …
    l1, l2, m1, m2, w = 0.6, 0.4, 2.0, 1.0, 0.05
    c1, c2 = l1 / 2, l2 / 2
    i1, i2 = bar_inertias(np.array([l1, l2]), np.array([m1, m2]), np.array([w, w]))
    t2 = 0.8
    m = planar_inertia([0.1, t2], [l1, l2], [m1, m2], w)
    m11 = i1 + i2 + m1 * c1**2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2 * np.cos(t2))
    m12 = i2 + m2 * (c2**2 + l1 * c2 * np.cos(t2))
    m22 = i2 + m2 * c2**2
    np.testing.assert_allclose(m, [[m11, m12], [m12, m22]], rtol=1e-14)


def test_mdpr_default_masses_are_the_documented_aluminium_bars():
    r = MDPR()
    np.testing.assert_allclose(r.link_masses, 2700 * 0.03 * 0.01 * np.array(MDPR.LINKS))
    np.testing.assert_allclose(
        r.link_masses, [0.24381, 0.2349, 0.1863, 0.18225, 0.17334, 0.08343], rtol=1e-12
    )


def test_mdpr_takes_user_masses():
    r = MDPR(link_masses=np.ones(6), link_widths=0.0)
    np.testing.assert_array_equal(r.link_masses, np.ones(6))
    # with unit masses and rods, M66 = m6 l6² / 3
    assert r.inertia(np.full(6, 0.2))[5, 5] == pytest.approx(MDPR.LINKS[5] ** 2 / 3)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"link_masses": [1.0] * 5}, "masses and widths"),
        ({"link_masses": [1.0, 1, 1, 1, 1, -1]}, "mass must be finite and > 0"),
        ({"link_widths": np.nan}, "width must be finite"),
    ],
)
def test_mdpr_rejects_bad_masses(kwargs, match):
    with pytest.raises(InputError, match=match):
        MDPR(**kwargs)


def test_planar_inertia_rejects_wrong_theta_shape():
    with pytest.raises(InputError, match=r"shape \(3,\)"):
        planar_inertia(np.zeros(4), [1, 1, 1], [1, 1, 1])


def test_compiled_kernels_write_rows_and_one_state():
    r = MDPR()
    theta = np.tile(np.linspace(0.1, 0.3, 6), (3, 1))
    out = np.empty((3, 6, 6))
    planar_inertia_into(theta, r.inertia_params, out)
    np.testing.assert_array_equal(out, r.inertia(theta))
    fn, params = r.compiled_inertia()
    one = np.empty((6, 6))
    fn(theta[1], params, one)
    np.testing.assert_array_equal(one, out[1])
    assert r.has_inertia and Robot([0], [1], 1.0).compiled_inertia() is None


def test_mdpr_inertia_matches_pinocchio_crba_on_an_equivalent_urdf(tmp_path):
    pytest.importorskip("pinocchio")
    r = MDPR()
    path = tmp_path / "mdpr.urdf"
    text = planar_chain_urdf(
        r.link_lengths,
        r.link_masses,
        r.link_widths,
        MDPR.THICKNESS,
        r.theta_lo,
        r.theta_hi,
        r.velocity_limits(np.zeros(6))[1],
    )
    path.write_text(text)
    u = URDFRobot.from_urdf(path)
    rng = np.random.default_rng(2)
    theta = rng.uniform(r.theta_lo, r.theta_hi, size=(20, 6))
    np.testing.assert_allclose(u.inertia(theta), r.inertia(theta), rtol=1e-12, atol=1e-15)


def test_base_robot_without_a_model_refuses():
    r = Robot([0, 0], [1, 1], 1.0)
    with pytest.raises(InputError, match="Robot has no inertia model; pass a weight array"):
        r.inertia(np.zeros(2))


def test_base_robot_with_a_callable_model():
    r = Robot([0, 0], [1, 1], 1.0, inertia=lambda th: np.diag(1.0 + th))
    assert r.has_inertia and not Robot([0, 0], [1, 1], 1.0).has_inertia
    m = r.inertia(np.array([[0.5, 0.25], [0.0, 1.0]]))
    np.testing.assert_array_equal(m, [np.diag([1.5, 1.25]), np.diag([1.0, 2.0])])
    bad = Robot([0, 0], [1, 1], 1.0, inertia=lambda th: np.eye(3))
    with pytest.raises(InputError, match=r"Robot's inertia model must return a finite \(2, 2\)"):
        bad.inertia(np.zeros(2))
    with pytest.raises(InputError, match="inertia must be a callable"):
        Robot([0, 0], [1, 1], 1.0, inertia=np.eye(2))
