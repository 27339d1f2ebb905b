"""Issue 30, defects 3 and 9 (the environment): a malformed or uselessly small
``STATADJ_MEMORY_SHARE`` is refused by the benchmark before any run, in one line, never recorded
as a solver's failure (and such a row, recorded before, runs again); ``ulimit -d`` is read by the
memory guard, and a MemoryError the guards could not foresee is one line from the CLI."""

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

import benchmarks.__main__ as bench
from benchmarks.bench_csv import write_rows
from benchmarks.run_keys import RunKey
from benchmarks.store import Store
from statadj.cli import EXIT_ERROR
from statadj.cli import main as cli_main

#: Each test here starts processes: the integration tier (tests/tiers.py).
pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]
RUN = ["--solvers", "e47", "--scenarios", "situation-2", "--presets", "high"]
RUN += ["--max-steps", "20", "--repeats", "1", "--no-arms", "--replay-repeats", "0"]
KEY = RunKey("e47", "high", "situation-2", 20, "cold")
OLD_RUN = "20261214T011209.722151Z"


@pytest.fixture
def no_run(monkeypatch):
    """A run would fail the test: the environment must be refused before it."""

    def never(*args, **kwargs):
        raise AssertionError("the benchmark ran with an environment it should have refused")

    monkeypatch.setattr(bench, "_run", never)


@pytest.mark.parametrize(
    "share, says",
    [
        (
            "garbage",
            "STATADJ_MEMORY_SHARE = 'garbage' is not allowed: it must be a number in (0, 1], the "
            "share of the available memory one run may take (default 0.5)",
        ),
        ("1e-300", "less than the 16 MiB any run needs: raise STATADJ_MEMORY_SHARE (at most 1)"),
    ],
)
def test_defect_3_a_bad_memory_share_is_refused_before_any_run(
    share, says, monkeypatch, tmp_path, capsys, no_run
):
    # was: exit 0, every run recorded as "e47 raised InputError", and skipped by later runs
    monkeypatch.setenv("STATADJ_MEMORY_SHARE", share)
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as info:
        bench.main([*RUN, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert info.value.code == 2 and len(err.splitlines()) == 1, err
    assert err.startswith("benchmarks: error: ") and says in err and "Traceback" not in err
    assert not out.exists()  # nothing made, nothing recorded


def test_defect_3_a_row_failed_for_a_malformed_share_is_run_again(tmp_path):
    # was: a later run with a correct environment skipped it, so e47 stayed failed for good
    failure = (
        "e47 raised InputError: STATADJ_MEMORY_SHARE = 'garbage' is not allowed: it must be a "
        "number in (0, 1]"
    )
    too_big = "e47 raised InputError: needs 3 GiB, more than 50% (or raise STATADJ_MEMORY_SHARE)"
    rows = [
        KEY._replace(solver=s)._asdict() | {"success": False, "failure": why, "run_id": OLD_RUN}
        for s, why in (("e47", failure), ("exact", too_big))
    ]
    write_rows(tmp_path / "bench.csv", rows)
    store = Store(tmp_path)
    assert not store.finished(KEY)
    assert store.finished(KEY._replace(solver="exact"))  # a run's own failure stays


def _capped_data(*argv: str, cwd: Path) -> subprocess.CompletedProcess:
    """``python -m statadj ARGV`` under ``ulimit -d 1500000`` (KiB)."""
    limit = 1_500_000 * 1024

    def cap():
        resource.setrlimit(resource.RLIMIT_DATA, (limit, limit))

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("STATADJ_MEMORY_SHARE", None)
    return subprocess.run(
        [sys.executable, "-m", "statadj", *argv],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        preexec_fn=cap,
        timeout=120,
    )


def test_defect_9_a_run_bigger_than_ulimit_d_is_one_line(tmp_path):
    # was: an _ArrayMemoryError traceback allocating the trajectory
    done = _capped_data("simulate", "--tau", "99990", cwd=tmp_path)
    assert done.returncode == EXIT_ERROR and done.stdout == "", done.stderr
    err = done.stderr
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(
        "statadj: error: this run of 1 row(s) x 9999000 steps needs 1.86 GiB, more than 50% of "
    ), err


def test_defect_9_a_memory_error_no_guard_foresaw_is_one_line(monkeypatch, capsys):
    # was: the MemoryError's traceback
    import statadj.cli.simulate as simulate_command

    def exhausted(args):
        raise MemoryError("Unable to allocate 7.45 GiB for an array with shape (999, 1000000)")

    monkeypatch.setattr(simulate_command, "run", exhausted)
    assert cli_main(["simulate", "--duration", "0.1"]) == EXIT_ERROR
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == (
        "statadj: error: out of memory: Unable to allocate 7.45 GiB for an array with shape "
        "(999, 1000000); ask for a shorter run or fewer rows, or raise the memory limits "
        "(ulimit -v, -d)\n"
    )
