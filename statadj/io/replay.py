"""Saved failures (:meth:`statadj.SolverError.save`): read one back, re-solve it, measure it."""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from statadj.exceptions import SAVED_PREFIX, InputError, SolverError, StatadjError
from statadj.qp.check import measure, validate
from statadj.qp.presets import acceptance, check_preset
from statadj.qp.problem import BoundQP, QPResult
from statadj.solvers import make_solver

__all__ = ["Replay", "replay", "load_failure"]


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
    saved = load_failure(path)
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


def load_failure(path: str | Path) -> SolverError:
    """Read a file written by :meth:`SolverError.save` (or by ``qpsolvers.Problem.save``) back.

    A plain qpsolvers problem file gives an error with solver ``"unknown"``; one with linear
    constraints, or that is not such a file at all, raises :class:`InputError`. (It lives here,
    not beside ``save``: it builds a :class:`BoundQP`, which sits above the exceptions.)
    """
    path = Path(path)
    try:
        data = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, ValueError, zipfile.BadZipFile):
        raise InputError(
            f"{path} is not a saved QP (an .npz file in qpsolvers' Problem.save format)"
        ) from None
    with data:

        def entry(key):
            try:
                return data[key] if key in data.files else None
            except ValueError:  # a pickled None: an unset matrix or vector
                return None

        missing = [k for k in ("P", "q") if entry(k) is None]
        if missing:
            raise InputError(f"{path} holds no QP: entries {missing} are missing")
        linear = [k for k in ("G", "h", "A", "b") if entry(k) is not None]
        if linear:
            raise InputError(
                f"{path} has linear constraints ({', '.join(linear)}); a BoundQP has box "
                "constraints only"
            )
        q = np.asarray(entry("q"), dtype=np.float64).reshape(-1)
        lb, ub = entry("lb"), entry("ub")
        qp = BoundQP(
            np.asarray(entry("P"), dtype=np.float64),
            q,
            np.full(q.shape, -np.inf) if lb is None else np.asarray(lb, dtype=np.float64),
            np.full(q.shape, np.inf) if ub is None else np.asarray(ub, dtype=np.float64),
        ).check()
        detail = f"{SAVED_PREFIX}detail_"
        meta = {
            k[len(SAVED_PREFIX) :]: entry(k).item()
            for k in data.files
            if k.startswith(SAVED_PREFIX) and not k.startswith(detail)
        }
        details = {k[len(detail) :]: float(entry(k)) for k in data.files if k.startswith(detail)}
    step = int(meta.pop("step", -1))
    err = SolverError.__new__(SolverError)  # the message is whole already: no __init__ prefix
    Exception.__init__(err, meta.pop("message", f"a QP loaded from {path}"))
    err.solver = str(meta.pop("solver", "unknown"))
    err.step = None if step < 0 else step
    err.qp = qp
    err.status = str(meta.pop("status", "unknown"))
    err.details = {**details, **meta}
    return err
