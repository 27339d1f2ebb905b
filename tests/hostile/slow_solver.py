"""Test-only solver of defect 7 (issue 20), registered on import: slow to start, quick to run.

``slowstart`` is the exact oracle behind a slow import (1.5 s) and a slow first solve (2.5 s, as
a backend compiling on its first call would): its runs take milliseconds, its worker's start-up
and warm-up seconds. The benchmark imports it in every worker
(``--plugin tests.hostile.slow_solver``).
"""

import time

from statadj.qp.problem import Solver
from statadj.solvers import SolverSpec, make_solver, register

time.sleep(1.5)  # a slow import


class SlowStart(Solver):
    name = "slowstart"
    first = True  # per process: the first solve is the slow one

    def __init__(self, preset="default"):
        self.preset = preset
        self.inner = make_solver("exact", preset=preset)

    def solve(self, qp):
        if SlowStart.first:
            SlowStart.first = False
            time.sleep(2.5)
        return self.inner.solve(qp)


register(
    SolverSpec("slowstart", SlowStart, "statadj", "numpy", description="test only: slow start")
)
