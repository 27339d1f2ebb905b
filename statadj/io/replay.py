"""Re-solve a saved failure (:meth:`statadj.SolverError.save`) and measure the answer."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from statadj.exceptions import SolverError, StatadjError
from statadj.qp.check import measure, validate
from statadj.qp.presets import acceptance, check_preset
from statadj.qp.problem import QPResult
from statadj.solvers import make_solver

__all__ = ["Replay", "replay"]


@dataclass(frozen=True)
class Replay:
    """One re-solve of a saved QP and :mod:`statadj.qp.check`'s measures of its answer.

    Attributes
    ----------
    saved : SolverError
        What the file records: the QP, the solver, step, status and message of the failure.
    solver, preset : str
        What it was re-solved with.
    result : QPResult or None
        The answer (None when the solver raised).
    error : str
        Why the answer fails the checks ("" when it passes).
    measures : dict
        ``violation``, ``dual``, ``gap``, ``kkt``, ``distance`` (−1 for a non-diagonal W) and
        ``limit``, as :func:`statadj.qp.check.measure` computes them at ε = ``tolerance``.
    tolerance : float
        ε of the preset.
    """

    saved: SolverError
    solver: str
    preset: str
    result: QPResult | None
    error: str
    measures: dict
    tolerance: float

    @property
    def passed(self) -> bool:
        """True when the answer passes the checks the benchmark applies."""
        return not self.error


def replay(path: str | Path, solver: str, preset: str | None = None) -> Replay:
    """Load the QP saved at ``path`` and solve it cold with ``solver`` at ``preset``.

    ``preset`` defaults to the one the file records (the benchmark saves it), else ``default``.
    Raises :class:`InputError` for a file that holds no box QP, an unknown solver or preset.
    """
    saved = SolverError.load(path)
    preset = check_preset(preset or str(saved.details.get("preset", "default")))
    qp_solver = make_solver(solver, preset=preset)
    eps = acceptance(preset)
    qp = saved.qp
    try:
        result = qp_solver.solve(qp)
    except StatadjError:
        raise
    except Exception as exc:  # a backend's own failure, reported as the benchmark would
        return Replay(saved, solver, preset, None, f"raised {type(exc).__name__}: {exc}", {}, eps)
    x = np.asarray(result.x, dtype=np.float64).reshape(-1)
    if x.shape != qp.z.shape:
        return Replay(saved, solver, preset, result, f"x has shape {x.shape}", {}, eps)
    measures = {k: float(v) for k, v in measure(qp, x, eps)._asdict().items()}
    error = "" if result.success else f"returned status {result.status.value!r}"
    if not error:
        try:
            validate(qp, x, eps, solver=solver)
        except SolverError as exc:
            error = str(exc).split(": ", 1)[-1]
    return Replay(saved, solver, preset, result, error, measures, eps)
