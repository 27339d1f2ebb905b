"""The engine's state, each field named once: the settings, the rows, their summary, the record.

Every kernel takes these few arrays instead of dozens of positional arguments:

- ``cfgs`` (1,) of [`CONFIG`][statadj.engine.state.CONFIG]: the run's scalars (a one-element array,
  since a numba parallel region takes no record argument);
- ``inputs`` (m,) of [`INPUT`][statadj.engine.state.INPUT]: each row's λ, τ and step count;
- ``vectors`` (m, 3, n) float: each row's θ, θd and E47's x, indexed by
  ``THETA``, ``THETA_D``,
  ``X`` (the names [`VECTORS`][statadj.engine.state.VECTORS]);
- ``summary`` (m,) of [`SUMMARY`][statadj.engine.state.SUMMARY]: each row's guarantees and outcome;
- ``trace`` (4, m, N + 1, n) float and ``its`` (m, N) int: the record
  ([`TRACE`][statadj.engine.state.TRACE]), empty unless recorded; with the QPs asked for
  (``record_qps``) ``trace`` has a row z, and n rows of W_k when W changes every step
  ([`QP_TRACE`][statadj.engine.state.QP_TRACE]).

``box`` (2, n) is (θ−, θ+), ``work`` a row's scratch ([`work_for`][statadj.engine.state.work_for]).
"""

from __future__ import annotations

import numpy as np

from statadj.compiled import compiled
from statadj.solvers.e47 import EXTRA

__all__ = [
    "CONFIG",
    "INPUT",
    "SUMMARY",
    "GUARANTEES",
    "VECTORS",
    "TRACE",
    "QP_TRACE",
    "CONVERGED_BELOW",
    "OK",
    "BAD_LIMITS",
    "NOT_CONVERGED",
    "INVALID",
    "config",
    "inputs",
    "summary",
    "trace",
    "work_for",
]

#: A row has converged at the first sample with ‖θ − θd‖∞ below this, rad.
CONVERGED_BELOW = 1e-4
#: Row outcomes (``summary["status"]``).
OK, BAD_LIMITS, NOT_CONVERGED, INVALID = 0, 1, 2, 3

#: The run's scalars: h (s), κ (1/s), E47's tol and cap, the check's ε; whether the ramp is on,
#: E47 warm-starts, a failed solve is counted and passed (``mark``), every sample is kept.
CONFIG = np.dtype(
    [
        ("h", "f8"),
        ("kappa", "f8"),
        ("tol", "f8"),
        ("eps", "f8"),
        ("max_iter", "i8"),
        ("ramp", "?"),
        ("warm", "?"),
        ("mark", "?"),
        ("record", "?"),
    ],
    align=True,
)
#: A row's inputs: λ (1/s), τ (s), its number of steps.
INPUT = np.dtype([("lam", "f8"), ("tau", "f8"), ("steps", "i8")], align=True)
#: What the run reports for a row, to every caller (simulate, simulate_batch, any solver).
GUARANTEES = (
    "joint_violation",
    "velocity_violation",
    "bound_violation",
    "iterations",
    "max_iterations",
    "failures",
    "first_failure",
    "convergence_time",
    "initial_speed",
    "final_error",
)
#: A row's summary: [`GUARANTEES`][statadj.engine.state.GUARANTEES], then why it stopped
#: (``status``, at ``fail_step``; for BAD_LIMITS the joint and its faulty limits).
SUMMARY = np.dtype(
    [(name, "i8" if "iterations" in name or "fail" in name else "f8") for name in GUARANTEES]
    + [
        ("status", "i8"),
        ("fail_step", "i8"),
        ("fail_joint", "i8"),
        ("fail_lower", "f8"),
        ("fail_upper", "f8"),
    ],
    align=True,
)
#: The per-row vectors (axis 1 of ``vectors``).
VECTORS = ("theta", "theta_d", "x")
THETA, THETA_D, X = range(3)
#: The recorded samples (axis 0 of ``trace``): θ at N + 1 samples, θ̇ and the bounds at N.
TRACE = ("theta", "theta_dot", "lower", "upper")
T_THETA, T_DOT, T_LOWER, T_UPPER = range(4)
#: The rows ``trace`` has beyond TRACE when the QPs are recorded: z_k, then W_k's n rows
#: (``trace[T_W + i, p, k, j]`` is W_k[i, j]) when W changes every step; a W shared by every
#: step is the run's own, kept once by the caller.
QP_TRACE = ("z", "W")
T_Z, T_W = 4, 5
#: The rows of a row's ``work`` after E47's scratch (n + 6 rows): θ̇±(θ), the QP's bounds and z,
#: then W (n rows) for a W computed per step.
BUFFERS = ("dlo", "dhi", "lo", "hi", "z")
DLO, DHI, LO, HI, Z = range(5)


def config(*, h, kappa, tol, eps, max_iter, ramp, warm, mark, record) -> np.ndarray:
    """``cfgs``: the run's scalars as a (1,) array of [`CONFIG`][statadj.engine.state.CONFIG]."""
    cfgs = np.zeros(1, CONFIG)
    cfgs[0] = (h, kappa, tol, eps, max_iter, ramp, warm, mark, record)
    return cfgs


def inputs(lam: np.ndarray, tau: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """``inputs``: the rows' λ, τ and step counts as an (m,) array of
    [`INPUT`][statadj.engine.state.INPUT]."""
    rows = np.zeros(lam.shape[0], INPUT)
    rows["lam"], rows["tau"], rows["steps"] = lam, tau, steps
    return rows


def summary(theta: np.ndarray, theta_d: np.ndarray) -> np.ndarray:
    """The (m,) [`SUMMARY`][statadj.engine.state.SUMMARY] before the first step of rows at θ (m, n)
    bound for θd."""
    err0 = np.abs(theta - theta_d).max(axis=1)
    out = np.zeros(theta.shape[0], SUMMARY)
    out["first_failure"] = -1
    out["convergence_time"] = np.where(err0 < CONVERGED_BELOW, 0.0, np.nan)
    out["final_error"] = err0
    return out


def trace(
    theta: np.ndarray, longest: int, record: bool, *, z: bool = False, W: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """``(trace, its)`` for rows starting at θ (m, n): NaN and −1 until written; empty if not
    ``record``. ``z`` adds the row of each step's z, ``W`` (with ``z``) the n rows of each
    step's W ([`QP_TRACE`][statadj.engine.state.QP_TRACE])."""
    m, n = theta.shape
    if not record:
        return np.empty((4, 0, 0, n)), np.empty((0, 0), dtype=np.int64)
    rows = len(TRACE) + (1 + (n if W else 0) if z else 0)
    samples = np.full((rows, m, longest + 1, n), np.nan)
    samples[T_THETA, :, 0] = theta
    return samples, np.full((m, longest), -1, dtype=np.int64)


#: Rows of a row's ``work`` beyond 2n.
WORK_EXTRA = EXTRA + len(BUFFERS)


@compiled
def work_for(n):
    """A row's scratch (2n + [`WORK_EXTRA`][statadj.engine.state.WORK_EXTRA], n): E47's (n + EXTRA
    rows, see [`e47_scratch`][statadj.solvers.e47.e47_scratch]), then
    [`BUFFERS`][statadj.engine.state.BUFFERS], then W (n rows)."""
    return np.zeros((2 * n + WORK_EXTRA, n))
