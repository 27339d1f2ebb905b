"""``python -m benchmarks --sequence PATH`` (issue 32, point 3): a recorded bound-QP sequence
replayed through every solver in order, at every start, judged as a run is; its folder, its
option errors in one line, and the round trip from ``statadj export``."""

import re

import numpy as np
import pytest

import statadj
from benchmarks import one_sequence
from benchmarks.__main__ import main
from benchmarks.bench_entries import E47_ENGINE, entry
from benchmarks.matrix import Matrix
from benchmarks.measure import run_one
from benchmarks.recorded import PREFIX, RECORDED_ROBOT, RecordedSequence
from benchmarks.results import Results
from benchmarks.starts import arm_jobs
from statadj.io.export import qp_sequence, write_npz

qpsolvers = pytest.importorskip("qpsolvers")

#: A weighted run (non-diagonal W): the exact oracle's active set does real work.
W = np.eye(6) + 0.3 * np.diag(np.ones(5), 1) + 0.3 * np.diag(np.ones(5), -1)
STEPS = 25


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> str:
    """A folder of .npz files as ``statadj export --format npz`` writes them."""
    folder = tmp_path_factory.mktemp("mine")
    seq = qp_sequence("run_a", statadj.THETA0, statadj.THETA_D, max_steps=STEPS, weight=W)
    write_npz([seq], folder)
    return str(folder)


def test_each_sequence_is_a_scenario_of_its_family(recorded):
    (s,) = one_sequence.scenarios(recorded)
    assert s.name == f"{PREFIX}run_a" and s.family == "sequence-mine0"
    assert s.robot == RECORDED_ROBOT and s.n_steps(0.01, None) == STEPS and not s.engine
    assert isinstance(s.scheme, RecordedSequence)
    assert s.n_steps(0.01, 10) == 10  # --max-steps keeps the first QPs


def test_a_replay_row_is_judged_against_the_exact_optimum(recorded):
    """A row of a replayed sequence: each answer the solver's, its distance to the exact optimum
    the one solve_sequence measures; no θ, so no joint violation and no final error."""
    (s,) = one_sequence.scenarios(recorded)
    row = run_one("osqp.native", "low", s, None, start="cold").row.cells()
    assert row["success"], row["failure"]
    replay = statadj.solve_sequence(s.scheme.qps(STEPS), "osqp.native", preset="low", start="cold")
    assert row["max_dev_exact"] == pytest.approx(replay.max_distance, rel=1e-9)
    assert row["max_dev_exact"] > 1e-9  # osqp at low is visibly off x*, and the row says so
    assert row["n_steps"] == STEPS and row["final_error"] is None
    assert row["max_joint_violation"] is None and row["final_error_time_s"] is None
    exact = run_one("daqp.native", "high", s, None).row.cells()
    assert exact["success"] and exact["accurate"] and exact["max_dev_exact"] < 1e-12


def test_every_start_at_every_preset_and_no_engine(recorded):
    (s,) = one_sequence.scenarios(recorded)
    starts = entry("osqp.native").starts
    assert len(starts) == 3
    jobs = arm_jobs("osqp.native", ("default", "low"), [s])
    assert sorted((p, a) for p, _, a in jobs) == sorted(
        (p, a) for p in ("default", "low") for a in starts[1:]
    )
    matrix = Matrix(("e47", E47_ENGINE), ("high",), (s,))
    assert matrix.runs(E47_ENGINE) == [] and {c for _, c, _ in matrix.runs("e47")} == {s}


def test_the_folder_is_named_after_the_files(recorded, tmp_path):
    folder = one_sequence.sequence_folder(recorded)
    assert re.fullmatch(r"mine0-[0-9a-f]{12}", folder), folder
    assert one_sequence.sequence_folder(recorded) == folder
    other = tmp_path / "mine0"
    seq = qp_sequence("run_a", statadj.THETA0, statadj.THETA_D, max_steps=STEPS - 1, weight=W)
    write_npz([seq], other)
    assert one_sequence.sequence_folder(str(other)) != folder  # same name, other QPs
    one = sorted((other / "run_a").iterdir())[0]
    digest = one_sequence.sequence_digest(str(one))
    assert one_sequence.sequence_folder(str(one)) == f"run_a-k00000-{digest}"  # a file: its stem
    assert one_sequence._stem("..") != ".."


def _exits_2(argv, says, out, capsys):
    with pytest.raises(SystemExit) as info:
        main([*argv, "--out", str(out)])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("benchmarks: error: ") and len(err.splitlines()) == 1, err
    assert "Traceback" not in err and says in err, err
    assert not out.exists()  # nothing is written for a bad command


@pytest.mark.parametrize(
    ("extra", "says"),
    [
        (["--robot", "mdpr"], "argument --robot: not with --sequence"),
        (["--families", "paper"], "argument --families: is for the default families, not --seq"),
        (["--random", "3"], "argument --random: is for the default families, not --sequence"),
        (["--task-targets", "2"], "argument --task-targets: is for the default families, not"),
        (["--quick"], "argument --quick: is for the default families, not --sequence"),
        (["--pairs", "2"], "argument --pairs: needs --robot"),
        (["--scenarios", "run_a"], "unknown scenario 'run_a'; allowed: seq-run_a"),
    ],
)
def test_sequence_with_other_scenarios_exits_2_in_one_line(extra, says, recorded, tmp_path, capsys):
    _exits_2(["--sequence", recorded, *extra], says, tmp_path / "out", capsys)


def test_a_path_that_is_not_a_bound_qp_sequence_exits_2_in_one_line(tmp_path, capsys):
    _exits_2(["--sequence", str(tmp_path / "none")], "does not exist", tmp_path / "o1", capsys)
    bad = tmp_path / "general.npz"
    qpsolvers.Problem(
        P=np.eye(2), q=np.ones(2), G=np.ones((1, 2)), h=np.ones(1), lb=-np.ones(2), ub=np.ones(2)
    ).save(str(bad))
    _exits_2(
        ["--sequence", str(bad)],
        "has linear constraints (G, h); a BoundQP has box constraints only",
        tmp_path / "o2",
        capsys,
    )
    flat = tmp_path / "flat.npz"
    P = np.diag([1.0, 0.0])  # PSD, not PD: the oracle cannot judge it
    qpsolvers.Problem(P=P, q=np.ones(2), lb=-np.ones(2), ub=np.ones(2)).save(str(flat))
    _exits_2(["--sequence", str(flat)], "the exact oracle cannot solve it", tmp_path / "o3", capsys)


def _verdicts(rows) -> dict:
    """(solver, preset) -> (success, accurate) of the runs at each solver's default start."""
    return {
        (r["solver"], r["preset"]): (r["success"], r["accurate"])
        for r in rows
        if r["repeat"] == 0 and r["start"] == entry(r["solver"]).default_start
    }


@pytest.mark.integration  # real runs: two invocations of python -m benchmarks
def test_an_exported_run_replayed_gives_the_verdict_of_the_run(tmp_path):
    """Situation 2's first 100 steps: the closed-loop run of each solver, and its QPs exported by
    ``statadj export`` and replayed by ``--sequence``, pass or fail alike at each preset."""
    from statadj.cli import main as statadj_main

    steps = "100"
    exported = tmp_path / "exported"
    assert (
        statadj_main(
            [
                "export",
                "--format",
                "npz",
                "--scenarios",
                "situation-2",
                "--max-steps",
                steps,
                "--out",
                str(exported),
            ]
        )
        == 0
    )
    common = ["--solvers", "e47,daqp.native,osqp.native", "--presets", "high,low", "--no-arms"]
    assert (
        main(
            [
                *common,
                "--scenarios",
                "situation-2",
                "--max-steps",
                steps,
                "--out",
                str(tmp_path / "run"),
            ]
        )
        == 0
    )
    assert main([*common, "--sequence", str(exported), "--out", str(tmp_path / "seq")]) == 0
    run = Results.read(tmp_path / "run" / "bench.csv").records()
    (folder,) = (tmp_path / "seq" / "sequences").iterdir()
    replayed = Results.read(folder / "bench.csv").records()
    assert {r["scenario"] for r in replayed} == {f"{PREFIX}situation-2"}
    assert {r["n_steps"] for r in replayed} == {100}
    assert _verdicts(replayed) == _verdicts(run)
    assert len(_verdicts(run)) == 6
    assert "sequence-exported" in (folder / "bench.md").read_text()


def test_a_qpbenchmark_parquet_set_is_a_sequence_too(tmp_path):
    pytest.importorskip("pyarrow")
    from statadj.io.export import write_qpbenchmark

    seq = qp_sequence("run_p", statadj.THETA0, statadj.THETA_D, max_steps=5)
    parquet, _ = write_qpbenchmark([seq], tmp_path, "mine_set")
    (s,) = one_sequence.scenarios(str(parquet))
    assert (s.name, s.family, s.n_steps(0.01, None)) == (f"{PREFIX}run_p", "sequence-mine_set", 5)
    assert re.fullmatch(r"mine_set-[0-9a-f]{12}", one_sequence.sequence_folder(str(parquet)))
    row = run_one("daqp.native", "high", s, None).row.cells()
    assert row["success"] and row["accurate"], row["failure"]
