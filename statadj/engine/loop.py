"""The time loop, once: θ_{k+1} = θ_k + h x_k, x_k the E47 optimum of the scheme's QP, for m rows.

:func:`_advance` is one step of a row (the bounds of Eqs. 10 and 14, z = λW(θ − θd), E47 of Eqs.
18–21 warm-started, the ε-KKT check, the guarantees, the Euler step, the record); :func:`_run_rows`
runs every row's whole loop compiled, rows in parallel; :func:`_step_rows` a step whose limits (and
W) Python evaluated; :func:`run` chooses, guards and reports progress. See README, *The engine*.
"""

from __future__ import annotations

import os
import time
import types
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from statadj.engine.progress import Progress
from statadj.exceptions import InputError, SolverError
from statadj.model import inertia, robot
from statadj.qp import check
from statadj.qp.check import OPTIMALITY_SLACK
from statadj.scheme import adjustment as scheme
from statadj.scheme.adjustment import Scheme, bad_limits_message
from statadj.solvers import e47

__all__ = ["run", "raise_failure", "Run", "CONVERGED_BELOW", "MEMORY_SHARE", "MAX_STEPS"]

#: A row has converged at the first sample with ‖θ − θd‖∞ below this, rad.
CONVERGED_BELOW = 1e-4
#: Largest share of the available memory one run may take (env ``STATADJ_MEMORY_SHARE``).
MEMORY_SHARE = float(os.environ.get("STATADJ_MEMORY_SHARE", "0.5"))
#: Most steps one row may take (10⁷: a day of control at h = 10 ms); more means h ≪ duration.
MAX_STEPS = 10_000_000
#: Fewer rows than this run on one thread (see :func:`_run_rows_serial`).
SERIAL_BELOW = 16
#: Row outcomes.
OK, BAD_LIMITS, NOT_CONVERGED, INVALID = 0, 1, 2, 3
#: W kinds inside the kernels: the identity, one matrix for all rows, or the robot's compiled M(θ).
W_IDENTITY, W_MATRIX, W_COMPILED = 0, 1, 2


def _twin(fn: Callable) -> Callable:
    """An uncached copy of the compiled ``fn``, so that it is compiled into the kernels calling it.

    A kernel's call into a function cached in another module is not inlined, and costs about
    a microsecond: more than a whole E47 solve on this problem. The numpy error model makes a
    division by zero inf or NaN, which the check of the answer then reports, instead of an
    exception inside a parallel region.
    """
    return njit(inline="always", error_model="numpy")(fn.py_func)


joint_velocity_limits = _twin(robot.joint_velocity_limits)
limit_fault = _twin(robot.limit_fault)
ramp_factor = _twin(scheme.ramp_factor)
ramped_eta = _twin(scheme.ramped_eta)
linear_term = _twin(scheme.linear_term)
e47_identity = _twin(e47.e47_identity)
e47_kernel = _twin(e47.e47_kernel)
residuals = _twin(check.residuals)


@njit(cache=True)
def _advance(
    p, k, h, s, kappa, theta_lo, theta_hi, theta, theta_d, lam, W, identity, dlo, dhi,
    x, warm, tol, max_iter, eps, mark, lo, hi, z, r, e, out, rec,
):  # fmt: skip
    """Step k of row p from θ = θ_k (n,) to θ_{k+1}, in place; returns OK or why it stopped.

    ``out`` is the summary tuple (worst (m, 3), total and max iterations, failures, first
    failure, convergence time, initial speed, final error), ``rec`` the record tuple (flag,
    θ, θ̇, lower, upper, iterations). With ``mark`` a failed solve is counted and the row goes on
    from its iterate (a projection, Eq. 20, so still inside the box).
    """
    worst, total_its, max_its, failures, first_failure, conv_time, initial_speed, final_error = out
    record, rec_theta, rec_dot, rec_lo, rec_hi, rec_its = rec
    n = theta.shape[0]
    ramped_eta(theta, dlo, dhi, theta_lo, theta_hi, kappa, s, lo, hi)
    linear_term(lam, W, identity, theta, theta_d, z)
    if not warm:
        x[:] = 0.0
    if identity:
        its, converged = e47_identity(z, lo, hi, x, tol, max_iter, r, e)
    else:
        its, converged = e47_kernel(W, z, lo, hi, x, tol, max_iter)
    status = NOT_CONVERGED
    if converged:
        violation, dual, gap, _, _, limit = residuals(
            W, z, lo, hi, x, OPTIMALITY_SLACK * eps, identity, True
        )
        status = OK if violation <= eps and dual <= limit and gap <= limit else INVALID
    if status != OK:
        if not mark:
            return status
        failures[p] += 1
        if first_failure[p] < 0:
            first_failure[p] = k
    joint, velocity, bound = worst[p, 0], worst[p, 1], worst[p, 2]
    err = 0.0
    if k == 0:
        initial_speed[p] = np.abs(x).max()
    for i in range(n):
        v = x[i]
        velocity = max(velocity, dlo[i] - v, v - dhi[i])
        bound = max(bound, lo[i] - v, v - hi[i])
        th = theta[i] + h * v  # θ_{k+1} = θ_k + h x_k
        theta[i] = th
        joint = max(joint, theta_lo[i] - th, th - theta_hi[i])
        err = max(err, abs(th - theta_d[i]))
    worst[p, 0], worst[p, 1], worst[p, 2] = joint, velocity, bound
    total_its[p] += its
    max_its[p] = max(max_its[p], its)
    if np.isnan(conv_time[p]) and err < CONVERGED_BELOW:
        conv_time[p] = (k + 1) * h
    final_error[p] = err
    if record:  # element by element: numba's slice assignment costs a microsecond each
        for i in range(n):
            rec_dot[p, k, i] = x[i]
            rec_lo[p, k, i] = lo[i]
            rec_hi[p, k, i] = hi[i]
            rec_theta[p, k + 1, i] = theta[i]
        rec_its[p, k] = its
    return OK


#: :func:`_advance` compiled into :func:`_run_row`: 15 % more throughput than a call per step
#: (one parallel kernel, :func:`_step_rows`, keeps the call: numba miscompiled it inlined there).
_advance_inline = _twin(_advance)

#: The compiled limits and inertia of the built-in robots (the joint table; planar links): the
#: cached kernels call their twins. A robot's own functions get kernels of their own.
BUILTIN_LIMITS = robot.joint_velocity_limits
BUILTIN_INERTIA = inertia.planar_chain_inertia
_limits = _twin(BUILTIN_LIMITS)
_inertia = _twin(BUILTIN_INERTIA)
#: The inertia parameters passed when W is not M(θ): never read, of the built-in table's type.
_NO_INERTIA = (BUILTIN_INERTIA, np.zeros((1, 3)))


@njit(cache=True, error_model="numpy")
def _run_row(
    p, limits, inertia, w_kind, W0, theta_lo, theta_hi, kappa, h, ramp, theta, theta_d, lam,
    tau, n_steps, x, warm, tol, max_iter, eps, mark, fail, fail_values, out, rec,
):  # fmt: skip
    """The whole time loop of row p.

    ``limits``/``inertia`` are the parameters of the robot's compiled θ̇±(θ) and M(θ);
    ``fail`` (m, 3) receives (status, step, joint) if the row stops, ``fail_values`` (m, 2) the
    faulty limits of BAD_LIMITS; θ[p] then holds the state the failed step started from.
    """
    n = theta.shape[1]
    dlo = np.empty(n)
    dhi = np.empty(n)
    lo = np.empty(n)
    hi = np.empty(n)
    z = np.empty(n)
    r = np.empty(n)
    e = np.empty(n)
    W = W0.copy()
    th, xp, target, rate = theta[p], x[p], theta_d[p], lam[p]
    identity = w_kind == W_IDENTITY
    for k in range(n_steps[p]):
        _limits(th, limits, dlo, dhi)
        j = limit_fault(dlo, dhi)
        if j >= 0:
            fail[p, 0], fail[p, 1], fail[p, 2] = BAD_LIMITS, k, j
            fail_values[p, 0], fail_values[p, 1] = dlo[j], dhi[j]
            return
        if w_kind == W_COMPILED:
            _inertia(th, inertia, W)
        s = ramp_factor(k * h, tau[p], ramp)
        status = _advance_inline(
            p, k, h, s, kappa, theta_lo, theta_hi, th, target, rate, W,
            identity, dlo, dhi, xp, warm, tol, max_iter, eps, mark,
            lo, hi, z, r, e, out, rec,
        )  # fmt: skip
        if status != OK:
            fail[p, 0], fail[p, 1] = status, k
            return


@njit(parallel=True, cache=True)
def _run_rows(
    start, end, limits, inertia, w_kind, W0, theta_lo, theta_hi, kappa, h, ramp, theta, theta_d,
    lam, tau, n_steps, x, warm, tol, max_iter, eps, mark, fail, fail_values,
    worst, total_its, max_its, failures, first_failure, conv_time, initial_speed, final_error,
    record, rec_theta, rec_dot, rec_lo, rec_hi, rec_its,
):  # fmt: skip
    """:func:`_run_row` for rows start..end−1 in parallel, one parallel region for them all.

    The summary and record arrays come one by one (a parallel region takes no tuple of arrays).
    """
    for p in prange(start, end):
        out = (
            worst, total_its, max_its, failures, first_failure, conv_time, initial_speed,
            final_error,
        )  # fmt: skip
        rec = (record, rec_theta, rec_dot, rec_lo, rec_hi, rec_its)
        _run_row(
            p, limits, inertia, w_kind, W0, theta_lo, theta_hi, kappa, h, ramp, theta, theta_d,
            lam, tau, n_steps, x, warm, tol, max_iter, eps, mark, fail, fail_values, out, rec,
        )  # fmt: skip


@njit(cache=True)
def _run_rows_serial(
    start, end, limits, inertia, w_kind, W0, theta_lo, theta_hi, kappa, h, ramp, theta, theta_d,
    lam, tau, n_steps, x, warm, tol, max_iter, eps, mark, fail, fail_values, out, rec,
):  # fmt: skip
    """:func:`_run_row` for rows start..end−1 on this thread: for a few rows, waking the other
    threads costs more than it saves, and waits on any core another process holds."""
    for p in range(start, end):
        _run_row(
            p, limits, inertia, w_kind, W0, theta_lo, theta_hi, kappa, h, ramp, theta, theta_d,
            lam, tau, n_steps, x, warm, tol, max_iter, eps, mark, fail, fail_values, out, rec,
        )  # fmt: skip


@njit(parallel=True, cache=True)
def _step_rows(
    k, active, s, dlo, dhi, W, identity, theta_lo, theta_hi, kappa, h, theta, theta_d, lam,
    x, warm, tol, max_iter, eps, mark, fail,
    worst, total_its, max_its, failures, first_failure, conv_time, initial_speed, final_error,
    record, rec_theta, rec_dot, rec_lo, rec_hi, rec_its,
):  # fmt: skip
    """Step k of rows 0..active−1, from limits (and W, (m, n, n) or (1, n, n)) computed outside."""
    n = theta.shape[1]
    for p in prange(active):
        out = (
            worst, total_its, max_its, failures, first_failure, conv_time, initial_speed,
            final_error,
        )  # fmt: skip
        rec = (record, rec_theta, rec_dot, rec_lo, rec_hi, rec_its)
        lo = np.empty(n)
        hi = np.empty(n)
        z = np.empty(n)
        r = np.empty(n)
        e = np.empty(n)
        Wp = W[p] if W.shape[0] > 1 else W[0]
        status = _advance(
            p, k, h, s[p], kappa, theta_lo, theta_hi, theta[p], theta_d[p], lam[p], Wp,
            identity, dlo[p], dhi[p], x[p], warm, tol, max_iter, eps, mark, lo, hi, z, r, e,
            out, rec,
        )  # fmt: skip
        if status != OK:
            fail[p, 0], fail[p, 1] = status, k


_KERNELS: dict[tuple[Callable, Callable], tuple[Callable, Callable]] = {}


def _rebind(fn: Callable, **names: Callable) -> Callable:
    """A copy of the njit function ``fn`` whose globals ``names`` are replaced (not cached)."""
    py = fn.py_func
    copy = types.FunctionType(py.__code__, {**py.__globals__, **names}, py.__name__)
    return njit(parallel=fn.targetoptions.get("parallel", False))(copy)


def _kernels_for(limits_fn: Callable, inertia_fn: Callable) -> tuple[Callable, Callable]:
    """(parallel, serial) row loops for a robot's compiled functions; built once per process.

    The built-in ones are compiled once and cached on disk; a robot's own functions need a fresh
    compilation in each process (numba caches no kernel that takes a function).
    """
    if limits_fn is BUILTIN_LIMITS and inertia_fn is BUILTIN_INERTIA:
        return _run_rows, _run_rows_serial
    key = (limits_fn, inertia_fn)
    if key not in _KERNELS:
        row = _rebind(_run_row, _limits=limits_fn, _inertia=inertia_fn)
        _KERNELS[key] = (_rebind(_run_rows, _run_row=row), _rebind(_run_rows_serial, _run_row=row))
    return _KERNELS[key]


@dataclass
class Run:
    """What :func:`run` returns: per-row results in the caller's row order.

    Summary arrays have shape (m,) unless stated; recorded arrays are None unless ``record``.
    ``fail`` (m, 3) is (status, step, joint) per row, status OK for a row that ran to its end.
    """

    final_theta: np.ndarray
    final_error: np.ndarray
    convergence_time: np.ndarray
    worst: np.ndarray
    initial_speed: np.ndarray
    iterations: np.ndarray
    max_iterations: np.ndarray
    failures: np.ndarray
    first_failure: np.ndarray
    fail: np.ndarray
    fail_values: np.ndarray
    x: np.ndarray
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


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (Linux: MemAvailable), or None if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def guard(m: int, n: int, n_steps: np.ndarray, h: float, record: bool) -> None:
    """Refuse, before allocating, a run with absurdly many steps or one that would not fit.

    Raises :class:`InputError` saying how much it needs and what to change.
    """
    longest = int(n_steps.max())
    if longest > MAX_STEPS:
        raise InputError(
            f"h = {h!r} s makes {longest:.3g} steps per run, more than the {MAX_STEPS:.0e} allowed "
            "(statadj.engine.loop.MAX_STEPS): use a larger h or a shorter duration"
        )
    need = 8 * m * n * 24  # per-row state, buffers and summary
    if record:
        need += 8 * m * (longest + 1) * (4 * n + 1)  # θ, θ̇, lower, upper, iterations
    avail = available_memory()
    if avail is not None and need > MEMORY_SHARE * avail:
        hint = 'keep="summary", ' if record else ""
        raise InputError(
            f"this run of {m} row(s) x {longest} steps needs {need / 2**30:.3g} GiB, more than "
            f"{MEMORY_SHARE:.0%} of the {avail / 2**30:.3g} GiB available: use {hint}fewer rows or "
            "a larger h (or raise statadj.engine.loop.MEMORY_SHARE)"
        )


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
    mark: bool = False,
    compiled: bool | None = None,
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
        (:mod:`statadj.qp.check`), and whether E47 starts from the previous step's x.
    record, mark
        Keep every sample; count failed solves and go on instead of stopping the row.
    compiled : bool or None
        None: the compiled loop when the robot and W allow it; True: insist on it (InputError if
        they do not); False: the per-step path.
    progress : bool
        A progress bar with an ETA on stderr.
    """
    m, n = theta0.shape
    guard(m, n, n_steps, h, record)
    path = _compiled_path(scheme, compiled)
    # Rows by decreasing step count: the rows still running at a step are then a prefix.
    order = np.argsort(-n_steps, kind="stable")
    rows = _Rows(
        theta=theta0[order].copy(),
        theta_d=np.ascontiguousarray(scheme.rows_theta_d[order]),
        lam=np.ascontiguousarray(scheme.rows_lam[order]),
        tau=np.ascontiguousarray(scheme.rows_tau[order]),
        steps=np.ascontiguousarray(n_steps[order]),
        x=np.zeros((m, n)),
        fail=np.zeros((m, 3), dtype=np.int64),
        fail_values=np.zeros((m, 2)),
    )
    out, rec = _summary(rows.theta, rows.theta_d), _record(rows.theta, int(rows.steps[0]), record)
    bar = Progress(
        m if path else int(rows.steps.sum()), "rows" if path else "row-steps", enabled=progress
    )
    start = time.perf_counter()
    if path:
        _compiled(scheme, path, rows, h, warm, (tol, max_iter, eps, mark), out, rec, bar)
    else:
        _stepwise(scheme, rows, h, warm, (tol, max_iter, eps, mark), out, rec, bar)
    wall = time.perf_counter() - start
    bar.close()
    inv = np.empty(m, dtype=np.int64)
    inv[order] = np.arange(m)
    per_row = dict(zip(_SUMMARY, out, strict=True))
    per_row.update(final_theta=rows.theta, fail=rows.fail, fail_values=rows.fail_values, x=rows.x)
    if record:
        per_row.update(zip(_RECORD, rec[1:], strict=True))
    return Run(
        **{name: values[inv] for name, values in per_row.items()},
        wall_time=wall,
        compiled=path is not None,
        h=h,
        tol=tol,
        max_iter=max_iter,
    )


#: The summary tuple's fields, in the kernels' order, by their names in :class:`Run`.
_SUMMARY = (
    "worst", "iterations", "max_iterations", "failures", "first_failure", "convergence_time",
    "initial_speed", "final_error",
)  # fmt: skip
#: The record tuple's arrays after its flag, by their names in :class:`Run`.
_RECORD = ("theta", "theta_dot", "lower", "upper", "iteration_record")


@dataclass
class _Rows:
    """The rows' state in run order: θ, θd, λ, τ and steps; E47's x; why a row stopped."""

    theta: np.ndarray
    theta_d: np.ndarray
    lam: np.ndarray
    tau: np.ndarray
    steps: np.ndarray
    x: np.ndarray
    fail: np.ndarray
    fail_values: np.ndarray


def _summary(theta: np.ndarray, theta_d: np.ndarray) -> tuple:
    """The kernels' summary tuple (fields :data:`_SUMMARY`), before the first step."""
    m = theta.shape[0]
    err0 = np.abs(theta - theta_d).max(axis=1)
    return (
        np.zeros((m, 3)),  # worst joint, velocity and bound violations
        np.zeros(m, dtype=np.int64),
        np.zeros(m, dtype=np.int64),
        np.zeros(m, dtype=np.int64),
        np.full(m, -1, dtype=np.int64),
        np.where(err0 < CONVERGED_BELOW, 0.0, np.nan),
        np.zeros(m),
        err0,
    )


def _record(theta: np.ndarray, longest: int, record: bool) -> tuple:
    """The kernels' record tuple: (flag, then :data:`_RECORD`); empty arrays if not ``record``."""
    m, n = theta.shape
    if not record:
        empty = np.empty((0, 0, n))
        return False, empty, empty, empty, empty, np.empty((0, 0), dtype=np.int64)
    samples = [np.full((m, longest + k, n), np.nan) for k in (1, 0, 0, 0)]
    samples[0][:, 0] = theta
    return True, *samples, np.full((m, longest), -1, dtype=np.int64)


def _compiled_path(scheme: Scheme, compiled: bool | None) -> tuple | None:
    """The robot's compiled (limits, inertia, W kind), or None for the per-step path."""
    limits = scheme.robot.compiled_limits()
    w_kind, inertia = _weight_kind(scheme)
    can_compile = limits is not None and w_kind is not None
    if compiled and not can_compile:
        what = "velocity limits" if limits is None else f"weight ({scheme.weight.kind})"
        raise InputError(
            f"compiled=True needs compiled {what}, which {scheme.robot.name} does not supply; "
            "see Robot.compiled_limits, or pass compiled=None"
        )
    return (limits, inertia, w_kind) if can_compile and compiled is not False else None


def _compiled(scheme, path, rows, h, warm, solve, out, rec, bar):
    """The compiled path: every row's whole time loop in one kernel call per progress block."""
    (limits_fn, limits), (inertia_fn, inertia), w_kind = path
    robot, weight, r = scheme.robot, scheme.weight, rows
    m, n = r.theta.shape
    parallel, serial = _kernels_for(limits_fn, inertia_fn)
    kernel = serial if m < SERIAL_BELOW else parallel
    W0 = np.ascontiguousarray(weight.matrix if weight.matrix is not None else np.eye(n))
    blocks = np.linspace(0, m, min(m, 50) + 1 if bar.enabled else 2).astype(np.int64)
    state = (
        limits, inertia, w_kind, W0, robot.theta_lo, robot.theta_hi, scheme.kappa, h, scheme.ramp,
        r.theta, r.theta_d, r.lam, r.tau, r.steps, r.x, warm, *solve, r.fail, r.fail_values,
    )  # fmt: skip
    # Rows differ in cost: small dynamic chunks keep both threads busy when a core is shared.
    with numba.parallel_chunksize(max(1, m // (64 * numba.get_num_threads()))):
        for a, b in zip(blocks[:-1], blocks[1:], strict=True):
            if kernel is serial:
                kernel(a, b, *state, out, rec)
            else:
                kernel(a, b, *state, *out, *rec)
            bar.update(int(b - a))


def _weight_kind(scheme: Scheme) -> tuple[int | None, tuple]:
    """The kernels' W kind and the compiled M(θ) (fn, params); kind None when W is Python only."""
    weight = scheme.weight
    if weight.matrix is not None:
        return (W_IDENTITY if weight.identity else W_MATRIX), _NO_INERTIA
    found = scheme.robot.compiled_inertia() if weight.kind == "inertia" else None
    if found is None:
        return None, _NO_INERTIA
    return W_COMPILED, found


def _stepwise(scheme, rows, h, warm, solve, out, rec, bar):
    """The per-step path: the robot's limits (and W) in Python for all running rows each step.

    One row passes its state as (n,), so that a robot written for one state works too.
    """
    robot, weight, r = scheme.robot, scheme.weight, rows
    theta = r.theta
    m, n = theta.shape
    active = np.searchsorted(-r.steps, -np.arange(int(r.steps[0])), side="left")
    s = np.empty(m)
    W = np.ascontiguousarray(weight.matrix[None]) if weight.matrix is not None else None
    for k in range(int(r.steps[0])):
        a = int(active[k])
        if m == 1:
            dlo, dhi = (v[None] for v in scheme.velocity_limits(theta[0].copy()))
        else:
            dlo, dhi = scheme.velocity_limits(np.ascontiguousarray(theta[:a]))
        for p in range(a):
            s[p] = ramp_factor(k * h, r.tau[p], scheme.ramp)
        Wk = W if W is not None else np.ascontiguousarray(weight.rows(theta[:a]))
        _step_rows(
            k, a, s, dlo, dhi, Wk, weight.identity, robot.theta_lo, robot.theta_hi,
            scheme.kappa, h, theta, r.theta_d, r.lam, r.x, warm, *solve, r.fail, *out, *rec,
        )  # fmt: skip
        bar.update(a)
        if r.fail[:a, 0].any():
            return


def raise_failure(run: Run, scheme: Scheme, solver: str, eps: float, *, batch: bool) -> None:
    """Raise the error of the earliest failed step of ``run``, if any row stopped on one.

    Faulty robot limits are an :class:`InputError`; a solve that missed tol or an answer that
    failed the check a :class:`SolverError` carrying the row's QP, rebuilt by ``scheme``.
    """
    stopped = np.flatnonzero(run.fail[:, 0])
    if not stopped.size:
        return
    step = int(run.fail[stopped, 1].min())
    rows = [int(p) for p in stopped if run.fail[p, 1] == step]
    p = rows[0]
    status, _, joint = (int(v) for v in run.fail[p])
    theta_k = run.final_theta[p]  # a row stops at the state its failed step started from
    where = f"row {p}: " if batch else ""
    if status == BAD_LIMITS:
        lo, hi = run.fail_values[p]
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
