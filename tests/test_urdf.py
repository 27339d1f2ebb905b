"""Robots from URDF: limits read exactly, CRBA inertia, kinematics, clear errors."""

from pathlib import Path

import numpy as np
import pytest

from statadj import InputError
from statadj.model.inertia import planar_inertia

from .planar_urdf import THREE_LINK, planar_chain_urdf

pytest.importorskip("pinocchio")

from statadj.model.urdf import NAMED_ROBOTS, URDFRobot, named_robot  # noqa: E402

THREE = Path(__file__).parent / "data" / "three_link.urdf"


def test_reads_the_shipped_urdf_limits_exactly():
    r = URDFRobot.from_urdf(THREE)
    assert isinstance(r, URDFRobot) and r.n == 3 and r.name == "three_link"
    assert r.joint_names == ("joint1", "joint2", "joint3")
    np.testing.assert_array_equal(r.theta_lo, THREE_LINK["lower"])
    np.testing.assert_array_equal(r.theta_hi, THREE_LINK["upper"])
    lo, hi = r.velocity_limits(np.zeros(3))
    np.testing.assert_array_equal(hi, THREE_LINK["velocity"])
    np.testing.assert_array_equal(lo, -np.array(THREE_LINK["velocity"]))


def test_the_shipped_file_is_what_the_generator_writes():
    assert THREE.read_text() == planar_chain_urdf(name="three_link", **THREE_LINK)


def test_crba_inertia_is_the_planar_chain_and_symmetric():
    r = URDFRobot.from_urdf(THREE)
    rng = np.random.default_rng(0)
    theta = rng.uniform(r.theta_lo, r.theta_hi, size=(10, 3))
    m = r.inertia(theta)
    assert m.shape == (10, 3, 3)
    np.testing.assert_array_equal(m, np.swapaxes(m, 1, 2))
    expected = planar_inertia(
        theta, THREE_LINK["lengths"], THREE_LINK["masses"], THREE_LINK["widths"]
    )
    np.testing.assert_allclose(m, expected, rtol=1e-12)
    assert r.inertia(theta[0]).shape == (3, 3)


def test_forward_kinematics_of_the_planar_urdf():
    r = URDFRobot.from_urdf(THREE)
    theta = np.array([0.3, -0.2, 1.0])
    p = r.forward_kinematics(theta)
    assert p.shape == (4, 3)
    phi = np.cumsum(theta)[:2]
    ell = np.array(THREE_LINK["lengths"][:2])
    # joint 3 sits at the end of link 2; the chain stays in z = 0
    expected = np.array([np.sum(ell * np.cos(phi)), np.sum(ell * np.sin(phi)), 0.0])
    np.testing.assert_allclose(p[3], expected, atol=1e-15)
    assert r.forward_kinematics(np.tile(theta, (2, 1))).shape == (2, 4, 3)


def test_continuous_joint_is_refused_with_its_name(tmp_path):
    text = THREE.read_text().replace(
        '<joint name="joint2" type="revolute">', '<joint name="joint2" type="continuous">'
    )
    path = tmp_path / "continuous.urdf"
    path.write_text(text)
    with pytest.raises(InputError, match="joint 'joint2' is .*continuous.*lock it"):
        URDFRobot.from_urdf(path)
    # locked, it is gone from θ and its link still counts
    r = URDFRobot.from_urdf(path, lock=["joint2"])
    assert r.joint_names == ("joint1", "joint3") and r.n == 2


def test_zero_velocity_limit_is_refused(tmp_path):
    path = tmp_path / "slow.urdf"
    path.write_text(THREE.read_text().replace('velocity="2.25"', 'velocity="0"'))
    with pytest.raises(InputError, match="joint 'joint2' has velocity limit 0"):
        URDFRobot.from_urdf(path)


def test_missing_file_and_unknown_lock(tmp_path):
    with pytest.raises(InputError, match="no URDF file"):
        URDFRobot.from_urdf(tmp_path / "none.urdf")
    with pytest.raises(InputError, match="no joint named 'elbow' to lock"):
        URDFRobot.from_urdf(THREE, lock=["elbow"])
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(InputError, match="bad.urdf"):
        URDFRobot.from_urdf(bad)


def test_lock_at_a_position(tmp_path):
    r0 = URDFRobot.from_urdf(THREE, lock=["joint3"], lock_at=[0.125])
    r1 = URDFRobot.from_urdf(THREE, lock=["joint3"], lock_at=[2.0])
    assert r0.n == 2
    assert not np.allclose(r0.inertia(np.zeros(2)), r1.inertia(np.zeros(2)))
    with pytest.raises(InputError, match="one value per locked joint"):
        URDFRobot.from_urdf(THREE, lock=["joint3"], lock_at=[0.1, 0.2])


@pytest.mark.parametrize("name, n", [("panda", 7), ("ur5", 6)])
def test_named_robots(name, n):
    try:
        r = named_robot(name)
    except InputError as err:
        pytest.skip(str(err))
    assert r.n == n and r.name == name
    mid = (r.theta_lo + r.theta_hi) / 2
    assert np.linalg.eigvalsh(r.inertia(mid)).min() > 0


def test_named_panda_reads_its_urdf_limits():
    try:
        r = named_robot("panda")
    except InputError as err:
        pytest.skip(str(err))
    np.testing.assert_array_equal(r.theta_hi[[3, 5]], [-0.0698, 3.7525])
    np.testing.assert_array_equal(r.velocity_limits(np.zeros(7))[1], [2.175] * 4 + [2.61] * 3)


def test_unknown_named_robot():
    with pytest.raises(InputError, match="unknown robot 'puma'; named robots are panda, ur5"):
        named_robot("puma")
    assert set(NAMED_ROBOTS) == {"panda", "ur5"}
