"""Shared fixtures: the paper's runs, computed once per test session."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import statadj
from statadj.model.paper import RUNS, THETA0, THETA_D


@functools.cache
def paper_run(lam: float, tau: float, ramp: bool, solver: str = "e47") -> statadj.Trajectory:
    """One of the paper's Section 4 runs (cached: trajectories are immutable)."""
    return statadj.simulate(THETA0, THETA_D, lam=lam, tau=tau, ramp=ramp, solver=solver)


#: (lam, tau, ramp) of every Section 4 run the paper reports: Figs. 2, 3 and Situations 1–3.
PAPER_RUNS = [(r.lam, r.tau, r.ramp) for name, r in RUNS.items() if name != "experiment"]


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)
