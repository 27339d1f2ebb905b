"""benchmarks/floors.py: each native's binding floor answers as its adapter does, and only natives
(and e47) have one. No timing asserts: the times are only checked to be per-QP wall times."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import statadj
from benchmarks import floors
from statadj import BoundQP
from statadj.exceptions import InputError
from statadj.model.paper import THETA0, THETA_D
from statadj.solvers import solver_specs
from statadj.solvers.exact import ExactSolver

PRESET = "high"
#: Natives fast enough for a unit test (the slow JAX and QTQP ones are left out).
FAST = sorted(
    s.name
    for s in solver_specs()
    if s.name.endswith(".native")
    and s.name in floors.floor_names()
    and not s.slow
    and s.name in statadj.available_solvers()
)


class _Recorder(ExactSolver):
    def __init__(self) -> None:
        super().__init__()
        self.qps: list[BoundQP] = []

    def solve(self, qp):
        self.qps.append(BoundQP(qp.W, qp.z.copy(), qp.lower.copy(), qp.upper.copy()))
        return super().solve(qp)


@functools.cache
def situation_2() -> tuple[BoundQP, ...]:
    """Situation 2's first 30 QPs (W = I, one array, as the engine hands a constant W)."""
    recorder = _Recorder()
    statadj.simulate(THETA0, THETA_D, solver=recorder, duration=0.3)
    return tuple(recorder.qps)


def test_floors_exist_for_e47_and_every_native_only():
    names = floors.floor_names()
    assert "e47" in names and "daqp.native" in names and "osqp.native" in names
    assert "qpax.native" in names and "jaxopt_osqp.native" in names
    assert all(n == "e47" or n.endswith(".native") for n in names)
    for name in ("daqp", "exact", "nope", "e47.engine"):
        assert not floors.has_floor(name)


@pytest.mark.parametrize("name", ["nope", "daqp", "exact"])
def test_floor_refuses_a_solver_without_one_in_one_line(name):
    with pytest.raises(InputError, match=f"no binding floor for solver '{name}'; floors exist for"):
        floors.floor(name, situation_2(), PRESET)


def test_floor_refuses_an_empty_sequence():
    with pytest.raises(InputError, match="at least one QP"):
        floors.floor("e47", [], PRESET)


@pytest.mark.parametrize("name", ["e47", *FAST])
def test_a_floor_answers_as_its_adapter_does(name):
    qps = situation_2()
    result = floors.floor(name, qps, PRESET)
    assert result.solver == name and result.what
    assert result.times.shape == (len(qps),) and (result.times > 0).all()
    adapter = statadj.make_solver(name, preset=PRESET)
    x = np.array([adapter.solve(qp).x for qp in qps])
    # The same binding with the same settings and warm start: the same answers.
    np.testing.assert_allclose(result.x, x, atol=1e-9, rtol=0)


def test_a_floor_follows_a_new_w_as_its_adapter_does():
    # Every other W scaled by 3 (a new array each step): the floor must hand each one over.
    qps = [
        BoundQP(qp.W * (1.0 + 2.0 * (k % 2)), qp.z, qp.lower, qp.upper)
        for k, qp in enumerate(situation_2())
    ]
    for name in ("daqp.native", "osqp.native"):
        adapter = statadj.make_solver(name, preset=PRESET)
        x = np.array([adapter.solve(qp).x for qp in qps])
        np.testing.assert_allclose(floors.floor(name, qps, PRESET).x, x, atol=1e-8, rtol=0)


def test_paired_times_the_adapter_and_its_floor_on_every_qp():
    qps = situation_2()
    pair = floors.paired("daqp.native", qps, PRESET)
    assert pair.adapter.shape == pair.floor.shape == (len(qps),)
    assert (pair.adapter > 0).all() and (pair.floor > 0).all()
    assert np.isfinite(pair.overhead)
