"""The engine's entry: [`run`][statadj.engine.run.run] chooses the path, builds the state, runs it
and returns a [`Run`][statadj.engine.run.Run]; [`raise_failure`][statadj.engine.run.raise_failure]
turns a row that stopped into the error a step would raise."""

from __future__ import annotations

import threading
import time
from contextlib import nullcontext
from dataclasses import dataclass
from typing import Literal, get_args

import numba
import numpy as np

from statadj.engine import state as st
from statadj.engine.compiled_path import kernels_for, run_compiled
from statadj.engine.progress import Progress
from statadj.engine.resources import guard
from statadj.engine.state import BAD_LIMITS, INVALID
from statadj.engine.stepwise import run_stepwise
from statadj.exceptions import InputError, SolverError
from statadj.qp import check
from statadj.scheme.adjustment import Scheme, bad_limits_message

__all__ = ["run", "raise_failure", "Run", "Engine", "ENGINES"]

#: How a run is executed: ``"auto"`` the whole time loop compiled when the robot's limits and W
#: can be compiled, else ``"stepwise"``; ``"compiled"`` insist on the compiled loop
#: ([InputError][statadj.exceptions.InputError] if the robot cannot give it); ``"stepwise"``
#: the robot's limits and W evaluated in Python once per step, then one compiled step of every row.
Engine = Literal["auto", "compiled", "stepwise"]
#: The values of [Engine][statadj.engine.run.Engine], in order.
ENGINES: tuple[str, ...] = get_args(Engine)

#: Held around the parallel kernels' calls while numba's threading layer may not be thread-safe:
#: ``workqueue`` (a machine without OpenMP or TBB gets it) aborts the process (rc 134) when two
#: threads enter a parallel region at once. Re-entrant: a robot's Python callback may run a batch.
_PARALLEL_LOCK = threading.RLock()
#: Layers that take concurrent parallel calls (numba's docs, *The Threading Layers*).
_THREAD_SAFE_LAYERS = ("tbb", "omp")


@dataclass
class Run:
    """What [`run`][statadj.engine.run.run] returns, rows in the caller's order.

    ``summary`` (m,) is [`SUMMARY`][statadj.engine.state.SUMMARY] (guarantees and outcome per row);
    the recorded arrays are None unless ``record``, ``z`` (m, N, n) and ``W`` unless
    ``record_qps`` too: W (n, n) when every step of every row had the same (the identity, a
    constant W: the array the kernels were handed), else (m, N, n, n), W_k of each row's step.
    """

    final_theta: np.ndarray
    x: np.ndarray
    summary: np.ndarray
    wall_time: float
    compiled: bool
    h: float
    tol: float
    max_iter: int
    theta: np.ndarray | None = None
    theta_dot: np.ndarray | None = None
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    iteration_record: np.ndarray | None = None
    z: np.ndarray | None = None
    W: np.ndarray | None = None


def run(
    scheme: Scheme,
    theta0: np.ndarray,
    n_steps: np.ndarray,
    *,
    h: float,
    tol: float,
    max_iter: int,
    eps: float,
    warm: bool = True,
    record: bool = True,
    record_qps: bool = False,
    mark: bool = False,
    engine: Engine = "auto",
    progress: bool = False,
) -> Run:
    """Run row p of ``scheme`` from θ(0) = theta0[p] (m, n) for n_steps[p] steps of h seconds.

    Parameters
    ----------
    scheme : Scheme
        The QP of every step, with m rows (its θd, λ, τ).
    theta0 : ndarray, shape (m, n)
        Checked initial states, rad.
    n_steps : ndarray of int, shape (m,)
        Steps per row.
    h, tol, max_iter, eps, warm
        Sampling gap (s), E47's stopping tolerance and iteration cap, the ε of the answer check
        ([`statadj.qp.check`][statadj.qp.check]), and whether E47 starts from the previous step's x.
    record, record_qps, mark
        Keep every sample; with ``record``, keep every step's QP as the kernels solved it too
        (``Run.z``, ``Run.W``); count failed solves and go on instead of stopping the row.
    engine : {"auto", "compiled", "stepwise"}
        The path ([Engine][statadj.engine.run.Engine]): the compiled loop when the robot and W
        allow it, insist on it, or the per-step path.
    progress : bool
        A progress bar with an ETA on stderr.
    """
    m, n = theta0.shape
    record_qps = record and record_qps
    per_step_W = record_qps and scheme.weight.matrix is None
    guard(m, n, n_steps, h, record, qp_rows=(1 + n * per_step_W) * record_qps)
    path = _compiled_path(scheme, engine)
    # Rows by decreasing step count: the rows still running at a step are then a prefix.
    order = np.argsort(-n_steps, kind="stable") if m > 1 else np.zeros(1, dtype=np.int64)
    vectors = np.zeros((m, len(st.VECTORS), n))
    vectors[:, st.THETA] = theta0[order]
    vectors[:, st.THETA_D] = scheme.rows_theta_d[order]
    steps = n_steps[order]
    inputs = st.inputs(scheme.rows_lam[order], scheme.rows_tau[order], steps)
    summary = st.summary(vectors[:, st.THETA], vectors[:, st.THETA_D])
    trace, its = st.trace(vectors[:, st.THETA], int(steps[0]), record, z=record_qps, W=per_step_W)
    state = (inputs, vectors, summary, trace, its)
    cfgs = st.config(
        h=h,
        kappa=scheme.kappa,
        tol=tol,
        eps=eps,
        max_iter=max_iter,
        ramp=scheme.ramp,
        warm=warm,
        mark=mark,
        record=record,
    )
    robot = scheme.robot
    box = np.stack((robot.theta_lo, robot.theta_hi))
    bar = Progress(
        m if path else int(steps.sum()), "rows" if path else "row-steps", enabled=progress
    )
    start = time.perf_counter()
    with _parallel_guard():
        if path:
            (limits_fn, limits), (inertia_fn, inertia), W0 = path
            blocks = np.linspace(0, m, min(m, 50) + 1 if bar.enabled else 2).astype(np.int64)
            kernels = kernels_for(limits_fn, inertia_fn)
            run_compiled(kernels, cfgs, box, limits, W0, inertia, state, blocks, bar)
        else:
            run_stepwise(scheme, cfgs, box, state, bar)
    wall = time.perf_counter() - start
    bar.close()
    out = _result(order, state, wall, path is not None, h, tol, max_iter, record)
    if record_qps and not per_step_W:  # the one W both paths hand their kernels
        out.W = np.ascontiguousarray(scheme.weight.matrix)
    return out


def _parallel_guard():
    """``_PARALLEL_LOCK``, unless numba's threading layer is known to be thread-safe.

    The layer is chosen at the first parallel call (``numba.threading_layer()`` raises before),
    so the calls are serialised until a parallel call has shown it to be ``tbb`` or ``omp``.
    """
    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel region launched yet: the layer is not chosen
        layer = None
    return nullcontext() if layer in _THREAD_SAFE_LAYERS else _PARALLEL_LOCK


def _result(order, state, wall, compiled, h, tol, max_iter, record) -> Run:
    """The [`Run`][statadj.engine.run.Run] of a finished state, rows back in the caller's order."""
    _, vectors, summary, trace, its = state
    inv = np.empty_like(order)
    inv[order] = np.arange(order.shape[0])
    out = Run(
        final_theta=vectors[inv, st.THETA],
        x=vectors[inv, st.X],
        summary=summary[inv],
        wall_time=wall,
        compiled=compiled,
        h=h,
        tol=tol,
        max_iter=max_iter,
    )
    if record:
        N = its.shape[1]
        out.theta = trace[st.T_THETA, inv]
        out.theta_dot, out.lower, out.upper = (
            trace[k, inv, :N] for k in (st.T_DOT, st.T_LOWER, st.T_UPPER)
        )
        out.iteration_record = its[inv]
        if trace.shape[0] > st.T_Z:
            out.z = trace[st.T_Z, inv, :N]
        if trace.shape[0] > st.T_W:  # trace[T_W + i, p, k, j] = W_k[i, j] → W[p, k, i, j]
            n = trace.shape[-1]
            out.W = np.ascontiguousarray(trace[st.T_W : st.T_W + n, inv, :N].transpose(1, 2, 0, 3))
    return out


def _compiled_path(scheme: Scheme, engine: Engine) -> tuple | None:
    """``((limits fn, params), (inertia fn, params), W0)`` for the compiled path, or None.

    W0 is None for the identity and W for a constant W; the inertia parameters are None unless
    W is the robot's compiled M(θ) (W0 None then).
    """
    robot, weight = scheme.robot, scheme.weight
    limits = robot.compiled_limits()
    inertia: tuple = (None, None)
    W0 = None if weight.identity else weight.matrix
    can_compile = limits is not None
    if weight.matrix is None:
        found = robot.compiled_inertia() if weight.kind == "inertia" else None
        can_compile = can_compile and found is not None
        if found is not None:
            inertia = found
    if engine == "compiled" and not can_compile:
        what = "velocity limits" if limits is None else f"weight ({weight.kind})"
        raise InputError(
            f"engine='compiled' needs compiled {what}, which {robot.name} does not supply; "
            "see Robot.compiled_limits, or pass engine='auto'"
        )
    if W0 is not None:
        W0 = np.ascontiguousarray(W0)
    return (limits, inertia, W0) if can_compile and engine != "stepwise" else None


def raise_failure(run: Run, scheme: Scheme, solver: str, eps: float, *, batch: bool) -> None:
    """Raise the error of the earliest failed step of ``run``, if any row stopped on one.

    Faulty robot limits are an [`InputError`][statadj.exceptions.InputError]; a solve that missed
    tol or an answer that failed the check a [`SolverError`][statadj.exceptions.SolverError]
    carrying the row's QP, rebuilt by ``scheme``.
    """
    outcome = run.summary
    stopped = np.flatnonzero(outcome["status"])
    if not stopped.size:
        return
    step = int(outcome["fail_step"][stopped].min())
    rows = [int(p) for p in stopped if outcome["fail_step"][p] == step]
    p = rows[0]
    status, joint = int(outcome["status"][p]), int(outcome["fail_joint"][p])
    theta_k = run.final_theta[p]  # a row stops at the state its failed step started from
    where = f"row {p}: " if batch else ""
    if status == BAD_LIMITS:
        lo, hi = outcome["fail_lower"][p], outcome["fail_upper"][p]
        raise InputError(where + bad_limits_message(scheme.robot, joint, theta_k, lo, hi))
    h = run.h
    qp = scheme.qp(step * h, theta_k, row=p)
    if status == INVALID:
        check.validate(qp, run.x[p], eps, solver=solver, step=step)
    what = f" for row(s) {rows}" if batch else ""
    raise SolverError(
        f"returned status 'max_iter': E47 did not reach tol = {run.tol:g} within "
        f"{run.max_iter} iterations at t = {step * h:.4g} s{what}",
        solver=solver,
        step=step,
        qp=qp,
        status="max_iter",
        rows=rows,
    )
