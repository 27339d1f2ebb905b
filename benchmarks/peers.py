"""Batched peers of the batch engine: other ways to solve the same (m, n) box QPs at once.

:func:`compare_peers` runs a sample of random adjustments batched with E47
(:func:`statadj.simulate_batch`) and times it; :func:`record` poses the sample's QP sequence once
(W = I, stepped by the exact optimum x* = P_Ω(−z) of Eq. 17), then each peer of :data:`PEERS`
solves it step by step, all rows of a step at once where it can, and only its solves are timed.
A peer whose package is missing is skipped, with the reason. ``python -m benchmarks peers``
(:mod:`benchmarks.peers_report`) writes the comparison.
"""

from __future__ import annotations

import importlib.util
import os
import time
import warnings
from dataclasses import dataclass

import numpy as np

from statadj import BoundQP, Robot, Scheme, make_solver, simulate_batch
from statadj.model.paper import KAPPA, H
from statadj.validation import steps_for
from statadj.verify.sampling import Scenarios

__all__ = ["Peer", "Sequence", "Peers", "record", "run_peers", "compare_peers", "PEERS"]

#: Peer names, in the order they are run and reported. Rows whose τ has ended are handed their
#: last QP again by the fixed-size batches (clip, proxsuite, jaxopt), and those solves count.
PEERS = ("numpy clip", "proxsuite BatchQP", "daqp.native loop", "jaxopt BoxOSQP")


@dataclass(frozen=True)
class Sequence:
    """The recorded QPs of m scenarios over K steps (W = I), padded after each row's end.

    Attributes
    ----------
    z, lower, upper : ndarray, shape (K, m, n)
        Each step's linear term and bounds, rad/s.
    active : ndarray of bool, shape (K, m)
        Whether row p still runs at step k (k < its τ/h); padded steps repeat its last QP.
    x : ndarray, shape (K, m, n)
        The exact optima, rad/s.
    """

    z: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    active: np.ndarray
    x: np.ndarray


@dataclass(frozen=True)
class Peer:
    """One peer's pass over a :class:`Sequence`.

    Attributes
    ----------
    name : str
        A name of :data:`PEERS`.
    solves : int
        QPs it solved (padded ones included for the fixed-size batches).
    wall_time : float
        Wall time of its solves, s (the recording and the Euler steps excluded).
    max_deviation : float
        Largest |x − x*| over the active solves, rad/s.
    failures : int
        Active solves it reported as not solved.
    note : str
        Anything it did differently ("" when nothing).
    """

    name: str
    solves: int
    wall_time: float
    max_deviation: float
    failures: int
    note: str = ""

    @property
    def solves_per_second(self) -> float:
        """QPs per second of its solves."""
        return self.solves / self.wall_time


def record(
    theta0: np.ndarray,
    theta_d: np.ndarray,
    lam: np.ndarray,
    tau: np.ndarray,
    duration: np.ndarray,
    *,
    robot: Robot,
    kappa: float,
    h: float,
    ramp: bool,
) -> Sequence:
    """Run the m rows with the exact optimum and record every step's QP.

    θ(0), θd have shape (m, n) and λ, τ, the durations (s) shape (m,). Every step's QPs come
    from :meth:`statadj.Scheme.step`.
    """
    m, n = theta0.shape
    steps = np.array([steps_for(float(d), h) for d in duration])
    K = int(steps.max())
    z, lower, upper, x = (np.empty((K, m, n)) for _ in range(4))
    active = np.arange(K)[:, None] < steps[None, :]
    scheme = Scheme(robot, theta_d, lam=lam, kappa=kappa, tau=tau, ramp=ramp)
    theta = np.array(theta0, dtype=np.float64)
    for k in range(K):
        lo, hi, zk = scheme.step(k * h, theta)
        xk = np.clip(-zk, lo, hi)  # the exact optimum for W = I, Eq. (17)
        run = active[k]
        if k:  # a row past its τ keeps its last QP (padding for the fixed-size batches)
            for a, new in ((z, zk), (lower, lo), (upper, hi), (x, xk)):
                a[k] = np.where(run[:, None], new, a[k - 1])
        else:
            z[0], lower[0], upper[0], x[0] = zk, lo, hi, xk
        theta = np.where(run[:, None], theta + h * xk, theta)
    return Sequence(z, lower, upper, active, x)


def _clip(seq: Sequence) -> Peer:
    """``np.clip(−z, lower, upper)`` over the (m, n) arrays: the exact projection and the
    physical floor for W = I (one vectorized pass, no iteration)."""
    out = np.empty_like(seq.x)
    start = time.perf_counter()
    for k in range(seq.z.shape[0]):
        np.clip(-seq.z[k], seq.lower[k], seq.upper[k], out=out[k])
    wall = time.perf_counter() - start
    dev = float(np.abs(out - seq.x)[seq.active].max())
    return Peer("numpy clip", seq.z.shape[0] * seq.z.shape[1], wall, dev, 0)


def _proxsuite(seq: Sequence) -> Peer:
    """One dense ProxQP per row (box as C = I rows) in a ``BatchQP``, each updated with its row's
    data, then ``proxqp.dense.solve_in_parallel`` on every core (the updates are a Python loop
    and are timed with it: a user has to make them). Padded rows are solved and counted."""
    from proxsuite import proxqp

    K, m, n = seq.z.shape
    batch = proxqp.dense.BatchQP()
    eye, empty_rows, empty = np.eye(n), np.zeros((0, n)), np.zeros(0)
    for _ in range(m):  # every model first: growing the batch moves the earlier ones
        batch.init_qp_in_place(n, 0, n)
    qps = [batch.get(p) for p in range(m)]
    for p, qp in enumerate(qps):
        qp.settings.eps_abs = 1e-9
        qp.settings.eps_rel = 0.0
        # Keywords and empty blocks, never None in a position (see proxqp_.py's pitfalls).
        qp.init(
            H=eye,
            g=seq.z[0, p],
            A=empty_rows,
            b=empty,
            C=eye,
            l=seq.lower[0, p],
            u=seq.upper[0, p],
        )
    threads = os.cpu_count() or 1
    out = np.empty_like(seq.x)
    failures = 0
    solved = proxqp.QPSolverOutput.PROXQP_SOLVED
    start = time.perf_counter()
    for k in range(K):
        if k:
            for p, qp in enumerate(qps):
                qp.update(g=seq.z[k, p], l=seq.lower[k, p], u=seq.upper[k, p])
        proxqp.dense.solve_in_parallel(batch, num_threads=threads)
        for p, qp in enumerate(qps):
            out[k, p] = qp.results.x
            failures += bool(seq.active[k, p]) and qp.results.info.status != solved
    wall = time.perf_counter() - start
    dev = float(np.abs(out - seq.x)[seq.active].max())
    return Peer(
        "proxsuite BatchQP",
        K * m,
        wall,
        dev,
        failures,
        f"eps_abs 1e-9, {threads} threads; per-row updates in Python, timed",
    )


def _daqp_loop(seq: Sequence) -> Peer:
    """A Python loop over the active rows, one persistent, hot-started ``daqp.native`` solver
    (``DAQPNative``, from :func:`statadj.make_solver`) per row."""
    K, m, n = seq.z.shape
    W = np.eye(n)
    solvers = [make_solver("daqp.native", preset="high") for _ in range(m)]
    out = np.array(seq.x)  # padded steps keep the exact answer: they are not solved here
    failures = solves = 0
    start = time.perf_counter()
    for k in range(K):
        for p in np.flatnonzero(seq.active[k]):
            r = solvers[p].solve(BoundQP(W, seq.z[k, p], seq.lower[k, p], seq.upper[k, p]))
            out[k, p] = r.x
            failures += not r.success
            solves += 1
    wall = time.perf_counter() - start
    dev = float(np.abs(out - seq.x)[seq.active].max())
    return Peer("daqp.native loop", solves, wall, dev, failures, "preset high, hot-started")


def _jaxopt(seq: Sequence) -> Peer:
    """jaxopt's OSQP under ``jax.jit`` and ``jax.vmap`` over the rows, on the CPU (only with the
    optional ``jax`` extra). Padded rows are solved and counted."""
    import jax
    import jax.numpy as jnp

    with warnings.catch_warnings():  # jaxopt warns on import that it is no longer maintained
        warnings.simplefilter("ignore", DeprecationWarning)
        from jaxopt import BoxOSQP

    jax.config.update("jax_enable_x64", True)  # float64, as every other solver here
    K, m, n = seq.z.shape
    eye = jnp.eye(n)
    solver = BoxOSQP(tol=1e-9, maxiter=4000)

    def one(z, lo, hi):
        sol = solver.run(params_obj=(eye, z), params_eq=eye, params_ineq=(lo, hi))
        return sol.params.primal[0], sol.state.status

    batched = jax.jit(jax.vmap(one))
    batched(seq.z[0], seq.lower[0], seq.upper[0])[0].block_until_ready()  # compiled first
    out = np.empty_like(seq.x)
    failures = 0
    start = time.perf_counter()
    for k in range(K):
        x, status = batched(seq.z[k], seq.lower[k], seq.upper[k])
        out[k] = np.asarray(x.block_until_ready())
        failures += int((np.asarray(status)[seq.active[k]] != BoxOSQP.SOLVED).sum())
    wall = time.perf_counter() - start
    dev = float(np.abs(out - seq.x)[seq.active].max())
    return Peer(
        "jaxopt BoxOSQP", K * m, wall, dev, failures, "tol 1e-9, jit + vmap on the CPU, cold"
    )


#: Peer name → (module it needs, how to install it, its runner).
_RUNNERS = {
    "numpy clip": ("numpy", "", _clip),
    "proxsuite BatchQP": ("proxsuite", "pip install 'statadj[backends]'", _proxsuite),
    "daqp.native loop": ("daqp", "pip install 'statadj[backends]'", _daqp_loop),
    "jaxopt BoxOSQP": ("jaxopt", "pip install 'statadj[jax]'", _jaxopt),
}


@dataclass(frozen=True)
class Peers:
    """The batched E47 run and its peers on one sample of scenarios.

    Attributes
    ----------
    scenarios : int
        Rows in the sample m.
    e47_solves : int
        QPs the batched E47 run of the sample solved.
    e47_wall_time : float
        Its wall time (:func:`statadj.simulate_batch`: bounds, E47,
        Euler step and checks), s.
    peers : list of Peer
        Each installed peer's pass over the sample's recorded QPs.
    skipped : dict of str to str
        Peer name → why it did not run.
    """

    scenarios: int
    e47_solves: int
    e47_wall_time: float
    peers: list[Peer]
    skipped: dict[str, str]

    @property
    def e47_solves_per_second(self) -> float:
        """QPs per second of the batched E47 run of the sample."""
        return self.e47_solves / self.e47_wall_time


def run_peers(seq: Sequence) -> tuple[list[Peer], dict[str, str]]:
    """Every installed peer's :class:`Peer` on ``seq``, and why each other one
    was skipped."""
    peers, skipped = [], {}
    for name in PEERS:
        module, install, runner = _RUNNERS[name]
        if importlib.util.find_spec(module) is None:
            skipped[name] = f"{module} is not installed ({install})"
            continue
        peers.append(runner(seq))
    return peers, skipped


def compare_peers(
    sample: Scenarios,
    robot: Robot,
    *,
    preset: str | None = None,
    kappa: float = KAPPA,
    h: float = H,
    ramp: bool = True,
) -> Peers:
    """Run ``sample`` (m random adjustments, each for its τ) batched with E47 at ``preset``,
    timed after a one-step warm-up that loads the compiled kernels, then each peer on the QPs
    the same rows pose (:func:`record`)."""
    args = (sample.theta0, sample.theta_d)
    task = dict(kappa=kappa, h=h, ramp=ramp, robot=robot)
    simulate_batch(args[0][:1], args[1][:1], duration=h, preset=preset, **task)
    start = time.perf_counter()
    batch = simulate_batch(
        *args,
        lam=sample.lam,
        tau=sample.tau,
        preset=preset,
        keep="summary",
        on_failure="mark",
        **task,
    )
    wall = time.perf_counter() - start
    seq = record(*args, sample.lam, sample.tau, batch.duration, **task)
    peers, skipped = run_peers(seq)
    return Peers(batch.m, batch.solves, wall, peers, skipped)
