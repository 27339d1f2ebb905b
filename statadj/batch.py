"""Many adjustments at once: the time loop of :func:`statadj.simulate` over a batch of scenarios.

Scenario p (row p of the (m, n) arrays) is exactly the run ``simulate(theta0[p], theta_d[p],
lam=lam[p], tau=tau[p], ...)``: the same bounds (the scheme's Eq. 10 and ramp of Eq. 14), the same
E47 iteration (Eqs. 18–21, warm-started from the previous step, stopped at ‖E‖₂ ≤ tol) and the same
Euler step θ_{k+1} = θ_k + h x_k, with the same floating-point operations in the same order, so
the two agree bit for bit. Each step is vectorised over the scenarios: one call of
``robot.velocity_limits`` on (m, n), one of the scheme's Eq. (10), one of the parallel batched E47
kernel, and one compiled pass that checks the step (:func:`step_checks`).

Durations. With ``duration=None`` each scenario runs for its own τ (as ``simulate`` does), so rows
with different τ have different step counts N_p = τ_p / h: the loop runs to the longest, a row
stops at its own T_p = N_p h, and its summary and trajectory end there (trajectory arrays are
padded with NaN after a row's end). A scalar ``duration`` applies to every row.

Solver failures. A row whose E47 solve does not reach ``tol`` within ``max_iter`` iterations is
never silently accepted: by default (``on_failure="raise"``) the run stops with a
:class:`SolverError` that names the row(s) and the step; with ``on_failure="mark"`` the run goes
on from the non-converged iterate (still inside the step's box, as it is a projection, Eq. 20) and
the summary counts the row's failed steps and its first one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from statadj.exceptions import InputError, SolverError
from statadj.qp import BoundQP
from statadj.robot import Robot
from statadj.scheme import Scheme, ramp_factor
from statadj.solvers.e47 import DEFAULT_MAX_ITER
from statadj.solvers.e47_batch import e47_batch_identity_kernel
from statadj.trajectory import Trajectory
from statadj.validation import count, kappa_h, positive, robot_or_mdpr, steps_for

__all__ = ["simulate_batch", "BatchResult", "BatchSummary", "step_checks", "CONVERGED_BELOW"]

#: A scenario has converged at the first sample with ‖θ − θd‖∞ below this, rad.
CONVERGED_BELOW = 1e-4
#: Name under which SolverError and trajectories report the batched solver.
SOLVER_NAME = "e47-batch"


@njit(parallel=True, cache=True)
def _step_checks(x, dlo, dhi, lower, upper, theta_next, theta_lo, theta_hi, theta_d, worst, error):
    """Check one step of every row p: fold its violations into worst[p], its error into error[p].

    worst[p] (shape (m, 3)) ← max(worst[p], (joint, velocity, bound)) with joint =
    max(θ− − θ', θ' − θ+) at θ' = θ_{k+1}, velocity = max(θ̇−(θ_k) − x, x − θ̇+(θ_k)),
    bound = max(lower − x, x − upper); error[p] = ‖θ' − θd‖∞.
    """
    m, n = x.shape
    for p in prange(m):
        vj = worst[p, 0]
        vv = worst[p, 1]
        vb = worst[p, 2]
        err = 0.0
        for i in range(n):
            v = x[p, i]
            vv = max(vv, dlo[p, i] - v, v - dhi[p, i])
            vb = max(vb, lower[p, i] - v, v - upper[p, i])
            th = theta_next[p, i]
            vj = max(vj, theta_lo[i] - th, th - theta_hi[i])
            err = max(err, abs(th - theta_d[p, i]))
        worst[p, 0] = vj
        worst[p, 1] = vv
        worst[p, 2] = vb
        error[p] = err


def step_checks(
    robot: Robot,
    theta: np.ndarray,
    x: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    theta_next: np.ndarray,
    theta_d: np.ndarray,
) -> np.ndarray:
    """Check control steps against the scheme's guarantees; one row per step (any m steps).

    Parameters
    ----------
    robot : Robot
        Supplies θ± and the VJVL θ̇±(θ) (Eqs. 15–16 for MDPR).
    theta : ndarray, shape (m, n)
        States θ_k at which each step's QP was posed, rad.
    x : ndarray, shape (m, n)
        Applied velocities x_k, rad/s.
    lower, upper : ndarray, shape (m, n)
        That QP's (ramped) bounds s(t)·η± of Eqs. (10), (14), rad/s.
    theta_next : ndarray, shape (m, n)
        States θ_{k+1} after the step, rad.
    theta_d : ndarray, shape (m, n) or (n,)
        Desired configurations, rad.

    Returns
    -------
    ndarray, shape (m, 4)
        Columns: joint-limit violation of θ_{k+1} (rad), VJVL violation of x_k (rad/s), violation
        of the QP bounds by x_k (rad/s), each ≥ 0 (0 = inside), and ‖θ_{k+1} − θd‖∞ (rad).
    """
    arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in (theta, x, lower, upper)]
    theta, x, lower, upper = arrays
    theta_next = np.ascontiguousarray(theta_next, dtype=np.float64)
    shapes = {a.shape for a in (theta, x, lower, upper, theta_next)}
    if len(shapes) != 1 or theta.ndim != 2 or theta.shape[1] != robot.n:
        raise InputError(
            f"theta, x, lower, upper and theta_next must share one shape (m, {robot.n}), got "
            f"{sorted(shapes)}"
        )
    try:
        theta_d = np.broadcast_to(theta_d, theta.shape)
    except ValueError:
        raise InputError(
            f"theta_d must have shape ({robot.n},) or {theta.shape}, got {np.shape(theta_d)}"
        ) from None
    theta_d = np.ascontiguousarray(theta_d, dtype=np.float64)
    dlo, dhi = robot.velocity_limits(theta)
    worst = np.zeros((theta.shape[0], 3))
    error = np.empty(theta.shape[0])
    _step_checks(
        x, dlo, dhi, lower, upper, theta_next, robot.theta_lo, robot.theta_hi, theta_d, worst, error
    )
    return np.column_stack([worst, error])


@dataclass(frozen=True)
class BatchSummary:
    """Per-scenario results of a batched run, each of shape (m,) unless stated; O(m·n) memory.

    Attributes
    ----------
    final_theta : ndarray, shape (m, n)
        θ(T_p) at each row's own end, rad.
    final_error : ndarray
        ‖θ(T_p) − θd‖∞, rad.
    convergence_time : ndarray
        First sample time t_k with ‖θ(t_k) − θd‖∞ < :data:`CONVERGED_BELOW`, s; NaN if never.
    joint_violation : ndarray
        Worst excursion of θ outside [θ−, θ+] over the run, rad (0 = never outside).
    velocity_violation : ndarray
        Worst excursion of θ̇ outside the VJVL θ̇±(θ) (Eqs. 15–16), rad/s.
    bound_violation : ndarray
        Worst excursion of θ̇ outside the QP's ramped bounds s(t)·η± (Eqs. 10, 14), rad/s.
    initial_speed : ndarray
        ‖θ̇(0)‖∞, rad/s (0 exactly with the ramp, since s(0) = 0).
    iterations : ndarray of int
        Total E47 iterations over the run.
    max_iterations : ndarray of int
        Most E47 iterations at one step.
    failures : ndarray of int
        Steps whose solve missed ``tol`` (only nonzero with ``on_failure="mark"``).
    first_failure : ndarray of int
        First such step k, or −1.
    n_steps : ndarray of int
        Steps N_p of each row.
    """

    final_theta: np.ndarray
    final_error: np.ndarray
    convergence_time: np.ndarray
    joint_violation: np.ndarray
    velocity_violation: np.ndarray
    bound_violation: np.ndarray
    initial_speed: np.ndarray
    iterations: np.ndarray
    max_iterations: np.ndarray
    failures: np.ndarray
    first_failure: np.ndarray
    n_steps: np.ndarray


@dataclass(frozen=True)
class BatchResult:
    """A batched run: inputs, per-scenario summary, and (``keep="trajectory"``) every sample.

    Attributes
    ----------
    theta0, theta_d : ndarray, shape (m, n)
        Initial and desired configurations, rad.
    lam, tau, duration : ndarray, shape (m,)
        Per-scenario λ (1/s), τ (s) and simulated time T_p (s).
    kappa, h, tol : float
        κ (1/s), the sampling gap (s) and the E47 tolerance on ‖E‖₂.
    ramp : bool
        Whether the ramp of Eq. (14) was imposed.
    summary : BatchSummary
        Per-scenario results.
    t : ndarray, shape (N+1,)
        Sample times of the longest row, s.
    wall_time : float
        Wall time of the time loop, s.
    solves : int
        QPs solved (Σ N_p).
    rows_active : ndarray of int, shape (N,)
        Rows still running (and solved) at each step k.
    theta : ndarray, shape (m, N+1, n), or None
        θ(t_k), rad; NaN after a row's end. None with ``keep="summary"``, as are the next four.
    theta_dot, lower, upper : ndarray, shape (m, N, n), or None
        Applied velocities and the QP bounds of each step, rad/s; NaN after a row's end.
    iterations : ndarray of int, shape (m, N), or None
        E47 iterations per row and step; −1 after a row's end.
    step_time : ndarray, shape (N,), or None
        Wall time of the batched E47 call at each step, s.
    """

    theta0: np.ndarray
    theta_d: np.ndarray
    lam: np.ndarray
    tau: np.ndarray
    duration: np.ndarray
    kappa: float
    h: float
    tol: float
    ramp: bool
    summary: BatchSummary
    t: np.ndarray
    wall_time: float
    solves: int
    rows_active: np.ndarray
    theta: np.ndarray | None = None
    theta_dot: np.ndarray | None = None
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    iterations: np.ndarray | None = None
    step_time: np.ndarray | None = None

    @property
    def m(self) -> int:
        """Number of scenarios."""
        return self.theta0.shape[0]

    def trajectory(self, p: int) -> Trajectory:
        """Row p as the :class:`Trajectory` that ``simulate`` returns for it.

        Its ``solve_time`` is each step's batched E47 wall time divided by the rows solved at
        that step (an amortised share). Needs ``keep="trajectory"``.
        """
        if self.theta is None:
            raise InputError('trajectory() needs a run with keep="trajectory"')
        if not 0 <= p < self.m:
            raise InputError(f"row {p} is outside the batch of {self.m} scenarios")
        n_k = int(self.summary.n_steps[p])
        params = {
            "lam": float(self.lam[p]),
            "tau": float(self.tau[p]),
            "kappa": self.kappa,
            "h": self.h,
            "ramp": self.ramp,
            "solver": SOLVER_NAME,
            "duration": float(self.duration[p]),
            "tol": self.tol,
        }
        return Trajectory(
            self.t[: n_k + 1].copy(),
            self.theta[p, : n_k + 1].copy(),
            self.theta_dot[p, :n_k].copy(),
            self.lower[p, :n_k].copy(),
            self.upper[p, :n_k].copy(),
            self.iterations[p, :n_k].copy(),
            self.step_time[:n_k] / self.rows_active[:n_k],
            self.theta_d[p].copy(),
            params,
        )


def _batch_states(name: str, value: object, n: int, robot: Robot) -> np.ndarray:
    """``value`` as a finite float64 (m, n) array inside the joint limits; errors name the row."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an (m, {n}) array of numbers, got {value!r}") from None
    if arr.ndim != 2 or arr.shape[1] != n or arr.shape[0] < 1:
        raise InputError(f"{name} must have shape (m, {n}) with m >= 1, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        p, i = (int(v) for v in np.argwhere(bad)[0])
        raise InputError(
            f"{name}: row {p} is invalid: {name}[{p}, {i}] = {arr[p, i]} is not finite"
        )
    out = (arr < robot.theta_lo) | (arr > robot.theta_hi)
    if out.any():
        p, i = (int(v) for v in np.argwhere(out)[0])
        raise InputError(
            f"{name}: row {p} is invalid: {name}[{p}, {i}] = {arr[p, i]!r} rad is outside its "
            f"limits [{robot.theta_lo[i]:.6g}, {robot.theta_hi[i]:.6g}] rad"
        )
    return arr


def _per_row(name: str, value: object, m: int) -> np.ndarray:
    """``value`` (a number or shape (m,)) as a float64 (m,) array of finite numbers > 0."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(
            f"{name} must be a number or an array of {m} numbers, got {value!r}"
        ) from None
    if arr.ndim == 0:
        return np.full(m, positive(name, arr.item()))
    if arr.shape != (m,):
        raise InputError(
            f"{name} must be a number or have shape ({m},), one per row, got shape {arr.shape}"
        )
    bad = ~(np.isfinite(arr) & (arr > 0))
    if bad.any():
        p = int(np.flatnonzero(bad)[0])
        raise InputError(
            f"{name}: row {p} is invalid: {name}[{p}] = {arr[p]} must be finite and > 0"
        )
    return arr


def simulate_batch(
    theta0,
    theta_d,
    *,
    lam=1.0,
    tau=10.0,
    kappa: float = 4.0,
    h: float = 0.01,
    ramp: bool = True,
    robot: Robot | None = None,
    duration: float | None = None,
    tol: float = 1e-9,
    max_iter: int = DEFAULT_MAX_ITER,
    keep: str = "trajectory",
    on_failure: str = "raise",
) -> BatchResult:
    """Run m adjustments at once; row p equals ``simulate(theta0[p], theta_d[p], ...)``.

    Row p is the scheme of Eqs. (13)–(14) (or (11)–(12) without the ramp) with W = I,
    z = λ_p(θ − θd,p) and bounds s(t)·η± of Eq. (10), solved every h seconds by E47 (Eqs. 18–21)
    warm-started from its previous step, and integrated θ_{k+1} = θ_k + h x_k. To reproduce a row
    with ``simulate``, pass ``solver=E47Solver(tol=tol, max_iter=max_iter)``.

    Parameters
    ----------
    theta0, theta_d : array_like, shape (m, n)
        Initial and desired configurations, rad; every row inside the joint limits.
    lam, tau : float or array_like, shape (m,)
        Convergence rate λ > 0 (1/s) and ramp duration τ > 0 (s), shared or one per row.
    kappa : float
        κ > 0 of Eq. (10), 1/s, with κh ≤ 1.
    h : float
        Sampling gap, s.
    ramp : bool
        Impose the zero-initial-velocity ramp (Eqs. 13–14).
    robot : Robot, optional
        Defaults to :class:`MDPR`.
    duration : float, optional
        Simulated time T for every row, s; None runs each row for its own τ (see the module
        docstring). Must be a whole multiple of h.
    tol : float
        E47 stopping tolerance on ‖E(x)‖₂, per row (default 1e-9).
    max_iter : int
        E47 iteration cap per row and step.
    keep : {"trajectory", "summary"}
        Keep every sample (memory O(m·N·n)) or only the per-row :class:`BatchSummary`
        (memory O(m·n)).
    on_failure : {"raise", "mark"}
        What a row whose solve misses ``tol`` does: raise :class:`SolverError` naming the rows and
        the step, or count it in the summary and go on.

    Returns
    -------
    BatchResult

    Raises
    ------
    InputError
        A bad argument; for a bad row of theta0, theta_d, lam or tau the message names the row.
    SolverError
        With ``on_failure="raise"``, a row's E47 solve did not converge; ``details["rows"]`` lists
        the rows and ``step`` the step; ``qp`` is the first such row's QP.
    """
    robot = robot_or_mdpr(robot)
    n = robot.n
    theta0 = _batch_states("theta0", theta0, n, robot)
    theta_d = _batch_states("theta_d", theta_d, n, robot)
    if theta_d.shape != theta0.shape:
        raise InputError(
            f"theta0 and theta_d must have one shape (m, {n}), got {theta0.shape} and "
            f"{theta_d.shape}"
        )
    m = theta0.shape[0]
    lam = _per_row("lam", lam, m)
    tau = _per_row("tau", tau, m)
    h = positive("h", h)
    kappa = positive("kappa", kappa)
    kappa_h(kappa, h)
    tol = positive("tol", tol)
    max_iter = count("max_iter", max_iter)
    if keep not in ("trajectory", "summary"):
        raise InputError(f'keep must be "trajectory" or "summary", got {keep!r}')
    if on_failure not in ("raise", "mark"):
        raise InputError(f'on_failure must be "raise" or "mark", got {on_failure!r}')
    if duration is None:
        durations = tau.copy()
    else:
        durations = np.full(m, positive("duration", duration))
    n_steps = np.empty(m, dtype=np.int64)
    for p, d in enumerate(durations):
        try:
            n_steps[p] = steps_for(float(d), h)
        except InputError as exc:
            raise InputError(f"row {p}: {exc} (duration defaults to the row's tau)") from None
    # Eq. (10) exactly as simulate's scheme computes it; only its kappa and robot matter here.
    bounds = Scheme(robot, theta_d[0], kappa=kappa)

    # Rows sorted by decreasing step count: at step k the rows still running are a prefix.
    order = np.argsort(-n_steps, kind="stable")
    n_max = int(n_steps[order[0]])
    active = np.searchsorted(-n_steps[order], -np.arange(n_max), side="left")
    th = theta0[order].copy()
    th_d = theta_d[order].copy()
    lam_s = lam[order][:, None].copy()
    tau_unique, tau_index = np.unique(tau[order], return_inverse=True)

    x = np.zeros((m, n))
    z = np.empty((m, n))
    step = np.empty((m, n))
    theta_next = np.empty((m, n))
    lo_buf = np.empty((m, n))
    hi_buf = np.empty((m, n))
    error = np.empty(m)
    its = np.empty(m, dtype=np.int64)
    conv = np.empty(m, dtype=np.bool_)
    s_unique = np.empty(tau_unique.size)
    worst = np.zeros((m, 3))  # joint, velocity, bound violations
    final_error = np.empty(m)
    final_theta = np.empty((m, n))
    err0 = np.abs(th - th_d).max(axis=1)
    conv_time = np.where(err0 < CONVERGED_BELOW, 0.0, np.nan)
    total_its = np.zeros(m, dtype=np.int64)
    max_its = np.zeros(m, dtype=np.int64)
    failures = np.zeros(m, dtype=np.int64)
    first_failure = np.full(m, -1, dtype=np.int64)
    initial_speed = np.zeros(m)
    trajectory = keep == "trajectory"
    if trajectory:
        traj_theta = np.full((m, n_max + 1, n), np.nan)
        traj_dot = np.full((m, n_max, n), np.nan)
        traj_lo = np.full((m, n_max, n), np.nan)
        traj_hi = np.full((m, n_max, n), np.nan)
        traj_its = np.full((m, n_max), -1, dtype=np.int64)
        step_time = np.empty(n_max)
        traj_theta[order, 0] = th

    start = time.perf_counter()
    for k in range(n_max):
        a = int(active[k])
        t = k * h
        tha = th[:a]
        dlo, dhi = bounds.velocity_limits(tha)  # the VJVL, Eqs. (15)-(16)
        lo = lo_buf[:a]
        hi = hi_buf[:a]
        bounds.ramped_bounds(tha, 1.0, dlo, dhi, lo, hi)  # η± of Eq. (10), simulate's own pass
        for u, tu in enumerate(tau_unique):
            s_unique[u] = ramp_factor(t, tu, ramp)  # s(t) of Eq. (14)
        s = s_unique[tau_index[:a], None]
        lo *= s
        hi *= s
        za = z[:a]
        np.subtract(tha, th_d[:a], out=za)
        np.multiply(lam_s[:a], za, out=za)  # z = λ(θ − θd)
        xa = x[:a]
        t0 = time.perf_counter()
        e47_batch_identity_kernel(za, lo, hi, xa, tol, int(max_iter), its[:a], conv[:a])
        t_solve = time.perf_counter() - t0
        if not conv[:a].all():
            bad = np.flatnonzero(~conv[:a])
            if on_failure == "raise":
                rows = sorted(int(order[b]) for b in bad)
                b = int(bad[0])
                raise SolverError(
                    f"E47 did not reach tol = {tol:g} within {max_iter} iterations at "
                    f"t = {t:.4g} s for row(s) {rows}",
                    solver=SOLVER_NAME,
                    step=k,
                    qp=BoundQP(np.eye(n), za[b].copy(), lo[b].copy(), hi[b].copy()),
                    status="max_iter",
                    rows=rows,
                )
            failures[bad] += 1
            first_failure[bad] = np.where(first_failure[bad] < 0, k, first_failure[bad])
        np.multiply(xa, h, out=step[:a])
        nxt = theta_next[:a]
        np.add(tha, step[:a], out=nxt)  # θ_{k+1} = θ_k + h x_k
        err = error[:a]
        _step_checks(
            xa, dlo, dhi, lo, hi, nxt, robot.theta_lo, robot.theta_hi, th_d[:a], worst[:a], err
        )
        newly = np.isnan(conv_time[:a]) & (err < CONVERGED_BELOW)
        if newly.any():
            conv_time[:a][newly] = (k + 1) * h
        total_its[:a] += its[:a]
        np.maximum(max_its[:a], its[:a], out=max_its[:a])
        if k == 0:
            initial_speed[:] = np.abs(xa).max(axis=1)
        if trajectory:
            running = order[:a]
            traj_dot[running, k] = xa
            traj_lo[running, k] = lo
            traj_hi[running, k] = hi
            traj_its[running, k] = its[:a]
            traj_theta[running, k + 1] = theta_next[:a]
            step_time[k] = t_solve
        th, theta_next = theta_next, th
        # Rows ending at this step keep their final state and error.
        end = int(active[k + 1]) if k + 1 < n_max else 0
        final_error[end:a] = err[end:a]
        final_theta[end:a] = nxt[end:a]
    wall = time.perf_counter() - start

    inv = np.empty(m, dtype=np.int64)
    inv[order] = np.arange(m)
    summary = BatchSummary(
        final_theta=final_theta[inv],
        final_error=final_error[inv],
        convergence_time=conv_time[inv],
        joint_violation=worst[inv, 0],
        velocity_violation=worst[inv, 1],
        bound_violation=worst[inv, 2],
        initial_speed=initial_speed[inv],
        iterations=total_its[inv],
        max_iterations=max_its[inv],
        failures=failures[inv],
        first_failure=first_failure[inv],
        n_steps=n_steps,
    )
    result = dict(
        theta0=theta0,
        theta_d=theta_d,
        lam=lam,
        tau=tau,
        duration=durations,
        kappa=kappa,
        h=h,
        tol=tol,
        ramp=bool(ramp),
        summary=summary,
        t=np.arange(n_max + 1) * h,
        wall_time=wall,
        solves=int(n_steps.sum()),
        rows_active=active,
    )
    if trajectory:
        result.update(
            theta=traj_theta,
            theta_dot=traj_dot,
            lower=traj_lo,
            upper=traj_hi,
            iterations=traj_its,
            step_time=step_time,
        )
    return BatchResult(**result)
