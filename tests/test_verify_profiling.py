"""Time and memory of a verification run."""

import sys

import numpy as np

from statadj import MDPR, simulate_batch
from statadj.verify.profiling import peak_rss, profile

ROBOT = MDPR()


def small_batch(**kwargs):
    rng = np.random.default_rng(2)
    theta0, theta_d = ROBOT.random_states(rng, 3), ROBOT.random_states(rng, 3)
    return simulate_batch(theta0, theta_d, tau=[0.2, 0.1, 0.2], keep="summary", **kwargs)


def test_profile_times_the_first_run_and_traces_the_second():
    calls = []

    def run(progress=False):
        calls.append(progress)
        return small_batch()

    batch, prof = profile(run, True)
    assert calls == [True, False]  # the progress bar only on the timed run
    assert batch.m == 3 and prof.wall_time > 0 and prof.peak_traced > 0
    assert prof.repeatable  # the same rows twice give the same final states, bit for bit
    if sys.platform != "win32":
        assert prof.max_rss >= 10 * 2**20 and peak_rss() >= prof.max_rss
