"""Issue 30, defect 10 and the failure files' line: a matrix without the ``high`` preset gets its
report and its accuracy figure (at the most accurate preset it ran), and "failure QPs in …" is
printed only for failures whose QP was saved."""

import numpy as np
import pytest

import benchmarks.__main__ as bench
from benchmarks import plots
from benchmarks.measure import RunResult
from benchmarks.results import Results
from benchmarks.runner import _failure_row
from statadj import BoundQP, SolverError

pytest.importorskip("matplotlib")

RUN = ["--solvers", "e47", "--scenarios", "situation-2", "--max-steps", "20"]
RUN += ["--repeats", "1", "--no-arms", "--replay-repeats", "0"]


def _row(preset: str) -> dict:
    return {
        "solver": "e47",
        "preset": preset,
        "scenario": "situation-2",
        "family": "paper",
        "n_steps": 20,
        "package": "statadj",
        "version": "1",
        "success": True,
        "failure": "",
        "step_time_median_us": 3.0,
        "step_time_p999_us": 5.0,
        "step_time_max_us": 6.0,
        "run_time_s": 0.01,
        "deadline_misses": 0,
        "max_dev_exact": 1e-12,
        "final_error": 1e-6,
        "claimed_but_invalid": False,
    }


def _trace() -> dict:
    t = np.linspace(0.0, 0.2, 21)
    return {"t": t, "error": np.exp(-t), "deviation": 1e-12 + 0 * t, "solve_time": 3e-6 + 0 * t}


@pytest.mark.parametrize(
    "presets, drawn", [(["default"], "default"), (["low"], "low"), (["default", "low"], "default")]
)
def test_defect_10_a_matrix_without_high_has_its_accuracy_figure(presets, drawn, tmp_path):
    # was: ValueError: Number of rows must be a positive integer, not 0; bench.md never written
    results = Results.from_rows([_row(p) for p in presets])
    traces = {("e47", p): _trace() for p in presets}
    names = plots.write_figures(results, traces, tmp_path, presets, {})
    assert names[:2] == ["bench_time.png", "bench_accuracy.png"]
    assert (tmp_path / "bench_accuracy.png").stat().st_size > 0
    assert plots.accuracy_preset(traces) == drawn
    assert plots.accuracy_preset({("e47", "high"): {}, ("e47", "default"): {}}) == "high"


def _failing_runner(saved: bool):
    """A run_matrix whose every run fails: with its QP (a SolverError) if ``saved``."""

    def run(store, matrix, progress=None):
        for solver in matrix.solvers:
            for preset, scenario, start in matrix.todo(store, solver):
                row = _failure_row(solver, preset, scenario, matrix, "returned 'failed'", start)
                error = None
                if saved:
                    qp = BoundQP(np.eye(2), np.ones(2), -np.ones(2), np.ones(2))
                    error = SolverError("returned 'failed'", solver=solver, step=3, qp=qp)
                store.add(RunResult(row, failure=error))

    return run


@pytest.mark.parametrize("saved", [False, True])
def test_minor_failure_qps_are_named_only_when_saved(saved, tmp_path, monkeypatch, capsys):
    # was: "; failure QPs in OUT/failures" whenever that folder existed, saved or not
    monkeypatch.setattr(bench, "run_matrix", _failing_runner(saved))
    out = tmp_path / "out"
    (out / "failures").mkdir(parents=True)  # left by an earlier run
    assert bench.main([*RUN, "--presets", "high", "--out", str(out)]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    head = f"1 runs (1 failed) in {out / 'bench.csv'}; report {out / 'bench.md'}"
    assert last == head + (f"; 1 failure QP(s) in {out / 'failures'}" if saved else "")
