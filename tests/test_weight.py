"""W beyond the identity: the weight argument, its checks, and E47 against the exact oracle."""

import numpy as np
import pytest

from statadj import MDPR, E47Solver, InputError, Robot, simulate, simulate_batch
from statadj.model.paper import THETA0, THETA_D
from statadj.scheme.weight import resolve_weight

ROBOT = MDPR()


def spd(n, cond, seed):
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return q @ np.diag(np.geomspace(1.0, cond, n)) @ q.T


W10 = spd(6, 10.0, 1)


@pytest.mark.parametrize(
    "weight,match",
    [
        (np.triu(W10), "symmetric"),
        (-W10, "positive definite; its smallest eigenvalue"),
        (np.full((6, 6), np.nan), "finite"),
        (np.eye(5), r"shape \(6, 6\)"),
        ("kinetic", "weight must be None, 'identity', 'inertia'"),
        (lambda th: -np.eye(6), "W\\(theta\\) at theta = .* positive definite"),
        (lambda th: np.eye(3), "W\\(theta\\) at theta = .*shape \\(6, 6\\)"),
    ],
)
def test_bad_weights_are_refused(weight, match):
    with pytest.raises(InputError, match=match):
        simulate(THETA0, THETA_D, tau=0.1, weight=weight)


def test_inertia_needs_a_model():
    robot = Robot([0.0, 0.0], [1.0, 1.0], 1.0)
    with pytest.raises(InputError, match="no inertia model"):
        simulate([0.2, 0.2], [0.8, 0.8], robot=robot, tau=0.1, weight="inertia")


def test_the_identity_given_as_an_array_is_the_paper():
    assert resolve_weight(np.eye(6), ROBOT).identity
    a = simulate(THETA0, THETA_D, tau=1.0, weight=np.eye(6))
    np.testing.assert_array_equal(a.theta, simulate(THETA0, THETA_D, tau=1.0).theta)


def test_z_is_lam_w_times_the_error():
    from statadj import Scheme

    qp = Scheme(ROBOT, THETA_D, lam=2.0, weight=W10).qp(3.0, THETA0)
    np.testing.assert_allclose(qp.z, 2.0 * W10 @ (THETA0 - THETA_D), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(qp.W, W10, rtol=0, atol=1e-15)


@pytest.mark.parametrize("weight", ["constant", "inertia"])
def test_e47_and_exact_agree_at_every_step_of_situation_2(weight):
    W = W10 if weight == "constant" else "inertia"
    exact = simulate(THETA0, THETA_D, weight=W, solver="exact")
    # tol bounds the natural residual of Eq. (18); x* is up to cond(W) times farther.
    e47 = simulate(THETA0, THETA_D, weight=W, solver=E47Solver(tol=1e-12))
    assert e47.params["engine"] == "compiled"
    np.testing.assert_allclose(e47.theta, exact.theta, atol=1e-9, rtol=0)
    # proxqp.native's ε-KKT answers on M(θ) (cond ≈ 1e4) sit farther from x*: 3.3e-6 rad here.
    bounds = {"daqp": 1e-6, "proxqp.native": 1e-6 if weight == "constant" else 1e-5}
    for name, atol in bounds.items():
        other = simulate(THETA0, THETA_D, weight=W, solver=name, preset="high")
        np.testing.assert_allclose(other.theta, exact.theta, atol=atol, rtol=0)


def test_compiled_inertia_equals_the_per_step_path():
    fast = simulate(THETA0, THETA_D, tau=2.0, weight="inertia")
    slow = simulate(THETA0, THETA_D, tau=2.0, weight=ROBOT.inertia)  # a Python callable
    assert fast.params["engine"] == "compiled" and slow.params["engine"] == "per-step limits"
    np.testing.assert_allclose(fast.theta, slow.theta, atol=1e-12, rtol=0)


def test_weighted_batch_rows_are_simulate():
    rng = np.random.default_rng(4)
    theta0 = rng.uniform(ROBOT.theta_lo, ROBOT.theta_hi, size=(3, 6))
    theta_d = rng.uniform(ROBOT.theta_lo, ROBOT.theta_hi, size=(3, 6))
    for W in (W10, "inertia"):
        batch = simulate_batch(theta0, theta_d, tau=0.5, weight=W)
        assert batch.compiled and batch.weight in ("constant", "inertia")
        for p in range(3):
            one = simulate(theta0[p], theta_d[p], tau=0.5, weight=W)
            np.testing.assert_array_equal(batch.trajectory(p).theta, one.theta)
