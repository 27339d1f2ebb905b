"""Does the paper's E47 stopping floor explain the experiment's joint-1 difference?

The paper's E47 stopped at a residual and from a start it does not state; statadj's, warm-started
to ‖E(x)‖₂ ≤ 1e-10, leaves no floor. :class:`ColdE47` is the paper's iteration (Eqs. 18–21) started
afresh every step from a corner of the box and stopped at ‖E(x)‖₂ ≤ ε; :func:`match_joint_2` finds
the ε whose experiment leaves joint 2 (at θd2 from the start) the paper's printed floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import statadj
from statadj.model import paper
from statadj.qp.problem import BoundQP, QPResult, Solver, Status
from statadj.solvers.e47 import e47_kernel, e47_scratch

#: Stopping tolerances ε tried, on ‖E(x)‖₂ (rad/s).
TOLERANCES = np.geomspace(5e-7, 5e-6, 11)
#: Where each cold start begins: the box's upper corner x+ or its lower corner x−. (From x = 0
#: the floor is nil on a joint whose optimum is 0: with W = I every E47 iteration halves x − x* on
#: the free coordinates, so such a joint never leaves 0.)
STARTS = ("upper", "lower")
MAX_ITER = 100_000


class ColdE47(Solver):
    """E47 (Eqs. 18–21) from the box's ``start`` corner at every step, stopped at ‖E‖₂ ≤ tol."""

    name = "e47-cold"
    warm_starts = False

    def __init__(self, tol: float, start: str) -> None:
        self.tol = tol
        self.start = start

    def reset(self) -> None:
        """Nothing carries over between steps."""

    def solve(self, qp: BoundQP) -> QPResult:
        x = (qp.upper if self.start == "upper" else qp.lower).copy()
        scratch = e47_scratch(qp.n)
        iterations, ok = e47_kernel(qp.W, qp.z, qp.lower, qp.upper, x, self.tol, MAX_ITER, scratch)
        return QPResult(x, iterations, Status.SOLVED if ok else Status.MAX_ITER, 0.0)


@dataclass(frozen=True)
class FloorMatch:
    """The cold-started E47 that best reproduces the experiment's joint-2 floor, from one start.

    Attributes
    ----------
    start : str
        ``"upper"`` or ``"lower"``.
    tol : float
        Its stopping tolerance ε, rad/s.
    experiment : ndarray, shape (6,)
        Its final errors on Section 5's experiment, rad.
    situation_1 : ndarray, shape (6,)
        Its final errors on Table III's Situation 1 (λ = 1, τ = 30 s), whose true errors are
        below 1e-11 rad: the floor alone, rad.
    """

    start: str
    tol: float
    experiment: np.ndarray
    situation_1: np.ndarray


def _final_error(run: paper.PaperRun, solver: Solver) -> np.ndarray:
    """|e_i(τ)| of the paper's ``run`` with ``solver``, rad."""
    return statadj.simulate(
        run.theta0, run.theta_d, lam=run.lam, tau=run.tau, ramp=run.ramp, solver=solver
    ).final_error


def match_joint_2() -> list[FloorMatch]:
    """For each start, the ε of :data:`TOLERANCES` nearest (in ratio) the printed joint-2 floor."""
    printed = paper.ERRORS_EXPERIMENT[1]
    matches = []
    for start in STARTS:
        runs = {
            tol: _final_error(paper.RUNS["experiment"], ColdE47(tol, start)) for tol in TOLERANCES
        }
        tol = min(runs, key=lambda t: abs(np.log(runs[t][1] / printed)))
        s1 = _final_error(paper.RUNS["situation-1"], ColdE47(tol, start))
        matches.append(FloorMatch(start, float(tol), runs[tol], s1))
    return matches
