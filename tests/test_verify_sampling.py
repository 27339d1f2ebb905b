"""The random scenarios of a verification run: one seeded draw, in a fixed order."""

import numpy as np
import pytest

from statadj import InputError
from statadj.model.robot import MDPR
from statadj.verify.sampling import choices, draw

ROBOT = MDPR()


def test_draw_is_the_robots_states_then_lam_then_tau():
    s = draw(ROBOT, 50, seed=7, lam=[1.0, 2.0], tau=(0.5, 1.0, 3.0))
    rng = np.random.default_rng(7)
    np.testing.assert_array_equal(s.theta0, ROBOT.random_states(rng, 50))
    np.testing.assert_array_equal(s.theta_d, ROBOT.random_states(rng, 50))
    np.testing.assert_array_equal(s.lam, rng.choice([1.0, 2.0], size=50))
    np.testing.assert_array_equal(s.tau, rng.choice([0.5, 1.0, 3.0], size=50))
    assert (s.seed, s.lam_values, s.tau_values) == (7, (1.0, 2.0), (0.5, 1.0, 3.0))
    assert ((s.theta0 >= ROBOT.theta_lo) & (s.theta0 <= ROBOT.theta_hi)).all()


def test_one_number_is_one_value():
    assert choices("lam", 2) == (2.0,) and choices("tau", np.array([1, 3])) == (1.0, 3.0)


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        (dict(n=0), "n must be an integer >= 1, got 0"),
        (dict(n=2.5), "n must be an integer >= 1, got 2.5"),
        (dict(seed=-1), "seed must be an integer >= 0, got -1"),
        (dict(seed=True), "seed must be an integer >= 0, got True"),
        (dict(lam=[]), "lam needs at least one value"),
        (dict(tau=[1.0, -2.0]), "tau must be a finite number > 0, got -2.0"),
    ],
)
def test_bad_draws_are_refused(kwargs, says):
    args = {"n": 3, "seed": 0, "lam": [1.0], "tau": [1.0], **kwargs}
    with pytest.raises(InputError) as info:
        draw(ROBOT, args.pop("n"), **args)
    assert str(info.value) == says
