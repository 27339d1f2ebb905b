"""Defect 7 of issue 20, and defect 4 in the benchmark's sequence replay: ``--timeout`` bounds
the runs alone (not a worker's start-up, imports or warm-up) and a run that timed out is run again
by a later invocation with a larger limit; the replay hands each solver a copy of each QP and
refuses the clocks that are not times."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from benchmarks.bench_csv import read_rows, write_rows
from benchmarks.matrix import Matrix
from benchmarks.run_keys import RunKey
from benchmarks.scenarios import paper_scenarios
from benchmarks.sequence_replay import replay
from benchmarks.store import Store, timed_out_after
from statadj import BoundQP
from statadj.solvers import SolverSpec
from tests.hostile.test_checks import BadClock, Vandal
from tests.solver_registry import with_solvers

#: Each test here starts processes: the integration tier (tests/tiers.py).
pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]
SITUATION_2 = {s.name: s for s in paper_scenarios()}["situation-2"]
KEY = RunKey("slowstart", "high", "situation-2", 20, "cold")
OLD_RUN = "20261214T011209.722151Z"


def _timed_out_row(failure: str, run_id: str = OLD_RUN) -> dict:
    return {
        **KEY._asdict(),
        "success": False,
        "failure": failure,
        "run_id": run_id,
    }


def test_defect_7_a_slow_start_is_no_hang_and_an_old_timeout_is_run_again(tmp_path):
    # An earlier invocation recorded slowstart as hung at --timeout 2; this one allows 3 s a run.
    out = tmp_path / "out"
    out.mkdir()
    write_rows(out / "bench.csv", [_timed_out_row("timed out after 2 s")])
    cmd = [sys.executable, "-m", "benchmarks", "--plugin", "tests.hostile.slow_solver"]
    cmd += ["--solvers", "slowstart", "--scenarios", "situation-2", "--presets", "high"]
    cmd += ["--max-steps", "20", "--replay-repeats", "0", "--timeout", "3", "--out", str(out)]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "already in" not in done.stderr  # not skipped as done
    row = read_rows(out / "bench.csv")[KEY]
    assert row["success"] is True and row["failure"] == "" and row["run_id"] != OLD_RUN


@pytest.mark.parametrize(
    "failure, timeout, setup, again",
    [
        ("timed out after 2 s", 300, 120, True),
        ("timed out after 2 s", 2, 120, False),  # the same limit: it would time out again
        ("timed out after 300 s", 2, 120, False),
        ("skipped: hang hung on high:situation-2 (timed out after 2 s)", 3, 120, True),
        ("timed out after 10 s warming up", 300, 10, False),  # warm-up: --setup-timeout's
        ("timed out after 10 s warming up", 2, 20, True),
        ("timed out after 10 s starting", 2, 20, True),
        ("timed out after 4 s replaying", 3, 120, True),  # 3 s × (1 + 2 repeats)
        ("worker process died (exit code 70)", 300, 120, False),  # a crash is a result
    ],
)
def test_defect_7_a_timeout_is_no_finished_result_for_a_larger_limit(
    tmp_path, failure, timeout, setup, again
):
    write_rows(tmp_path / "bench.csv", [_timed_out_row(failure)])
    matrix = Matrix((), (), (), timeout=timeout, setup_timeout=setup, replay_repeats=2)
    store = Store(tmp_path, {}, retry=matrix.retries)
    assert store.finished(KEY) is not again
    # Within the run that recorded it (an interrupted run resumed), a timeout is a result.
    write_rows(tmp_path / "bench.csv", [_timed_out_row(failure, store.run_id)])
    assert Store(tmp_path, {}, retry=matrix.retries).finished(KEY)


def test_defect_7_the_limits_a_failure_names():
    assert timed_out_after("timed out after 2.5 s") == (2.5, "")
    assert timed_out_after("skipped: x hung on a:b (timed out after 10 s warming up)") == (
        10.0,
        "warming up",
    )
    assert timed_out_after("solver 'x' at step 3: returned status 'max_iter'") is None


QPS = [
    BoundQP(np.eye(3), np.array([0.5, -3.0, 2.0]) * (1 + k), -np.ones(3), np.ones(3))
    for k in range(4)
]


@pytest.fixture
def cheat(monkeypatch):
    """Registers a solver named ``cheat`` made by the factory it is called with."""

    def use(factory):
        spec = SolverSpec("cheat", factory, "statadj", "numpy", description="test only")
        with_solvers(monkeypatch, spec)
        return "cheat"

    return use


def test_defect_4_a_solver_writing_into_its_qp_fails_the_replay(cheat):
    kept = [(q.z.copy(), q.lower.copy(), q.upper.copy()) for q in QPS]
    rep = replay(cheat(lambda preset="default": Vandal(preset)), "high", QPS, 2)
    assert rep.failures == len(QPS) and np.isnan(rep.wall).all()
    for q, (z, lo, up) in zip(QPS, kept, strict=True):  # the recorded QPs are untouched
        np.testing.assert_array_equal(q.z, z)
        np.testing.assert_array_equal(q.lower, lo)
        np.testing.assert_array_equal(q.upper, up)


@pytest.mark.parametrize(
    "field, value", [("solve_time", -1.0), ("solve_time", float("nan")), ("backend_time", -1.0)]
)
def test_defect_4_a_clock_that_lies_is_no_replay_time(cheat, field, value):
    rep = replay(cheat(lambda preset="default": BadClock(preset, field, value)), "high", QPS, 2)
    assert rep.failures == len(QPS) and np.isnan(rep.wall).all() and np.isnan(rep.backend).all()


def test_defect_4_an_honest_solver_replays_as_before(cheat):
    rep = replay("exact", "high", QPS, 2)
    assert rep.failures == 0 and (rep.wall >= 0).all() and np.isfinite(rep.wall).all()
