"""Replay a recorded bound-QP sequence through one solver, in order:
[`solve_sequence`][statadj.runs.sequence_run.solve_sequence].

Unlike a closed-loop run, the QPs are fixed (a user's controller recorded them, or
[`statadj.io.sequence.read_sequences`][statadj.io.sequence.read_sequences] read them back), so every
solver sees the same
instances and a warm or hot start carries what the previous step left. Each call is timed by
the outside clock (``perf_counter`` around ``Solver.solve`` alone; the copy handed to the
solver and the check are outside it), every answer is checked as in a run
([`statadj.qp.check.solve_checked`][statadj.qp.check.solve_checked]), and its distance to the exact
optimum
([`statadj.solvers.exact.exact_solution`][statadj.solvers.exact.exact_solution]) is recorded.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from statadj.exceptions import InputError
from statadj.qp.check import solve_timed
from statadj.qp.presets import acceptance
from statadj.qp.problem import BoundQP, Solver
from statadj.runs.simulate import solver_for
from statadj.solvers.exact import exact_solution

if TYPE_CHECKING:  # io sits above runs: a QPSequence is taken by its fields, never imported
    from statadj.io.export import QPSequence

__all__ = ["SequenceRun", "solve_sequence"]


@dataclass(frozen=True)
class SequenceRun:
    """One solver's replay of a QP sequence of N steps of n variables.

    Attributes
    ----------
    solver, preset, start : str
        The solver's registry name, its accuracy preset and its start arm (cold, warm, hot).
    steps : ndarray of int, shape (N,)
        The control-step index of each QP.
    x : ndarray, shape (N, n)
        The checked answer of each step.
    solve_time : ndarray, shape (N,)
        The outside clock of each ``Solver.solve`` call, s.
    backend_time : ndarray, shape (N,)
        The solver's own clock, s (NaN where it keeps none).
    iterations : ndarray of int, shape (N,)
        Iterations the solver reported.
    distance : ndarray, shape (N,)
        ‖x − x*‖∞ to the exact optimum x* of each step.
    """

    solver: str
    preset: str
    start: str
    steps: np.ndarray
    x: np.ndarray
    solve_time: np.ndarray
    backend_time: np.ndarray
    iterations: np.ndarray
    distance: np.ndarray

    @property
    def max_distance(self) -> float:
        """The largest distance to the exact optimum over the sequence."""
        return float(self.distance.max()) if self.distance.size else 0.0


def solve_sequence(
    qps: QPSequence | Sequence[BoundQP],
    solver: str | Solver = "e47",
    *,
    preset: str = "default",
    start: str | None = None,
) -> SequenceRun:
    """Solve every QP of ``qps`` in order with one solver instance (reset once, at the start).

    Parameters
    ----------
    qps : QPSequence or sequence of BoundQP
        The QPs, all of one size n.
    solver : str or Solver
        A registry name (built with ``preset`` and ``start``) or an instance.
    preset : str
        Accuracy preset; every answer is validated against it.
    start : str, optional
        ``cold``, ``warm`` or ``hot``, where the solver supports it (default: its own).

    Raises
    ------
    InputError
        An empty sequence, mixed sizes, a bad preset or a start the solver cannot run.
    SolverError
        The solver failed at a step, or its answer failed the check.
    """
    if hasattr(qps, "qps") and hasattr(qps, "steps"):  # a QPSequence
        steps, items = list(qps.steps), list(qps.qps)
    else:
        items = list(qps)
        steps = list(range(len(items)))
    if len(steps) != len(items):
        raise InputError(f"the sequence has {len(items)} QPs but {len(steps)} steps")
    if not items or not all(isinstance(qp, BoundQP) for qp in items):
        raise InputError("solve_sequence needs one or more BoundQP instances")
    n = items[0].n
    if any(qp.n != n for qp in items):
        raise InputError("the QPs of a sequence must all have the same size n")
    inner = solver_for(solver, preset, start)
    eps = acceptance(inner.preset)
    inner.reset()
    N = len(items)
    x = np.empty((N, n))
    solve_time = np.empty(N)
    backend_time = np.empty(N)
    iterations = np.empty(N, dtype=np.int64)
    distance = np.empty(N)
    for i, (k, qp) in enumerate(zip(steps, items, strict=True)):
        result, solve_time[i] = solve_timed(inner, qp, eps=eps, step=k)
        x[i] = result.x
        backend_time[i] = result.backend_time
        iterations[i] = result.iterations
        distance[i] = float(np.max(np.abs(result.x - exact_solution(qp))))
    return SequenceRun(
        inner.name,
        inner.preset,
        inner.start,
        np.asarray(steps, dtype=np.int64),
        x,
        solve_time,
        backend_time,
        iterations,
        distance,
    )
