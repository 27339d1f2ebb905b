"""A backend module outside statadj, found by its entry point alone: registered, listed, run.

The toy distribution lives in a temporary folder put on PYTHONPATH: its module and a
``*.dist-info`` folder whose ``entry_points.txt`` names the module in the ``statadj.backends``
group (importlib.metadata reads it without pip). Nothing in the repository is changed.
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

TOY_MODULE = '''
"""A toy backend: the clip of -z/diag(W) to the box (exact for a diagonal W), natively."""

import math

import numpy as np

from statadj.solvers.backends.base import (
    AdapterStarts, Answer, Backend, Identity, NativeSolver, Options, Starts, declare,
)


class ToyNative(NativeSolver):
    def _import(self):
        pass

    def _setup(self, qp):
        return "toy"

    def _update(self, qp):
        pass

    def _solve(self, qp, fresh):
        x = np.clip(-qp.z / np.diag(qp.W), qp.lower, qp.upper)
        return Answer(x, 1, math.nan)


BACKEND = declare(
    Backend(
        "toyqp",
        Identity(
            package="toyqp-backend",
            module="toyqp_backend",
            qpsolvers=False,
            native=ToyNative,
            native_what="the toy clip (a test's plug-in)",
        ),
        Options(lambda eps: {}),
        AdapterStarts(native=Starts(updates="nothing")),
    )
)
'''


@pytest.fixture(scope="module")
def toy_path(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("toy")
    (folder / "toyqp_backend.py").write_text(TOY_MODULE, encoding="utf-8")
    info = folder / "toyqp_backend-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: toyqp-backend\nVersion: 0.1\n", encoding="utf-8"
    )
    (info / "entry_points.txt").write_text(
        "[statadj.backends]\ntoyqp = toyqp_backend\n", encoding="utf-8"
    )
    return folder


def _run(toy_path: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(toy_path), str(ROOT)])}
    return subprocess.run(
        [sys.executable, *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=timeout,
    )


def test_the_toy_backend_is_registered(toy_path):
    code = textwrap.dedent(
        """
        import statadj
        from statadj.solvers.backends import BACKENDS
        assert "toyqp" in BACKENDS, list(BACKENDS)
        assert "toyqp.native" in statadj.available_solvers()
        assert "toyqp" not in statadj.available_solvers()  # qpsolvers does not know it
        from statadj.model.paper import THETA0, THETA_D
        traj = statadj.simulate(THETA0, THETA_D, solver="toyqp.native", preset="high")
        exact = statadj.simulate(THETA0, THETA_D, solver="exact", preset="high")
        assert abs(traj.theta - exact.theta).max() < 1e-12
        """
    )
    done = _run(toy_path, "-c", code)
    assert done.returncode == 0, done.stderr


def test_statadj_solvers_lists_the_toy_backend(toy_path):
    done = _run(toy_path, "-m", "statadj", "solvers")
    assert done.returncode == 0, done.stderr
    rows = {line.split()[0]: line.split() for line in done.stdout.splitlines()[1:] if line}
    assert rows["toyqp.native"][1:5] == ["yes", "0.1", "no", "toyqp"]
    assert done.stdout.rstrip().splitlines()[0].startswith("name")
    assert "the toy clip (a test's plug-in)" in done.stdout


def test_the_benchmark_runs_the_toy_backend(toy_path, tmp_path):
    out = tmp_path / "bench"
    done = _run(
        toy_path,
        "-m",
        "benchmarks",
        "--solvers",
        "toyqp.native",
        "--quick",
        "--presets",
        "high",
        "--scenarios",
        "situation-2",
        "--replay-repeats",
        "0",
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr[-3000:]
    with open(out / "bench.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert rows and {r["solver"] for r in rows} == {"toyqp.native"}
    assert all(r["success"] in ("True", "true", "1") for r in rows), rows[0]
