"""Test-only solvers for the benchmark's robustness tests, registered on import.

``crash`` kills its process at the first solve, as a segfaulting backend would; ``hang`` never
returns. The harness imports this module in every worker (``--plugin tests.bench_plugin``).
"""

import os
import time

from statadj.qp import Solver
from statadj.solvers import SolverSpec, register


class CrashSolver(Solver):
    name = "crash"

    def __init__(self, **options):
        pass

    def solve(self, qp):
        os._exit(70)


class HangSolver(Solver):
    name = "hang"

    def __init__(self, **options):
        pass

    def solve(self, qp):
        while True:
            time.sleep(1)


register(SolverSpec("crash", CrashSolver, "statadj", "numpy", description="test only: crashes"))
register(SolverSpec("hang", HangSolver, "statadj", "numpy", description="test only: hangs"))
