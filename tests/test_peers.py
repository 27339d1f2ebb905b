"""The batched peers: the recorded sequence and each peer's answers on it (issue 10)."""

import numpy as np
import pytest

from statadj.model.robot import MDPR
from statadj.scheme.adjustment import Scheme
from statadj.verify.peers import PEERS, record, run_peers

ROBOT = MDPR()


@pytest.fixture(scope="module")
def sample():
    rng = np.random.default_rng(5)
    theta0 = rng.uniform(ROBOT.theta_lo, ROBOT.theta_hi, size=(3, 6))
    theta_d = rng.uniform(ROBOT.theta_lo, ROBOT.theta_hi, size=(3, 6))
    lam, tau = np.array([1.0, 2.0, 1.0]), np.array([0.3, 0.2, 0.3])
    seq = record(theta0, theta_d, lam, tau, tau, robot=ROBOT, kappa=4.0, h=0.01, ramp=True)
    return theta0, theta_d, lam, tau, seq


def test_record_poses_each_rows_own_qps_then_pads(sample):
    theta0, theta_d, lam, tau, seq = sample
    assert seq.z.shape == (30, 3, 6) and seq.active.sum(axis=0).tolist() == [30, 20, 30]
    for p in range(3):
        scheme = Scheme(ROBOT, theta_d[p], lam=lam[p], tau=tau[p])
        theta = theta0[p].copy()
        for k in range(int(seq.active[:, p].sum())):
            qp = scheme.qp(k * 0.01, theta)
            np.testing.assert_array_equal(seq.z[k, p], qp.z)
            np.testing.assert_array_equal(seq.lower[k, p], qp.lower)
            np.testing.assert_array_equal(seq.upper[k, p], qp.upper)
            np.testing.assert_array_equal(seq.x[k, p], np.clip(-qp.z, qp.lower, qp.upper))
            theta = theta + 0.01 * seq.x[k, p]
    np.testing.assert_array_equal(seq.z[20:, 1], np.broadcast_to(seq.z[19, 1], (10, 6)))


def test_every_installed_peer_solves_the_recorded_qps(sample):
    seq = sample[-1]
    peers, skipped = run_peers(seq)
    assert {p.name for p in peers} | set(skipped) == set(PEERS)
    for peer in peers:
        assert peer.failures == 0 and peer.max_deviation < 1e-8, peer
        assert peer.wall_time > 0 and peer.solves_per_second > 0
        # The fixed-size batches solve padded rows too; the daqp loop only the active ones.
        expected = seq.active.sum() if peer.name == "daqp.native loop" else seq.active.size
        assert peer.solves == expected, peer
