"""Where a sweep's chunks run on Dask: the cluster it starts or joins, the threads per worker,
and the chunks submitted and written as they complete."""

from __future__ import annotations

import contextlib
import logging
import os
import time
from collections import Counter

from statadj.exceptions import DependencyError, StatadjError
from statadj.sweep.chunks import run_chunk

__all__ = ["local_cluster", "require_distributed", "connect", "threads_by_host", "run_on"]


def local_cluster(k: int):
    """A ``distributed.LocalCluster`` of k single-threaded worker processes on the loopback.

    No dashboard; the scheduler's HTTP endpoint (health, metrics) takes a free loopback port.
    """
    distributed = require_distributed()
    return distributed.LocalCluster(
        n_workers=k,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
        silence_logs=logging.WARNING,
    )


def require_distributed():
    """The ``distributed`` module, or a DependencyError saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise DependencyError(
            "running on a cluster needs Dask: pip install 'statadj[dask]'"
        ) from None
    return distributed


@contextlib.contextmanager
def connect(kind: str, k: int | None, cluster, distributed):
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


def threads_by_host(client) -> dict[str, int]:
    """numba threads per worker: its host's cores shared among the workers on that host.

    Chunks in one worker run one at a time (the engine lock), so a worker uses its share fully;
    two workers on one machine with numba's default would each spin on every core.
    """
    found = client.run(_host_cores)
    workers = Counter(host for host, _ in found.values())
    return {host: max(1, cores // workers[host]) for host, cores in found.values()}


def run_on(client, distributed, spec, payload, todo, threads, store) -> None:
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
