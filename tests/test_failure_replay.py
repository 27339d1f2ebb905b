"""statadj replay (statadj/io/replay.py): a saved failure re-solved and checked (issue 13)."""

import numpy as np
import pytest

from statadj import BoundQP, SolverError, simulate
from statadj.cli import main
from statadj.io.replay import replay
from statadj.model.paper import THETA0, THETA_D


@pytest.fixture
def saved(tmp_path):
    """A failure as the benchmark saves it: x = 0 claimed where the optimum is not 0."""
    qp = BoundQP(np.eye(3), np.array([0.5, -0.2, 0.0]), -np.ones(3), np.ones(3))
    err = SolverError("invalid answer", solver="wrong", step=7, qp=qp, status="invalid")
    return err.save(tmp_path / "f.npz", preset="high", scenario="situation-2")


def test_replay_solves_at_the_saved_preset(saved):
    r = replay(saved, "e47")
    assert r.passed and r.preset == "high" and r.tolerance == 1e-9
    assert r.saved.step == 7 and r.saved.solver == "wrong"
    assert r.measures["violation"] == 0.0 and r.measures["distance"] < 1e-9
    np.testing.assert_allclose(r.result.x, [-0.5, 0.2, 0.0], atol=1e-9)


def test_a_real_failure_replays_as_it_failed_and_passes_at_high(tmp_path):
    """osqp at its defaults fails Situation 2's first QP; the saved QP reproduces that."""
    pytest.importorskip("osqp")
    with pytest.raises(SolverError) as info:
        simulate(THETA0, THETA_D, solver="osqp", duration=0.05)
    path = info.value.save(tmp_path / "osqp.npz", preset="default")
    again = replay(path, "osqp")
    assert not again.passed and again.preset == "default"
    assert again.error == str(info.value).split(": ", 1)[1]  # the same check fails the same way
    assert replay(path, "osqp", "high").passed


def test_cli_replay_prints_the_checks(saved, capsys):
    assert main(["replay", str(saved), "--solver", "exact"]) == 0
    out = capsys.readouterr().out
    assert "saved by 'wrong' at step 7, status 'invalid'" in out
    assert "at preset 'high' (ε = 1e-09)" in out
    assert "bound violation" in out and "passes the checks" in out


def test_cli_replay_exit_1_when_the_answer_fails(tmp_path, capsys):
    import tests.bench_plugin  # noqa: F401 - registers `wrong`

    qp = BoundQP(np.eye(2), np.array([1.0, 1.0]), -np.ones(2), np.ones(2))
    path = SolverError("x", solver="s", qp=qp).save(tmp_path / "f.npz")
    assert main(["replay", str(path), "--solver", "wrong"]) == 1
    out = capsys.readouterr().out
    assert "fails the checks: invalid answer: complementarity gap" in out
