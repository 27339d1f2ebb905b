"""The engine against a bare compiled loop: ``python -m benchmarks.engine_speed``, engine.md.

The bare loop does the arithmetic of an adjustment and nothing else (the MDPR's VJVL, Eq. 10, the
ramp, E47 to tol, the Euler step): no checks, no validation, no record. E47's kernel (the one the
engine runs for W = I, :func:`statadj.solvers.e47.engine_kernel`) is replayed on Situation 2's
recorded QPs against a bare loop doing the printed iteration. Every ratio is taken in one run on
one machine; medians of repeats; every run at tol :data:`TOL`.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

import statadj
from statadj.atomic import atomic_write_text
from statadj.compiled import compiled
from statadj.io.render import md_table
from statadj.model.paper import KAPPA, LAM, TAU, THETA0, THETA_D, H
from statadj.signals import ending_signals, tie_to_parent
from statadj.solvers.e47 import engine_kernel

#: The bars of issue 19: simulate within 3× the bare loop, the batch at 0.6× its throughput,
#: and at most 2× slower with one core kept busy by another process; E47's kernel at most
#: 0.30 µs per QP and within 1.5× of the bare iteration.
SINGLE_BAR, BATCH_BAR, LOADED_BAR = 3.0, 0.6, 2.0
KERNEL_BAR_US, KERNEL_RATIO_BAR = 0.30, 1.5
#: Steps of every run measured: τ = 10 s at h = 10 ms, each row's own duration.
STEPS = round(TAU / H)
#: E47's tolerance in every run measured.
TOL = 1e-9


@njit(inline="always")
def _bare_e47(z, lo, hi, x, r, e, tol):
    """Eqs. (18)–(21) for W = I as printed, from x ∈ Ω, until ‖E‖₂ ≤ tol; returns the updates.

    Inlined into both bare loops, so each is the hand-written iteration and nothing else.
    """
    n = x.shape[0]
    total = 0
    while True:
        ee = 0.0
        for i in range(n):
            r[i] = z[i] + x[i]
            e[i] = x[i] - min(max(x[i] - r[i], lo[i]), hi[i])
            ee += e[i] * e[i]
        if ee <= tol * tol:
            return total
        dd = 0.0
        for i in range(n):
            dd += 4.0 * e[i] * e[i]
            r[i] += e[i]
        rho = ee / dd
        for i in range(n):
            x[i] = min(max(x[i] - rho * r[i], lo[i]), hi[i])
        total += 1


@compiled
def bare_row(
    theta, theta_d, lam, tau, kappa, h, n_steps, theta_lo, theta_hi, a2b2, ab, vs, d1, tol
):
    """One MDPR adjustment of n_steps, θ (6,) updated in place; returns the E47 iterations.

    Written out by hand for the MDPR and W = I: its VJVL in closed form (Eqs. 15–16), Eq. (10)
    with the ramp (14), z = λ(θ − θd), E47 (Eqs. 18–21) to tol and the Euler step; nothing else.
    """
    n = theta.shape[0]
    x = np.zeros(n)
    lo, hi, z, r, e = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    total = 0
    for k in range(n_steps):
        t = k * h
        s = 1.0 if t >= tau else math.sin(math.pi * t / (2.0 * tau))
        for i in range(n):
            if i == 0:
                v = d1
            else:
                v = vs * np.sqrt(a2b2[i - 1] + 2.0 * ab[i - 1] * np.sin(theta[i]))
                v /= ab[i - 1] * np.cos(theta[i])
            lo[i] = s * max(-v, kappa * (theta_lo[i] - theta[i]))
            hi[i] = s * min(v, kappa * (theta_hi[i] - theta[i]))
            z[i] = lam * (theta[i] - theta_d[i])
            x[i] = min(max(x[i], lo[i]), hi[i])
        total += _bare_e47(z, lo, hi, x, r, e, tol)
        for i in range(n):
            theta[i] += h * x[i]
    return total


@compiled(parallel=True)
def bare_batch(
    theta, theta_d, lam, tau, kappa, h, n_steps, theta_lo, theta_hi, a2b2, ab, vs, d1, tol
):
    """:func:`bare_row` on every row of θ (m, 6), in one parallel region."""
    for p in prange(theta.shape[0]):
        bare_row(
            theta[p], theta_d[p], lam, tau, kappa, h, n_steps, theta_lo, theta_hi, a2b2, ab, vs,
            d1, tol,
        )  # fmt: skip


@compiled
def bare_replay(z, lower, upper, tol):
    """Eqs. (18)–(21) for W = I, hand-written, on QPs k = 0, 1, … (rows of z, lower, upper),
    each warm-started from the previous answer; returns the iterations."""
    n = z.shape[1]
    x, r, e = np.zeros(n), np.empty(n), np.empty(n)
    total = 0
    for k in range(z.shape[0]):
        lo, hi, zk = lower[k], upper[k], z[k]
        for i in range(n):
            x[i] = min(max(x[i], lo[i]), hi[i])
        total += _bare_e47(zk, lo, hi, x, r, e, tol)
    return total


@njit
def kernel_replay(kernel, W, z, lower, upper, tol, scratch):
    """``kernel`` (an E47 kernel, :func:`statadj.solvers.e47.engine_kernel`) on the same QPs."""
    x = np.zeros(z.shape[1])
    total = 0
    for k in range(z.shape[0]):
        its, _ = kernel(W, z[k], lower[k], upper[k], x, tol, 100_000, scratch)
        total += its
    return total


def situation2_qps() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(z, lower, upper), (N, 6) each: the QPs of Situation 2 at tol :data:`TOL`, as the run
    recorded them (``record_qps=True``)."""
    traj = statadj.simulate(THETA0, THETA_D, solver=statadj.E47Solver(tol=TOL), record_qps=True)
    qps = traj.qps
    return np.ascontiguousarray(qps.z), qps.lower.copy(), qps.upper.copy()


def _mdpr_args() -> tuple:
    r = statadj.MDPR()
    a2b2, ab = r.a**2 + r.b**2, r.a * r.b
    return r.theta_lo, r.theta_hi, a2b2, ab, r.V_MAX * r.S, r.DTHETA1_MAX


def _median(fn, repeats: int) -> float:
    fn()  # warm: load the compiled code
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def measure_kernel(repeats: int) -> dict[str, float]:
    """E47's kernel and the bare iteration on Situation 2's QPs: seconds per QP, iterations."""
    z, lower, upper = situation2_qps()
    kernel, scratch = engine_kernel(np.eye(z.shape[1]))
    W = np.eye(z.shape[1])
    n_qps = z.shape[0]
    # Each timing replays the sequence several times: one replay (~0.3 ms) is near the clock's
    # resolution on a busy machine.
    times = {}
    for name, fn in (
        ("kernel", lambda: kernel_replay(kernel, W, z, lower, upper, TOL, scratch)),
        ("bare_kernel", lambda: bare_replay(z, lower, upper, TOL)),
    ):
        times[name + "_its"] = float(fn())
        times[name] = _median(lambda fn=fn: [fn() for _ in range(10)], 20 * repeats) / (10 * n_qps)
    return times


def measure(m: int, repeats: int) -> dict[str, float]:
    """The engine's times and the bare loop's, in this process."""
    mdpr = _mdpr_args()
    tol1 = tol_batch = TOL
    solver = statadj.E47Solver(tol=TOL)
    single = {
        "simulate": _median(lambda: statadj.simulate(THETA0, THETA_D, solver=solver), 4 * repeats),
        "bare_single": _median(
            lambda: bare_row(THETA0.copy(), THETA_D, LAM, TAU, KAPPA, H, STEPS, *mdpr, tol1),
            4 * repeats,
        ),
    }
    single.update(measure_kernel(repeats))
    rng = np.random.default_rng(0)
    robot = statadj.MDPR()
    theta0 = robot.random_states(rng, m)
    theta_d = robot.random_states(rng, m)

    def batch() -> None:
        statadj.simulate_batch(
            theta0,
            theta_d,
            options=statadj.SolveOptions(tol=tol_batch),
            keep="summary",
            on_failure="mark",
        )

    def bare() -> None:
        bare_batch(theta0.copy(), theta_d, LAM, TAU, KAPPA, H, STEPS, *mdpr, tol_batch)

    single["batch"] = _median(batch, repeats)
    single["bare_batch"] = _median(bare, repeats)
    # The hog dies with this process however it ends (SIGKILL too), not only in the finally.
    tie = functools.partial(tie_to_parent, os.getpid())
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"], preexec_fn=tie)
    try:
        time.sleep(0.5)
        single["batch_loaded"] = _median(batch, repeats)
        single["bare_batch_loaded"] = _median(bare, repeats)
    finally:
        hog.kill()
        hog.wait()
    return single


def report(t: dict[str, float], m: int) -> str:
    """engine.md: the times, the ratios and the bars."""
    lines = [
        "# The engine against a bare compiled loop",
        "",
        "Generated by `python -m benchmarks.engine_speed`. Machine: "
        f"{platform.processor() or platform.machine()}, {numba.config.NUMBA_NUM_THREADS} numba "
        f"threads ({numba.threading_layer()} layer), Python {platform.python_version()}, numba "
        f"{numba.__version__}, numpy {np.__version__}. Medians of repeats, in one process; "
        f"E47 at tol {TOL:g} throughout.",
        "",
        "The bare loop does the arithmetic alone (VJVL, Eq. 10, the ramp, E47, the Euler step); "
        "the engine adds the ε-KKT check of every answer, the guarantees, the record and the "
        "Python around it.",
        "",
    ]
    lines += md_table(["run", "engine", "bare loop", "engine / bare"], _times(t, m), "lrrr")
    lines += [
        "",
        f"Iterations over Situation 2's {STEPS:,} QPs: kernel {t['kernel_its']:.0f}, bare loop "
        f"{t['bare_kernel_its']:.0f}.",
        "",
    ]
    lines += md_table(
        ["bar", "measured", "met"],
        [[label, value, "met" if ok else "**missed**"] for label, value, ok in _bars(t, m)],
    )
    return "\n".join(lines) + "\n"


def _times(t: dict[str, float], m: int) -> list[list[str]]:
    """The rows of the times table: each run, the engine's time, the bare loop's, the ratio."""
    rows = [
        (f"`simulate`, Situation 2 ({STEPS:,} steps)", t["simulate"], t["bare_single"]),
        (f"`simulate_batch`, {m:,} × {STEPS:,} steps", t["batch"], t["bare_batch"]),
        (
            "the same, one core kept busy by another process",
            t["batch_loaded"],
            t["bare_batch_loaded"],
        ),
    ]
    cells = [
        [label, f"{engine * 1e3:.3g} ms", f"{bare * 1e3:.3g} ms", f"{engine / bare:.2f}"]
        for label, engine, bare in rows
    ]
    kernel_us, bare_us = 1e6 * t["kernel"], 1e6 * t["bare_kernel"]
    label = "E47's kernel (`engine_kernel`, W = I), per QP of Situation 2, warm-started"
    return cells + [
        [label, f"{kernel_us:.3g} µs", f"{bare_us:.3g} µs", f"{kernel_us / bare_us:.2f}"]
    ]


def _bars(t: dict[str, float], m: int) -> list[tuple[str, str, bool]]:
    """Each bar of issue 19: (the bar, the measured value, whether it is met)."""
    solves = m * STEPS
    kernel_us, bare_us = 1e6 * t["kernel"], 1e6 * t["bare_kernel"]
    single, batch = t["simulate"] / t["bare_single"], t["bare_batch"] / t["batch"]
    loaded = t["batch_loaded"] / t["batch"]
    return [
        (
            f"E47's kernel ≤ {KERNEL_BAR_US:g} µs per QP",
            f"{kernel_us:.3g} µs",
            kernel_us <= KERNEL_BAR_US,
        ),
        (
            f"E47's kernel ≤ {KERNEL_RATIO_BAR:g} × the bare iteration",
            f"{kernel_us / bare_us:.2f} ×",
            kernel_us / bare_us <= KERNEL_RATIO_BAR,
        ),
        (f"`simulate` ≤ {SINGLE_BAR:g} × the bare loop", f"{single:.2f} ×", single <= SINGLE_BAR),
        (
            f"`simulate_batch` ≥ {BATCH_BAR:g} × the bare loop's throughput",
            f"{batch:.2f} × ({solves / t['batch']:.3g} against {solves / t['bare_batch']:.3g} "
            "solves/s)",
            batch >= BATCH_BAR,
        ),
        (
            f"`simulate_batch` with a core busy ≤ {LOADED_BAR:g} × its idle time",
            f"{loaded:.2f} × (the bare loop: {t['bare_batch_loaded'] / t['bare_batch']:.2f} ×)",
            loaded <= LOADED_BAR,
        ),
    ]


#: Most ``--rows`` (a batch of 10⁶ rows, its summary alone: 1.1 GiB) and ``--repeats`` per median.
MAX_ROWS, MAX_REPEATS = 1_000_000, 100


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.engine_speed", description=__doc__)
    parser.add_argument("--rows", type=int, default=10_000, help="rows of the batch (10000)")
    parser.add_argument("--repeats", type=int, default=5, help="repeats per median (5)")
    parser.add_argument("--out", default="results", help="directory for engine.md")
    args = parser.parse_args(argv)
    if not (1 <= args.rows <= MAX_ROWS and 1 <= args.repeats <= MAX_REPEATS):
        parser.error(f"--rows must be in [1, {MAX_ROWS:,}] and --repeats in [1, {MAX_REPEATS}]")
    try:
        with ending_signals():  # SIGTERM as Ctrl-C: the hog is killed, nothing half-written
            times = measure(args.rows, args.repeats)
    except KeyboardInterrupt:
        print("\ninterrupted: engine.md is not written", file=sys.stderr)
        return 130
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = report(times, args.rows)
    atomic_write_text(out / "engine.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
