"""The benchmark's scenario families: definitions, seeding, limits, the exact x* of each step."""

import numpy as np
import pytest

from benchmarks.scenarios import (
    CONDITION_NUMBERS,
    FAMILIES,
    conditioned_scenarios,
    conditioned_weight,
    paper_scenarios,
    random_scenarios,
    urdf_scenarios,
    weighted_scenarios,
)
from statadj import Trajectory
from statadj.runs.posed import PosedQPs
from statadj.scheme.adjustment import Scheme


def test_paper_family_is_todays_runs_with_w_identity():
    for s in paper_scenarios() + random_scenarios(3):
        assert s.family == "paper" and s.weight is None and s.robot == "mdpr"


def test_weighted_family_is_the_paper_runs_with_inertia():
    paper = paper_scenarios()
    weighted = weighted_scenarios()
    assert [w.name for w in weighted] == [f"inertia-{p.name}" for p in paper]
    for p, w in zip(paper, weighted, strict=True):
        assert (w.theta0, w.theta_d, w.lam, w.tau, w.ramp) == (
            p.theta0,
            p.theta_d,
            p.lam,
            p.tau,
            p.ramp,
        )
        assert w.family == "weighted" and w.weight == "inertia"


def test_conditioned_family_has_the_stated_condition_numbers_and_is_seeded():
    a, b, c = conditioned_scenarios(0), conditioned_scenarios(0), conditioned_scenarios(1)
    assert [s.cond for s in a] == list(CONDITION_NUMBERS)
    assert [s.name for s in a] == [
        "cond-1e1",
        "cond-1e2",
        "cond-1e3",
        "cond-1e4",
        "cond-1e5",
        "cond-1e6",
    ]
    for s, t, u in zip(a, b, c, strict=True):
        W = np.array(s.weight)
        assert s.family == "conditioned"
        np.testing.assert_array_equal(W, W.T)
        assert np.linalg.eigvalsh(W).min() > 0
        assert np.linalg.cond(W) == pytest.approx(s.cond, rel=1e-6)
        assert s.weight == t.weight and s.weight != u.weight


def test_conditioned_weight_has_geometric_mean_one():
    W = conditioned_weight(6, 1e4, np.random.default_rng(0))
    assert np.prod(np.linalg.eigvalsh(W)) == pytest.approx(1.0, rel=1e-9)


def test_urdf_family_pairs_are_inside_the_limits_and_seeded():
    pytest.importorskip("pinocchio")
    try:
        a = urdf_scenarios(3, seed=5)
    except Exception as err:  # example-robot-data absent
        pytest.skip(str(err))
    assert [s.robot for s in a] == ["panda"] * 3 + ["ur5"] * 3
    assert a == urdf_scenarios(3, seed=5) and a != urdf_scenarios(3, seed=6)
    for s in a:
        r = s.make_robot()
        assert s.family == "urdf" and s.weight == "inertia" and len(s.theta0) == r.n
        for theta in (np.array(s.theta0), np.array(s.theta_d)):
            assert np.all(theta > r.theta_lo) and np.all(theta < r.theta_hi)


def test_families_are_named_and_scenario_names_unique():
    assert FAMILIES == ("paper", "weighted", "conditioned", "urdf", "task")
    names = [
        s.name
        for s in paper_scenarios()
        + random_scenarios(2)
        + weighted_scenarios()
        + conditioned_scenarios()
    ]
    assert len(names) == len(set(names))


def quadprog_trajectory(scenario, n_steps, h=0.01):
    """The scenario's closed loop, each step's weighted QP solved by quadprog: a Trajectory with
    the QPs quadprog was handed (its ``qps``)."""
    quadprog = pytest.importorskip("quadprog")
    robot = scenario.make_robot()
    scheme = Scheme(robot, scenario.theta_d, lam=scenario.lam, tau=scenario.tau)
    n = robot.n
    theta = np.empty((n_steps + 1, n))
    theta[0] = scenario.theta0
    xs, lows, ups, zs = (np.empty((n_steps, n)) for _ in range(4))
    Ws = np.empty((n_steps, n, n))
    for k in range(n_steps):
        qp = scheme.qp(k * h, theta[k])
        inertia = scenario.weight == "inertia"
        Ws[k] = robot.inertia(theta[k][None])[0] if inertia else np.array(scenario.weight)
        W = Ws[k].copy()  # quadprog writes into W
        z = zs[k] = scenario.lam * W @ (theta[k] - scheme.theta_d)
        c = np.hstack([np.eye(n), -np.eye(n)])
        if k == 0:  # s(0) = 0 makes the box {0}, which quadprog calls inconsistent
            xs[k] = 0.0
        else:
            xs[k] = quadprog.solve_qp(W, -z, c, np.concatenate([qp.lower, -qp.upper]))[0]
        lows[k], ups[k] = qp.lower, qp.upper
        theta[k + 1] = theta[k] + h * xs[k]
    t = np.arange(n_steps + 1) * h
    zeros = np.zeros(n_steps)
    qps = PosedQPs(Ws, zs, lows, ups)
    return Trajectory(t, theta, xs, lows, ups, zeros.astype(int), zeros, scheme.theta_d, qps=qps)


@pytest.mark.parametrize("which", ["weighted", "conditioned"])
def test_exact_velocities_are_each_steps_optimum(which):
    scenario = weighted_scenarios()[3] if which == "weighted" else conditioned_scenarios()[-1]
    traj = quadprog_trajectory(scenario, 60)
    x_star = scenario.exact_velocities(traj)
    np.testing.assert_allclose(x_star[1:], traj.theta_dot[1:], rtol=0, atol=1e-10)
    np.testing.assert_array_equal(x_star[0], np.zeros(6))  # s(0) = 0: the box is {0}
