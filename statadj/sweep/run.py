"""Parameter sweeps: a grid of λ, τ, κ × N seeded random start/goal pairs, in chunks.

Row r is grid point ``r // N`` (:data:`statadj.sweep.grid.GRID_AXES`) on pair ``r % N``, pair j
drawn by ``numpy.random.default_rng([seed, j])`` alone, so a row's results depend on nothing but
(seed, its grid values, j): not on the chunking, the cluster or the order chunks run in. Each
chunk (:func:`run_chunk`) becomes one Parquet file, written once; a rerun skips the chunks on
disk. See README, *Sweeps, in-process or on Dask*.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import os
import re
import threading
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from statadj.exceptions import DependencyError, InputError, StatadjError
from statadj.model.paper import H
from statadj.model.robot import MDPR
from statadj.runs.batch import BatchSummary, simulate_batch
from statadj.solvers.e47 import DEFAULT_MAX_ITER, DEFAULT_TOL
from statadj.sweep.grid import GRID_AXES, SweepSpec, make_spec, pair, vector_columns
from statadj.sweep.store import SweepFolder, read_sweep
from statadj.validation import count

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["sweep", "SweepResult", "run_chunk", "local_cluster"]

# One batched run at a time per process: numba's parallel regions are not to be entered from
# several threads at once (a Dask worker with nthreads > 1 would).
_ENGINE_LOCK = threading.Lock()


def run_chunk(
    spec: dict[str, Any], c: int, threads: int | dict[str, int] | None = None
) -> dict[str, Any]:
    """Compute chunk c of a sweep (on a worker, or in-process); returns its columns.

    Parameters
    ----------
    spec : dict
        :meth:`SweepSpec.to_dict` of the sweep (plain data, cheap to ship to a worker).
    c : int
        Chunk index.
    threads : int or dict, optional
        numba threads for the batched engine, or a map host name → threads (the driver gives
        each worker its host's cores divided by the workers on that host, so that they do not
        oversubscribe it); None, or a host not in the map, keeps numba's default (every core).

    Returns
    -------
    dict
        ``columns``: name → ndarray of the chunk's rows (the columns of
        :func:`statadj.sweep.grid.columns`); ``solves``: QPs solved; ``compute_time``: s spent
        in the engine; ``worker``: host and pid.
    """
    s = SweepSpec.from_dict(spec)
    robot = MDPR()
    rows = np.arange(*s.chunk_range(c), dtype=np.int64)
    theta0, theta_d, values = _chunk_inputs(s, rows, robot)
    axes = {a.name: a for a in GRID_AXES}
    per_call = [name for name, _ in s.grid if not axes[name].per_row]
    per_row = [name for name, _ in s.grid if axes[name].per_row]
    m = rows.size
    out: dict[str, np.ndarray] = {}
    solves = 0
    t0 = time.perf_counter()
    if isinstance(threads, dict):
        threads = threads.get(os.uname().nodename)
    with _ENGINE_LOCK, _numba_threads(threads):
        combos = np.column_stack([values[name] for name in per_call]) if per_call else None
        for idx in [np.arange(m)] if combos is None else _groups(combos):
            kwargs: dict[str, Any] = {name: values[name][idx] for name in per_row}
            kwargs.update({name: float(values[name][idx[0]]) for name in per_call})
            batch = simulate_batch(
                theta0[idx],
                theta_d[idx],
                h=s.h,
                ramp=s.ramp,
                robot=robot,
                tol=s.tol,
                max_iter=s.max_iter,
                keep="summary",
                on_failure="mark",
                **kwargs,
            )
            solves += batch.solves
            for f in dataclasses.fields(BatchSummary):
                part = getattr(batch.summary, f.name)
                if f.name not in out:  # shape and dtype as the engine gives them
                    out[f.name] = np.empty((m, *part.shape[1:]), dtype=part.dtype)
                out[f.name][idx] = part
    compute = time.perf_counter() - t0
    cols = _chunk_columns(s, c, rows, {**values, "theta0": theta0, "theta_d": theta_d, **out})
    return {
        "columns": cols,
        "solves": int(solves),
        "compute_time": compute,
        "worker": f"{os.uname().nodename}:{os.getpid()}",
    }


def _chunk_inputs(s: SweepSpec, rows: np.ndarray, robot) -> tuple[np.ndarray, np.ndarray, dict]:
    """θ(0), θd (m, n) and the grid values (name → (m,)) of the sweep's ``rows``."""
    pairs = [pair(s.seed, int(j), robot) for j in rows % s.n]
    theta0 = np.array([p[0] for p in pairs])
    theta_d = np.array([p[1] for p in pairs])
    points = [s.points[g] for g in rows // s.n]
    return theta0, theta_d, {name: np.array([p[name] for p in points]) for name, _ in s.grid}


def _chunk_columns(s: SweepSpec, c: int, rows: np.ndarray, data: dict) -> dict[str, np.ndarray]:
    """The chunk's Parquet columns: row ids, then ``data`` with (m, n) arrays one column a joint."""
    m = rows.size
    cols: dict[str, np.ndarray] = {
        "row": rows,
        "chunk": np.full(m, c, dtype=np.int64),
        "grid_point": rows // s.n,
        "pair": rows % s.n,
        "seed": np.full(m, s.seed, dtype=np.int64),
    }
    for name, arr in data.items():
        if arr.ndim == 2:
            cols.update(zip(vector_columns(name, arr.shape[1]), arr.T, strict=True))
        else:
            cols[name] = arr
    return {k: np.ascontiguousarray(v) for k, v in cols.items()}


@contextlib.contextmanager
def _numba_threads(threads: int | None):
    """numba's thread count set to ``threads`` (capped at its pool) inside, restored after."""
    if threads is None:
        yield
        return
    import numba

    before = numba.get_num_threads()  # a per-thread setting: the caller's own is put back
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        yield
    finally:
        numba.set_num_threads(before)


def _groups(combos: np.ndarray) -> list[np.ndarray]:
    """Row indices of each distinct row of ``combos`` (m, k), in order of first appearance."""
    _, first, inverse = np.unique(combos, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    return [np.flatnonzero(inverse == u) for u in np.argsort(first)]


@dataclass(frozen=True)
class SweepResult:
    """What :func:`sweep` did.

    Attributes
    ----------
    out : Path
        The sweep's folder.
    spec : SweepSpec
        Its settings.
    skipped : int
        Chunks already on disk from an earlier run, not recomputed.
    written : int
        Chunks computed and written by this run.
    rows_computed : int
        Rows in those chunks.
    solves : int
        QPs solved by this run.
    wall_time : float
        Wall time from the first chunk submitted to the last written, s (cluster start-up
        excluded).
    startup_time : float
        Time to start the LocalCluster (0 otherwise), s.
    where : str
        Where the chunks ran: ``"in-process"``, ``"local:K"`` or the scheduler address.
    workers : int
        Worker processes (1 in-process).
    chunk_times : tuple of float
        Engine time of each chunk computed by this run, s.
    write_times : tuple of float
        Driver time to write each chunk, s.
    """

    out: Path
    spec: SweepSpec
    skipped: int
    written: int
    rows_computed: int
    solves: int
    wall_time: float
    startup_time: float
    where: str
    workers: int
    chunk_times: tuple[float, ...]
    write_times: tuple[float, ...]

    def table(self) -> pd.DataFrame:
        """Every row of the sweep (this run's and earlier ones'), sorted by row."""
        return read_sweep(self.out)


def _where(cluster: object) -> tuple[str, int | None]:
    """Parse ``cluster``: (kind, K) with kind in {"in-process", "local", "address", "client"}."""
    if cluster is None:
        return "in-process", None
    if isinstance(cluster, str):
        m = re.fullmatch(r"local(?::(\d+))?", cluster)
        if m:
            k = int(m.group(1)) if m.group(1) else (os.cpu_count() or 1)
            if k < 1:
                raise InputError(f"local:K needs K >= 1 worker processes, got {cluster!r}")
            return "local", k
        if re.fullmatch(r"(tcp|tls|inproc|ucx)://\S+", cluster):
            return "address", None
        raise InputError(
            f"cluster must be local, local:K (K worker processes) or a scheduler address such "
            f"as tcp://HOST:8786, got {cluster!r}"
        )
    try:
        from distributed import Client
    except ImportError:
        Client = None
    if Client is not None and isinstance(cluster, Client):
        return "client", None
    raise InputError(
        f"cluster must be None, 'local[:K]', a scheduler address or a distributed.Client, "
        f"got {cluster!r}"
    )


def local_cluster(k: int):
    """A ``distributed.LocalCluster`` of k single-threaded worker processes on the loopback.

    No dashboard; the scheduler's HTTP endpoint (health, metrics) takes a free loopback port.
    """
    distributed = _distributed()
    return distributed.LocalCluster(
        n_workers=k,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
        silence_logs=logging.WARNING,
    )


def _distributed():
    try:
        import distributed
    except ImportError:
        raise DependencyError(
            "running on a cluster needs Dask: pip install 'statadj[dask]'"
        ) from None
    return distributed


def sweep(
    out: str | Path,
    *,
    n: int,
    lam: float | Sequence[float] | None = None,
    tau: float | Sequence[float] | None = None,
    kappa: float | Sequence[float] | None = None,
    seed: int = 0,
    chunk: int = 1000,
    h: float = H,
    ramp: bool = True,
    tol: float = DEFAULT_TOL,
    max_iter: int = DEFAULT_MAX_ITER,
    cluster: object = None,
    threads: int | None = 1,
    progress: Callable[[int, int], None] | None = None,
) -> SweepResult:
    """Run a λ × τ × κ grid on ``n`` random start/goal pairs each; write Parquet chunks to ``out``.

    Row r is grid point ``r // n`` (the product of the lists, κ varying fastest) on pair
    ``r % n`` (:func:`pair`); it is the run ``simulate_batch`` gives for that row alone, each run
    lasting its τ, whatever the chunking or the cluster (see the module docstring).

    Parameters
    ----------
    out : path
        The sweep's folder: new, empty, or holding an earlier run of the same settings (whose
        finished chunks are skipped).
    n : int
        Random start/goal pairs per grid point.
    lam, tau, kappa : float or sequence of float, optional
        Values of λ (1/s), τ (s, whole multiples of h) and κ (1/s, κh ≤ 1); defaults 1, 10, 4.
    seed : int
        Seed of the pairs.
    chunk : int
        Rows per chunk: the unit of work and of a Parquet file.
    h, ramp, tol, max_iter
        As in :func:`statadj.simulate_batch`.
    cluster : None, str or distributed.Client
        None runs in-process (no Dask needed); ``"local"`` or ``"local:K"`` starts a
        ``LocalCluster`` of K worker processes (one thread each; default K = CPU count), closed at
        the end; a scheduler address (``"tcp://HOST:PORT"``) or a ``Client`` uses that cluster.
    threads : int or None
        numba threads the engine uses per chunk. 1 (default): a chunk runs on one core, and the
        parallelism comes from the workers: a chunk's per-step batch is small, and numba's
        parallel regions on it cost more than they save, many times more on a loaded machine
        (``python -m benchmarks.sweep_scaling`` measures it). None: every core in-process; on a
        cluster, each machine's cores divided by the workers on it.
    progress : callable, optional
        ``progress(done, total)`` after each chunk is written, chunks counted.

    Returns
    -------
    SweepResult

    Raises
    ------
    InputError
        A bad argument or grid value, or an ``out`` folder that is not this sweep's.
    DependencyError
        pyarrow (or Dask, for a cluster) is not installed.
    """
    grid = {"lam": lam, "tau": tau, "kappa": kappa}
    run = {"seed": seed, "chunk": chunk, "h": h, "ramp": ramp, "tol": tol, "max_iter": max_iter}
    spec = make_spec(n=n, **grid, **run)
    kind, k = _where(cluster)
    if threads is not None:
        threads = count("threads", threads)
    distributed = _distributed() if kind != "in-process" else None  # before touching the folder
    folder = SweepFolder(Path(out), spec)
    todo = [c for c in range(spec.chunks) if c not in folder.done]
    writer = _Writer(folder, spec.chunks, progress)
    payload = spec.to_dict()
    if kind == "in-process":
        where, workers, startup = "in-process", 1, 0.0
        t_start = time.perf_counter()
        for c in todo:
            writer(c, run_chunk(payload, c, threads))
    else:
        with _connect(kind, k, cluster, distributed) as (client, where, startup):
            if threads is None:
                threads = _threads_by_host(client)
            workers = len(client.scheduler_info()["workers"])
            t_start = time.perf_counter()
            _run_on(client, distributed, spec, payload, todo, threads, writer)
    return SweepResult(
        out=Path(out),
        spec=spec,
        skipped=spec.chunks - len(todo),
        written=len(todo),
        rows_computed=sum(b - a for a, b in map(spec.chunk_range, todo)),
        solves=writer.solves,
        wall_time=time.perf_counter() - t_start,
        startup_time=startup,
        where=where,
        workers=workers,
        chunk_times=tuple(writer.chunk_times),
        write_times=tuple(writer.write_times),
    )


@dataclass
class _Writer:
    """Writes each chunk to the folder as it arrives, and counts what the run did."""

    folder: SweepFolder
    chunks: int
    progress: Callable[[int, int], None] | None
    solves: int = 0
    chunk_times: list[float] = dataclasses.field(default_factory=list)
    write_times: list[float] = dataclasses.field(default_factory=list)

    def __call__(self, c: int, result: dict[str, Any]) -> None:
        t0 = time.perf_counter()
        self.folder.write(c, result["columns"])
        self.write_times.append(time.perf_counter() - t0)
        self.chunk_times.append(result["compute_time"])
        self.solves += result["solves"]
        if self.progress is not None:
            self.progress(len(self.folder.done), self.chunks)


@contextlib.contextmanager
def _connect(kind: str, k: int | None, cluster, distributed):
    """Yield (client, where it runs, LocalCluster start-up time, s); close what it opened."""
    t0 = time.perf_counter()
    own = local_cluster(k) if kind == "local" else None
    client = None
    try:
        if own is not None:
            client, where = distributed.Client(own), f"local:{k}"
        elif kind == "address":
            client, where = distributed.Client(cluster, timeout="20s"), str(cluster)
        else:  # the caller's Client, left open
            client, where = cluster, str(cluster.scheduler.address)
        startup = time.perf_counter() - t0 if own is not None else 0.0
        yield client, where, startup
    finally:
        if client is not None and kind != "client":
            client.close()
        if own is not None:
            own.close()


def _host_cores() -> tuple[str, int]:
    """(host name, CPU count) of the process it runs in (a Dask worker)."""
    return os.uname().nodename, os.cpu_count() or 1


def _threads_by_host(client) -> dict[str, int]:
    """numba threads per worker: its host's cores shared among the workers on that host.

    Chunks in one worker run one at a time (the engine lock), so a worker uses its share fully;
    two workers on one machine with numba's default would each spin on every core.
    """
    found = client.run(_host_cores)
    workers = Counter(host for host, _ in found.values())
    return {host: max(1, cores // workers[host]) for host, cores in found.values()}


def _run_on(client, distributed, spec, payload, todo, threads, store) -> None:
    """Submit every chunk in ``todo``; write each as it completes (once, even after a retry)."""
    futures = {
        client.submit(run_chunk, payload, c, threads, key=f"statadj-sweep-{spec.key}-{c:06d}"): c
        for c in todo
    }
    try:
        for future in distributed.as_completed(futures):
            c = futures[future]
            try:
                result = future.result()
            except distributed.KilledWorker:
                raise StatadjError(
                    f"chunk {c} was running on every worker that died, {future.key} gave up; "
                    "the finished chunks are on disk: rerun to resume"
                ) from None
            store(c, result)
            future.release()
    finally:
        client.cancel(list(futures))
