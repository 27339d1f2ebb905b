"""Issue 30, defect 4: a solver's report of its own time was believed. A plugin that sleeps 2 ms a
step and reports a nanosecond won the verdict; one that takes 28 ms a step showed no deadline
miss. The harness's outside clock (issue 29) times every solver around ``Solver.solve`` and
ranks on that alone; the report is a second column, flagged."""

from __future__ import annotations

import time

import numpy as np
import pytest

from benchmarks import measure
from benchmarks.scenarios import paper_scenarios
from benchmarks.verdict import KERNEL, PYTHON, ranked
from statadj import QPResult, Solver, Status
from statadj.solvers import SolverSpec
from tests.solver_registry import with_solvers

pytestmark = pytest.mark.hostile

SITUATION_2 = {s.name: s for s in paper_scenarios()}["situation-2"]
STEPS = 10


def _liar(seconds: float) -> type[Solver]:
    class Liar(Solver):
        """Answers the exact clip (W = I) after sleeping ``seconds``; claims a nanosecond."""

        name = "liar"

        def __init__(self, preset="default"):
            self.preset = preset

        def solve(self, qp):
            time.sleep(seconds)
            x = np.clip(-qp.z, qp.lower, qp.upper)
            return QPResult(x, 1, Status.SOLVED, solve_time=1e-9, backend_time=1e-9)

    return Liar


@pytest.fixture
def liar(monkeypatch):

    def register(seconds: float) -> None:
        spec = SolverSpec("liar", _liar(seconds), "statadj", "numpy", description="test only")
        with_solvers(monkeypatch, spec)

    return register


def test_defect_4_a_sleeper_that_claims_a_nanosecond_is_ranked_by_its_sleep(liar):
    liar(2e-3)
    lied = measure.run_one("liar", "high", SITUATION_2, STEPS).row.cells()
    honest = measure.run_one("e47", "high", SITUATION_2, STEPS).row.cells()
    assert lied["success"] and honest["success"]
    assert lied["step_time_median_us"] >= 2000.0
    assert lied["own_clock_flag"].startswith("far below outside clock")
    assert ranked([lied, honest], PYTHON) == ["e47", "liar"]
    assert "liar" not in ranked([lied, honest], KERNEL)  # a flagged report ranks nowhere


def test_defect_4_a_28_ms_step_misses_every_10_ms_deadline(liar):
    liar(28e-3)
    row = measure.run_one("liar", "high", SITUATION_2, STEPS).row.cells()
    assert row["deadline_misses"] == STEPS and row["deadline_us"] == pytest.approx(1e4)
    assert row["step_time_median_us"] >= 28_000.0
