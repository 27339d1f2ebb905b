"""Issue 30, defect 12 and the signal findings: SIGTERM (and SIGHUP) end a benchmark as Ctrl-C
does, leaving no temporary file and its lock free; ``make engine``'s busy-loop helper dies with
it, however it ends; a plugin's forked child dies with its worker; and a limit under the
driver's 0.2 s poll is enforced.

The subprocess tests signal a process they started, never this one."""

import os
import queue
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from benchmarks.bench_csv import read_rows
from benchmarks.matrix import Matrix
from benchmarks.measure import RunResult
from benchmarks.runner import Done, Phase, TimedOut, _results, run_matrix
from benchmarks.scenarios import paper_scenarios
from benchmarks.store import Store
from statadj.atomic import FileLock

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
SITUATION_2 = {s.name: s for s in paper_scenarios()}["situation-2"]


def _gone(pid: int, within: float = 10.0) -> bool:
    """True once ``pid`` has ended (a zombie no init reaps counts as ended) within ``within`` s."""
    stop = time.monotonic() + within
    while time.monotonic() < stop:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.1)
    return False


def _kill(pid: int) -> None:
    """Clean up after a test that failed: end a helper it started."""
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


class _Alive:
    exitcode = None

    def is_alive(self) -> bool:
        return True


def _late(limit: float, after: float) -> list:
    """What _results yields for one run of ``limit`` s whose row arrives ``after`` s in."""
    out = queue.Queue()

    def worker():
        out.put(Phase("", limit))
        time.sleep(after)
        out.put(Done(RunResult({"row": "finished"})))

    threading.Thread(target=worker, daemon=True).start()
    return list(_results(_Alive(), out, 1, 60.0))


def test_minor_a_limit_under_the_poll_interval_is_enforced():
    # was: a row that arrived within the driver's 0.2 s wait was taken, however late
    (late,) = _late(0.05, 0.15)
    assert late == TimedOut(0.05, "") and late.failure == "timed out after 0.05 s"
    assert _late(5.0, 0.01) == [Done(RunResult({"row": "finished"}))]  # one in time is taken


def test_defect_12_a_helper_tied_to_its_parent_dies_with_it(tmp_path):
    # The parent starts a tied sleeper, says its pid, and is then SIGKILLed (no cleanup runs).
    script = textwrap.dedent(
        """
        import functools, os, subprocess, sys, time
        from statadj.signals import tie_to_parent
        tie = functools.partial(tie_to_parent, os.getpid())
        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(300)"],
                                 preexec_fn=tie)
        print(child.pid, flush=True)
        time.sleep(300)
        """
    )
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, env=ENV)
    child = int(parent.stdout.readline())
    try:
        parent.kill()
        parent.wait(timeout=30)
        assert _gone(child)
    finally:
        _kill(child)


ENGINE = """
import sys, time
from benchmarks import engine_speed
calls = []

def median(fn, repeats):  # the fifth median is the first with the hog running
    calls.append(fn)
    if len(calls) == 5:
        print("hog running", flush=True)
        time.sleep(300)
    return 1e-6

engine_speed._median = median
engine_speed.measure_kernel = lambda repeats: {}
sys.exit(engine_speed.main(["--rows", "10", "--out", sys.argv[1]]))
"""


@pytest.mark.integration
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_defect_12_make_engine_leaves_no_busy_loop_behind(tmp_path, sig):
    # was: SIGTERM left `python -c "while True: pass"` running forever, re-parented to PID 1
    cmd = [sys.executable, "-c", ENGINE, str(tmp_path / "out")]
    engine = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV)
    assert engine.stdout.readline() == b"hog running\n"
    children = Path(f"/proc/{engine.pid}/task/{engine.pid}/children").read_text().split()
    (hog,) = map(int, children)
    try:
        engine.send_signal(sig)
        _, err = engine.communicate(timeout=60)
        assert engine.returncode == (130 if sig == signal.SIGTERM else -signal.SIGKILL), err
        assert _gone(hog)
        assert not (tmp_path / "out").exists()  # nothing half-written
    finally:
        _kill(hog)


BENCH = """
import os, signal, sys, time
import benchmarks.__main__ as bench
from statadj.atomic import atomic_write

def report(store, matrix, args, full):  # the report phase: a figure half-written
    with atomic_write(store.out_dir / "bench_accuracy.png", "wb") as f:
        f.write(b"half a figure")
        os.kill(os.getpid(), getattr(signal, sys.argv[2]))
        time.sleep(60)
    return 0

bench._run = report
argv = ["--solvers", "e47", "--scenarios", "situation-2", "--presets", "high", "--max-steps",
        "20", "--repeats", "1", "--no-arms", "--replay-repeats", "0", "--out", sys.argv[1]]
sys.exit(bench.main(argv))
"""


@pytest.mark.integration
@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
def test_minor_a_signal_in_the_report_phase_leaves_no_temporary_file(tmp_path, name):
    # was: SIGTERM left .bench_accuracy.png.<hex>.tmp in --out
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-c", BENCH, str(out), name],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=120,
    )
    assert done.returncode == 130, done.stderr
    assert done.stderr.strip().splitlines()[-1] == (
        f"interrupted: finished runs, if any, are in {out / 'bench.csv'}"
    )
    assert sorted(p.name for p in out.iterdir()) == [".bench-run.json", ".bench.lock"]
    lock = FileLock(out / ".bench.lock")
    assert lock.try_acquire() is None  # released
    lock.release()


@pytest.mark.integration
def test_minor_a_plugins_forked_child_dies_with_its_worker(tmp_path, monkeypatch):
    # was: the child of a plugin's solve() outlived its worker, re-parented to PID 1
    import tests.hostile.forking_solver  # noqa: F401  (registers forker here too)

    pid_file = tmp_path / "forked.pid"
    monkeypatch.setenv("STATADJ_TEST_FORKED_PID", str(pid_file))
    matrix = Matrix(
        ("forker",),
        ("high",),
        (SITUATION_2,),
        max_steps=20,
        plugins=("tests.hostile.forking_solver",),
        replay_repeats=0,
        arms=False,
    )
    (tmp_path / "out").mkdir()
    store = Store(tmp_path / "out")
    assert run_matrix(store, matrix) == 1
    child = int(pid_file.read_text())
    try:
        assert _gone(child)
        (row,) = read_rows(tmp_path / "out" / "bench.csv").values()
        assert row["success"] is True, row["failure"]  # the run itself is the oracle's
    finally:
        _kill(child)
