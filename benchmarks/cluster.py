"""``python -m benchmarks --scheduler ADDRESS``: the matrix on a Dask cluster, in one store.

Each (solver, preset) group is one Dask task pinned to a host, and each host runs one group at a
time, so that no two timed runs share a machine. On the worker a group runs as on one machine
(:func:`benchmarks.runner.run_matrix` in a fresh interpreter); the driver adds each group's rows
and traces to the ``--out`` store as it finishes, so an interrupted run resumes like any other.
Workers must import this checkout's ``benchmarks`` package (docs/guide/benchmark.md says how to
start them).
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.bench_csv import StoreError
from benchmarks.matrix import Matrix
from benchmarks.measure import RunResult
from benchmarks.run_keys import RunKey
from benchmarks.store import Store
from statadj.exceptions import InputError
from statadj.sweep.dask_ import client_at, probe_scheduler

__all__ = ["add_arguments", "ClusterRunner", "run_group"]


def add_arguments(parser) -> None:
    """The ``--scheduler`` option of ``python -m benchmarks``."""
    parser.add_argument(
        "--scheduler",
        type=_scheduler,
        metavar="ADDRESS",
        default=None,
        help="run the (solver, preset) groups on the Dask cluster at ADDRESS, one group per "
        "machine at a time (tcp://HOST:8786)",
    )


def _scheduler(text: str) -> str:
    """``--scheduler``'s value, checked up front: a well-formed address where a Dask scheduler
    answers within :data:`statadj.sweep.dask_.CONNECT_TIMEOUT` (the check ``statadj sweep``
    makes too)."""
    import argparse

    try:
        probe_scheduler(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


class _Collector:
    """The part of :class:`Store` that run_matrix uses, keeping the runs in memory."""

    def __init__(self) -> None:
        self.items: list[RunResult] = []

    def finished(self, key: RunKey) -> bool:
        return False

    def add(self, run: RunResult) -> None:
        self.items.append(run)


def _group_main(job_path: str, out_path: str) -> None:
    """Child-interpreter side of :func:`run_group`: run one group, pickle its runs."""
    from benchmarks.runner import run_matrix

    with open(job_path, "rb") as f:
        matrix = pickle.load(f)
    store = _Collector()
    run_matrix(store, matrix)
    with open(out_path, "wb") as f:
        pickle.dump(store.items, f)


def run_group(matrix: Matrix) -> dict:
    """Run one (solver, preset) group's ``matrix`` on this machine (a Dask task); returns its runs.

    Returns a dict: ``items`` (the :class:`~benchmarks.measure.RunResult` run_matrix recorded),
    ``host``, and the
    wall-clock ``start`` and ``end`` of the group (s since the epoch).
    """
    root = Path(__file__).resolve().parents[1]  # the checkout holding the benchmarks package
    start = time.time()
    with tempfile.TemporaryDirectory(prefix="statadj-bench-") as tmp:
        job, out = Path(tmp) / "job.pkl", Path(tmp) / "out.pkl"
        with job.open("wb") as f:
            pickle.dump(matrix, f)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), *sys.path])}
        # A fresh interpreter: a Dask worker is a daemonic process, which may not start the
        # runner's own child processes.
        proc = subprocess.run(
            [sys.executable, "-m", "benchmarks.cluster", str(job), str(out)],
            cwd=root,
            env=env,
            capture_output=True,
            text=True,
        )
        if proc.returncode != 0:
            tail = proc.stderr.strip().splitlines()[-1:] or ["(no output)"]
            group = f"{matrix.solvers[0]}@{matrix.presets[0]}"
            raise RuntimeError(f"group {group} failed on {os.uname().nodename}: {tail[0]}")
        with out.open("rb") as f:
            items = pickle.load(f)
    return {"items": items, "host": os.uname().nodename, "start": start, "end": time.time()}


class ClusterRunner:
    """A drop-in for :func:`benchmarks.runner.run_matrix` that runs on the cluster at ``address``.

    Attributes
    ----------
    spans : list of (str, float, float)
        Host, start and end (s since the epoch) of each group run by the last call.
    """

    def __init__(self, address: str) -> None:
        self.address = address
        self.spans: list[tuple[str, float, float]] = []

    def __call__(self, store: Store, matrix: Matrix, progress=None) -> int:
        """Run every run of ``matrix`` not yet in ``store``; return how many ran.

        Arguments as :func:`benchmarks.runner.run_matrix`'s.
        """
        import distributed

        pending = [
            matrix.group(solver, preset, todo)
            for solver in matrix.solvers
            for preset in matrix.presets
            if (todo := matrix.todo(store, solver, [preset]))
        ]
        self.spans = []
        done = 0
        try:
            client = client_at(distributed, self.address)
        except InputError as exc:
            raise StoreError(str(exc)) from None  # one line, as the CLI reports a StoreError
        with client:
            client.wait_for_workers(1, timeout=60)
            # The machines are those with a worker now; one joining later is not used.
            hosts = sorted({w["host"] for w in client.scheduler_info()["workers"].values()})
            running = distributed.as_completed()
            host_of = {}

            def launch(host: str) -> None:
                future = client.submit(
                    run_group,
                    pending.pop(0),
                    workers=[host],  # a host name: any worker there, also one restarted
                    allow_other_workers=False,
                    pure=False,
                )
                host_of[future] = host
                running.add(future)

            for host in hosts[: len(pending)]:
                launch(host)
            for future in running:
                result = future.result()
                for run in result["items"]:
                    store.add(run)
                    done += 1
                    if progress is not None:
                        progress(1)
                self.spans.append((result["host"], result["start"], result["end"]))
                if pending:
                    launch(host_of.pop(future))
        return done


if __name__ == "__main__":
    _group_main(sys.argv[1], sys.argv[2])
