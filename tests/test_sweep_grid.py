"""statadj.sweep.grid: the grid's points, rows, chunks, settings and seeded pairs."""

import json

import numpy as np
import pytest

from statadj import MDPR, InputError
from statadj.sweep.grid import GRID_AXES, SweepSpec, make_spec, pair


def test_points_rows_and_chunks():
    spec = make_spec(n=3, lam=[1.0, 2.0], tau=2.0, kappa=[2.0, 4.0], chunk=5)
    assert [a.name for a in GRID_AXES] == [name for name, _ in spec.grid]
    assert spec.points[:3] == [
        {"lam": 1.0, "tau": 2.0, "kappa": 2.0},
        {"lam": 1.0, "tau": 2.0, "kappa": 4.0},
        {"lam": 2.0, "tau": 2.0, "kappa": 2.0},
    ]
    assert (spec.rows, spec.chunks) == (12, 3)
    assert [spec.chunk_range(c) for c in range(3)] == [(0, 5), (5, 10), (10, 12)]
    assert make_spec(n=3).points == [{"lam": 1.0, "tau": 10.0, "kappa": 4.0}]


def test_settings_round_trip_through_json_and_key_them():
    spec = make_spec(n=3, lam=[0.1, 1 / 3], tau=[1.0], seed=7, chunk=2, tol=1e-7)
    again = SweepSpec.from_dict(json.loads(json.dumps(spec.to_dict())))
    assert again == spec and again.key == spec.key
    assert make_spec(n=3, lam=[0.1, 1 / 3], tau=[1.0], seed=8, chunk=2, tol=1e-7).key != spec.key


def test_pair_is_seeded_per_pair_and_inside_the_limits():
    robot = MDPR()
    theta0, theta_d = pair(5, 17)
    rng = np.random.default_rng([5, 17])
    assert np.array_equal(theta0, rng.uniform(robot.theta_lo, robot.theta_hi))
    assert np.array_equal(theta_d, rng.uniform(robot.theta_lo, robot.theta_hi))
    assert not np.array_equal(pair(5, 18)[0], theta0)
    assert ((theta0 >= robot.theta_lo) & (theta0 <= robot.theta_hi)).all()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(max_iter=0), "max_iter must be an integer >= 1, got 0"),
        (dict(h=-0.01), "h must be a finite number > 0, got -0.01"),
        (dict(tol=0), "tol must be a finite number > 0, got 0"),
        (dict(ramp="yes"), "ramp must be True or False, got 'yes'"),
        (dict(lam=True), "lam values must be numbers, got True"),
    ],
)
def test_bad_settings_raise(kwargs, message):
    with pytest.raises(InputError, match=message):
        make_spec(n=2, **kwargs)
