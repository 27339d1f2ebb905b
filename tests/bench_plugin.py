"""Test-only solvers for the benchmark's robustness tests, registered on import.

``crash`` kills its process at the first solve, as a segfaulting backend would; ``hang`` never
returns; ``wrong`` answers x = 0, which fails the checks once the ramp opens the box. The
harness imports this module in every worker (``--plugin tests.bench_plugin``).
"""

import os
import time

import numpy as np

from statadj.qp.problem import QPResult, Solver, Status
from statadj.solvers import SolverSpec, register


class CrashSolver(Solver):
    name = "crash"

    def __init__(self, preset="default", **options):
        self.preset = preset  # what make_solver checks it was built at

    def solve(self, qp):
        os._exit(70)


class HangSolver(Solver):
    name = "hang"

    def __init__(self, preset="default", **options):
        self.preset = preset  # what make_solver checks it was built at

    def solve(self, qp):
        while True:
            time.sleep(1)


register(SolverSpec("crash", CrashSolver, "statadj", "numpy", description="test only: crashes"))
register(SolverSpec("hang", HangSolver, "statadj", "numpy", description="test only: hangs"))


class WrongSolver(Solver):
    """Claims x = 0 for every QP: valid while the ramp closes the box, invalid after."""

    name = "wrong"

    def __init__(self, preset="default", **options):
        self.preset = preset  # what make_solver checks it was built at

    def solve(self, qp):
        return QPResult(np.zeros(qp.n), 1, Status.SOLVED, 0.0)


register(SolverSpec("wrong", WrongSolver, "statadj", "numpy", description="test only: wrong x"))
