"""Natives under W(θ): a new W keeps the warm start and is updated in place where it can be.

The W(θ) sequence is recorded from the MDPR under W = M(θ) (Situation 2, ``weight="inertia"``):
steps 100–139, where three to six of the six bounds are active and M(θ) is a new array every
step. A second sequence scales every other W of it by 3, so that an adapter which kept the old
W would answer visibly wrong (0.37 rad/s off for OSQP, measured). README, *Solvers*.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import statadj
from statadj import BoundQP
from statadj.qp.check import measure
from statadj.qp.presets import acceptance
from statadj.solvers.backends import BACKENDS
from statadj.solvers.backends.base import (
    AdapterStarts,
    Answer,
    Backend,
    Identity,
    NativeSolver,
    Options,
    Starts,
)
from statadj.solvers.exact import ExactSolver
from tests.tiers import sized

PRESET = "high"
STEPS = slice(100, 140)
#: Largest |x − x_fresh|∞ of a kept model's answer, rad/s: both are ε-KKT points, and Clarabel's
#: kept model keeps the set-up W's equilibration (1.5e-5 apart, measured); a stale W is 0.37.
AGREEMENT = 1e-4

#: The JAX natives (qpax, jaxopt_osqp: slow, compiling per shape) take every W in each call;
#: their test is tests/test_lean_adapters.py.
UPDATES = sorted(
    n
    for n, r in BACKENDS.items()
    if r.identity.native and r.starts.native.updates_weight and not r.identity.slow
)
REBUILDS = sorted(
    n for n, r in BACKENDS.items() if r.identity.native and not r.starts.native.updates_weight
)
#: Those whose kept model or warm arm starts from the previous step, and gains by it here.
#: Not: the interior-point methods (clarabel, piqp, gurobi's barrier, highs), which save the
#: setup, not iterations; pyqpmad (Goldfarb–Idnani starts from the unconstrained optimum);
#: proxqp, whose x-only warm start takes more iterations than its cold start (702 against 629
#: on steps 0–49, as in the W = I families of bench.md); quadprog, which takes no start.
GAINS = {"daqp": ("hot",), "osqp": ("hot", "warm"), "qpalm": ("hot", "warm"),
         "scs": ("hot", "warm"), "qtqp": ("warm",)}  # fmt: skip


class _Recorder(ExactSolver):
    """The exact oracle, keeping a copy of every QP it is handed."""

    def __init__(self) -> None:
        super().__init__()
        self.qps: list[BoundQP] = []

    def solve(self, qp: BoundQP):
        self.qps.append(BoundQP(qp.W.copy(), qp.z.copy(), qp.lower.copy(), qp.upper.copy()))
        return super().solve(qp)


@functools.cache
def recorded() -> tuple[BoundQP, ...]:
    """The QPs of Situation 2's first 140 steps under W = M(θ)."""
    recorder = _Recorder()
    statadj.simulate(
        statadj.THETA0, statadj.THETA_D, weight="inertia", solver=recorder, duration=1.4
    )
    return tuple(recorder.qps)


def w_theta() -> tuple[BoundQP, ...]:
    """The W(θ) sequence (module doc)."""
    return recorded()[STEPS]


@functools.cache
def jumping() -> tuple[BoundQP, ...]:
    """``w_theta`` with every other W scaled by 3."""
    return tuple(
        BoundQP(qp.W * (1.0 + 2.0 * (k % 2)), qp.z, qp.lower, qp.upper)
        for k, qp in enumerate(w_theta())
    )


def _native(backend: str, start: str) -> NativeSolver:
    name = BACKENDS[backend].native_name
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed or cannot run here")
    return statadj.make_solver(name, preset=PRESET, start=start)


def _counting(solver: NativeSolver) -> list[int]:
    """Count ``solver``'s setups (the list's one entry)."""
    count, setup = [0], solver._setup

    def counted(qp):
        count[0] += 1
        return setup(qp)

    solver._setup = counted
    return count


def _iterations(solver: NativeSolver, qps) -> int:
    return sum(solver.solve(qp).iterations for qp in qps)


def test_the_facts_say_which_natives_update_w_in_place():
    for row in BACKENDS.values():
        if row.identity.native is not None:
            overrides = row.identity.native._update_weight is not NativeSolver._update_weight
            assert row.starts.native.updates_weight == overrides, row.name
    assert {"osqp", "proxqp", "piqp", "clarabel", "qpalm"} <= set(UPDATES)
    assert {"scs", "qtqp", "quadprog"} == set(REBUILDS)


@pytest.mark.slow
@pytest.mark.parametrize("sequence", [w_theta, jumping], ids=["w_theta", "jumping"])
@pytest.mark.parametrize("backend", sized(UPDATES))
def test_a_kept_model_takes_each_new_w_in_place_and_answers_as_a_fresh_one(backend, sequence):
    kept, fresh = _native(backend, "hot"), _native(backend, "cold")
    setups = _counting(kept)
    eps = acceptance(PRESET)
    for step, qp in enumerate(sequence()):
        x, x_fresh = kept.solve(qp).x, fresh.solve(qp).x
        if measure(qp, x_fresh, eps).passes(eps):  # where a fresh model solves it, so does this
            assert measure(qp, x, eps).passes(eps), step
            assert np.max(np.abs(x - x_fresh)) <= AGREEMENT, step
    assert setups == [1], "set up again on a change of W alone"


@pytest.mark.parametrize("backend", REBUILDS)
def test_a_native_that_cannot_update_w_rebuilds_and_is_still_handed_the_warm_start(backend):
    row = BACKENDS[backend]
    solver = _native(backend, row.starts.native.arms[0])
    setups, handed, solve = _counting(solver), [], solver._solve

    def spied(qp, fresh):
        handed.append(solver._x is not None)
        return solve(qp, fresh)

    solver._solve = spied
    qps = w_theta()
    for qp in qps:
        assert solver.solve(qp).x is not None
    assert setups == [len(qps)]
    assert all(handed[1:]) == (row.starts.native.warm_primal or bool(row.starts.native.hot))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("backend", "start"), [(b, s) for b, arms in sorted(GAINS.items()) for s in arms]
)
def test_starting_from_the_previous_step_takes_fewer_iterations_under_w_theta(backend, start):
    qps = w_theta()
    cold = _iterations(_native(backend, "cold"), qps)
    assert _iterations(_native(backend, start), qps) < cold


def test_every_native_that_starts_from_the_previous_step_is_measured_or_says_why_not():
    for name, row in BACKENDS.items():
        if row.identity.native is not None and row.native_warm and name not in GAINS:
            # jaxopt_osqp: its first call compiles for seconds, too slow for this tier (that it
            # compiles once per shape is tests/test_lean_adapters.py's test).
            assert name in ("proxqp", "pyqpmad", "jaxopt_osqp"), (
                f"{name}: add it to GAINS or say why not"
            )


def _toy_row(**starts) -> Backend:
    """The row of a backend no module declares, its native adapter ``_Toy``."""
    return Backend(
        "toy",
        Identity(qpsolvers=False, native=_Toy),
        Options(lambda eps: {}),
        AdapterStarts(native=Starts(warm_primal=True, updates="nothing", **starts)),
    )


class _Toy(NativeSolver):
    """A native of no backend: the clip of −z/diag(W), recording what each solve started from."""

    in_place = False

    def _import(self) -> None:
        self.setups, self.starts = 0, []

    def _setup(self, qp):
        self.setups += 1
        return "toy"

    def _update(self, qp) -> None:
        """Nothing to update."""

    def _update_weight(self, qp) -> bool:
        return self.in_place

    def _solve(self, qp, fresh):
        self.starts.append(self._x is not None)
        return Answer(np.clip(-qp.z / np.diag(qp.W), qp.lower, qp.upper), 1, math.nan)


def _box(W: np.ndarray, n_finite: int = 2) -> BoundQP:
    upper = np.array([1.0] * n_finite + [np.inf] * (2 - n_finite))
    return BoundQP(W, np.array([0.5, -0.5]), -upper, upper)


@pytest.mark.parametrize("in_place", [False, True])
def test_a_new_w_keeps_the_warm_start_and_another_structure_drops_it(in_place):
    toy = _Toy(_toy_row(), start="warm")
    assert toy.name == "toy.native"
    toy.in_place = in_place
    toy.solve(_box(np.eye(2)))
    toy.solve(_box(2.0 * np.eye(2)))  # a new W array: the same problem
    assert toy.starts == [False, True]
    toy.solve(BoundQP(np.eye(3), np.zeros(3), -np.ones(3), np.ones(3)))  # another n
    assert toy.starts[-1] is False


@pytest.mark.parametrize("in_place", [False, True])
def test_the_hot_arm_sets_up_again_on_a_new_w_only_where_the_model_cannot_take_it(in_place):
    toy = _Toy(_toy_row(persistent=True), start="hot")
    toy.in_place = in_place
    for scale in (1.0, 2.0, 3.0):
        toy.solve(_box(scale * np.eye(2)))
    assert toy.setups == (1 if in_place else 3)
    assert toy.starts == [False, True, True]


def test_a_kept_highs_model_gets_the_time_limit_per_run_not_in_total():
    """HiGHS's time_limit is on its run clock, which a kept model accumulates: once one run has
    used the limit up (step 100 takes HiGHS over a second), the next runs must still solve."""
    if "highs.native" not in statadj.available_solvers():
        pytest.skip("highs.native is not installed")
    limit = 0.2
    solver = statadj.make_solver("highs.native", preset=PRESET, time_limit=limit)
    qps = recorded()
    solver.solve(qps[100])
    assert solver._model.getRunTime() >= limit
    assert all(solver.solve(qp).status.name == "SOLVED" for qp in qps[101:104])
