"""``python -m benchmarks --robot``: one arm's matrix in its own folder (issue 22, item 1)."""

import argparse
import re

import numpy as np
import pytest

from benchmarks import one_robot
from benchmarks.__main__ import main
from benchmarks.matrix import Matrix
from benchmarks.measure import COLUMNS
from benchmarks.options import parser
from benchmarks.results import Results
from benchmarks.runner import _failure_row
from benchmarks.scenarios import load_robot, pair_scenarios, paper_scenarios, urdf_scenarios
from statadj.runs.options import add_robot_options

#: The URDF of example-robot-data these tests run (no other test names it).
Z1 = "z1_description/urdf/z1.urdf"
Z1_JOINTS = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "jointGripper")


@pytest.fixture(scope="module")
def z1() -> str:
    """``urdf:PATH`` of the Unitree Z1 (7 joints, the gripper's included)."""
    pytest.importorskip("pinocchio")
    from statadj.model.urdf import robots_directory

    return f"urdf:{robots_directory() / Z1}"


def _args(*argv: str):
    return parser().parse_args(list(argv))


Z1_ERRORS = [
    (["--lock", "nosuch"], "z1: no joint named 'nosuch' to lock; its joints are joint1, joint2"),
    (["--lock", ",".join(Z1_JOINTS)], "cannot lock all 7 joints"),
    (["--theta0", "0,1,-1,0,0,0,-0.5"], "--theta-d is needed too"),
    (["--theta-d", "0,1,-1,0,0,0,-0.5"], "--theta0 is needed too"),
    (["--theta0", "0,1", "--theta-d", "0,1"], "--theta0 has 2 values; z1 has 7 joints (joint1,"),
    (
        ["--theta0", "0,1,-1,0,0,0,-0.5", "--theta-d", "0,-1,-1,0,0,0,-0.5"],
        "--theta-d: joint joint2 = -1 is outside its limits [0, 2.96706]",
    ),
    (
        ["--pairs", "3", "--theta0", "0,1,-1,0,0,0,-0.5", "--theta-d", "0,1,-1,0,0,0,-0.5"],
        "--pairs draws pairs; --theta0/--theta-d give the one pair: not both",
    ),
]

ERRORS = [
    (["--robot", "nosuch"], "--robot must be mdpr, panda, ur5 or urdf:PATH, got 'nosuch'"),
    (["--robot", "urdf:"], "--robot urdf:PATH needs a path after 'urdf:'"),
    (["--robot", "urdf:/no/such.urdf"], "no URDF file at '/no/such.urdf'"),
    (["--robot", "mdpr", "--lock", "theta1"], "--lock needs a URDF robot"),
    (["--robot", "mdpr", "--lock", ","], "argument --lock: is empty"),
    (["--robot", "mdpr", "--weight", "heavy"], "argument --weight: invalid choice: 'heavy'"),
    (["--robot", "mdpr", "--pairs", "0"], "argument --pairs: must be >= 1, got 0"),
    (["--robot", "mdpr", "--steps", "many"], "argument --steps: expected an integer"),
    (["--robot", "mdpr", "--theta0", "0,a"], "argument --theta0: expected comma-separated"),
    (["--robot", "mdpr", "--families", "paper"], "argument --families: is for the default"),
    (["--robot", "mdpr", "--random", "3"], "argument --random: is for the default families"),
    (["--robot", "mdpr", "--urdf-pairs", "1"], "argument --urdf-pairs: is for the default"),
    (["--robot", "mdpr", "--quick"], "argument --quick: is for the default families"),
    (
        ["--robot", "mdpr", "--theta0", "0,0,0", "--theta-d", "0,0,0"],
        "--theta0 has 3 values; MDPR has 6 joints (θ1, θ2,",
    ),
]
ERRORS += [
    ([flag, value], f"argument {flag}: needs --robot")
    for flag, value in [
        ("--lock", "joint1"),
        ("--weight", "inertia"),
        ("--pairs", "2"),
        ("--steps", "10"),
        ("--theta0", "0,0,0"),
        ("--theta-d", "0,0,0"),
    ]
]


def _exits_2(argv, says, out, capsys):
    with pytest.raises(SystemExit) as info:
        main([*argv, "--out", str(out)])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("benchmarks: error: ") and len(err.splitlines()) == 1, err
    assert "Traceback" not in err and says in err, err
    assert not out.exists()  # nothing is written for a bad command


@pytest.mark.parametrize(("bad", "says"), ERRORS)
def test_bad_robot_options_exit_2_in_one_line(bad, says, tmp_path, capsys):
    if any(a.startswith("urdf:/") for a in bad):
        pytest.importorskip("pinocchio")
    _exits_2(bad, says, tmp_path / "out", capsys)


@pytest.mark.parametrize(("bad", "says"), Z1_ERRORS)
def test_bad_options_of_a_urdf_robot_exit_2_in_one_line(bad, says, z1, tmp_path, capsys):
    _exits_2(["--robot", z1, *bad], says, tmp_path / "out", capsys)


def test_the_weight_default_is_the_identity_for_every_robot(z1):
    """W = I unless --weight says otherwise, the MDPR and a URDF arm alike, as in the library."""
    (mdpr,) = one_robot.robot_scenarios(_args("--robot", "mdpr", "--pairs", "1"))
    assert mdpr.weight is None and mdpr.steps == one_robot.DEFAULT_STEPS == 200
    assert mdpr.name == "mdpr-0-000" and mdpr.family == "mdpr-identity" and len(mdpr.theta0) == 6
    arm = one_robot.robot_scenarios(_args("--robot", z1))
    assert [s.name for s in arm] == ["z1-0-000", "z1-0-001"]  # DEFAULT_PAIRS
    family = f"z1-identity-{one_robot.arm_digest(_args('--robot', z1))}"
    assert {(s.weight, s.family, s.robot) for s in arm} == {(None, family, z1)}
    (heavy,) = one_robot.robot_scenarios(
        _args("--robot", z1, "--weight", "inertia", "--pairs", "1")
    )
    digest = one_robot.arm_digest(_args("--robot", z1, "--weight", "inertia"))
    assert heavy.weight == "inertia" and heavy.family == f"z1-inertia-{digest}"  # its own folder
    assert digest != one_robot.arm_digest(_args("--robot", z1))
    assert one_robot.robot_folder(_args("--robot", "mdpr", "--weight", "inertia")) == "mdpr-inertia"
    assert (
        one_robot.robot_folder(_args("--robot", "mdpr", "--weight", "identity"))
        == (one_robot.robot_folder(_args("--robot", "mdpr")))
        == "mdpr-identity"
    )  # a folder names its W: `panda` was M(θ)'s when that was the default


def test_the_benchmark_and_the_library_share_the_default_weight():
    library = argparse.ArgumentParser()
    add_robot_options(library)
    assert one_robot.DEFAULT_WEIGHT == library.get_default("weight") == "identity"


def test_pairs_are_drawn_mid_range_and_seeded(z1):
    args = _args("--robot", z1, "--pairs", "20", "--seed", "3", "--lock", "jointGripper")
    scenarios = one_robot.robot_scenarios(args)
    assert [s.name for s in scenarios[:2]] == ["z1-3-000", "z1-3-001"]
    theta = np.array([s.theta0 for s in scenarios] + [s.theta_d for s in scenarios])
    arm = scenarios[0].make_robot()
    margin = 0.1 * (arm.theta_hi - arm.theta_lo)
    assert (theta >= arm.theta_lo + margin).all() and (theta <= arm.theta_hi - margin).all()
    assert scenarios == one_robot.robot_scenarios(args)  # the same pairs again
    # --robot panda draws the urdf family's Panda pairs: one function for both; the family
    # chooses W = M(θ), --robot panda has the default W = I.
    panda = pair_scenarios("panda", 2, 0, weight="inertia")
    assert panda == [s for s in urdf_scenarios(2, 0) if s.robot == "panda"]
    assert {s.weight for s in panda} == {"inertia"}
    plain = one_robot.robot_scenarios(_args("--robot", "panda"))
    assert [(s.theta0, s.theta_d, s.weight) for s in plain] == [
        (s.theta0, s.theta_d, None) for s in panda
    ]


def test_lock_reduces_the_joints_at_mid_range(z1):
    args = _args("--robot", z1, "--lock", "jointGripper,joint6", "--pairs", "1")
    (s,) = one_robot.robot_scenarios(args)
    arm = s.make_robot()
    assert arm.n == 5 and arm.joint_names == Z1_JOINTS[:5] and len(s.theta0) == 5
    assert s.lock == ("jointGripper", "joint6")
    assert s.family == f"z1-lock-jointGripper-joint6-identity-{one_robot.arm_digest(args)}"
    # M(θ) is the whole arm's with joint6 (range ±2.79) and the gripper ([-1.5707, 0]) mid-range.
    q = np.r_[0.1, 1.0, -1.0, 0.2, 0.3, 0.0, -1.5707 / 2]
    assert np.allclose(arm.inertia(q[:5]), load_robot(z1).inertia(q)[:5, :5])
    panda = one_robot.robot_scenarios(_args("--robot", "panda", "--lock", "panda_joint7"))[0]
    assert panda.make_robot().n == 6  # the fingers stay locked as well


def test_theta0_and_theta_d_give_one_scenario_with_those_values(z1):
    theta0, theta_d = "0,1,-1,0,0,0,-0.5", "0.5,2,-2,0.1,0.2,0.3,-1"
    args = _args("--robot", z1, "--theta0", theta0, "--theta-d", theta_d, "--steps", "40")
    (s,) = one_robot.robot_scenarios(args)
    assert s.theta0 == (0, 1, -1, 0, 0, 0, -0.5) and s.theta_d == (0.5, 2, -2, 0.1, 0.2, 0.3, -1)
    assert s.name.startswith("z1-pair-") and s.steps == 40
    other = one_robot.robot_scenarios(
        _args("--robot", z1, "--theta0", theta_d, "--theta-d", theta0)
    )
    assert other[0].name != s.name  # another pair is another bench.csv key


def test_a_failure_row_carries_the_robot():
    (s,) = one_robot.robot_scenarios(_args("--robot", "mdpr", "--pairs", "1"))
    row = _failure_row("e47", "high", s, Matrix(("e47",), ("high",), (s,)), "died", "warm")
    assert row.robot == "mdpr" and COLUMNS.index("robot") == COLUMNS.index("family") + 1


def test_a_robot_run_replays_its_own_scenarios_where_the_main_matrix_replays_the_papers():
    (robot,) = one_robot.robot_scenarios(_args("--robot", "mdpr", "--pairs", "1"))
    assert Matrix(("e47",), ("high",), (robot,)).replays(robot)
    paper = paper_scenarios()
    mixed = Matrix(("e47",), ("high",), (*paper, robot))
    assert all(mixed.replays(s) for s in paper) and not mixed.replays(robot)


@pytest.mark.integration
def test_a_robot_run_writes_its_own_csv_and_report(z1, tmp_path, capsys):
    argv = ["--robot", z1, "--solvers", "e47,daqp.native", "--presets", "high"]
    argv += ["--pairs", "1", "--steps", "30", "--out", str(tmp_path)]
    assert main(argv) == 0
    folder = tmp_path / "robots" / one_robot.robot_folder(_args(*argv))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["robots"]  # the main report untouched
    rows = Results.read(folder / "bench.csv").records()
    assert {(r["solver"], r["scenario"]) for r in rows} == {
        ("e47", "z1-0-000"),
        ("daqp.native", "z1-0-000"),
    }
    for r in rows:
        assert r["success"] is True and r["n_steps"] == 30, r
        assert (r["family"], r["robot"]) == (folder.name, z1)
        assert r["max_dev_exact"] < 1e-6, r
        assert r["replay_wall_median_us"] > 0 and r["floor_median_us"] > 0, r  # its own replay
    report = (folder / "bench.md").read_text()
    assert f"## Ranking at `high`, family `{folder.name}`" in report and "`daqp.native`" in report
    # It opens with the verdict: a winner, the runner-up's ratio with its interval, over both
    # runs of each (the confirmation pass repeats the two candidates).
    assert report.split("\n## ")[1].startswith("Verdict")
    head = f"| {folder.name} · `high` · Python |"
    (line,) = [x for x in report.splitlines() if x.startswith(head)]
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[1] == "1 × 3" and cells[3] in ("`e47`", "`daqp.native`")
    # One scenario, three runs of each: no scenario-level interval, the scenario's ratio with the
    # interval of its repeat pairs instead (issue 29).
    assert re.fullmatch(r"`\S+` [\d.]+× \(no interval\)", cells[5]), cells
    verdict = f"- **{folder.name}** at `high`, called from Python: "
    (line,) = [x for x in report.splitlines() if x.startswith(verdict)]
    assert re.search(r"per scenario: z1-0-000 [\d.]+× \[[\d.]+, [\d.]+\]", line), line
    capsys.readouterr()
    assert main(argv) == 0  # resumable like the main one: nothing runs again
    assert "2 of 2 runs are already in" in capsys.readouterr().err


@pytest.mark.integration
def test_a_locked_run_with_a_given_pair_writes_beside_it(z1, tmp_path):
    theta0, theta_d = "0,1,-1,0,0,0", "0.5,2,-2,0.1,0.2,0.3"
    argv = ["--robot", z1, "--lock", "jointGripper", "--theta0", theta0, "--theta-d", theta_d]
    argv += ["--solvers", "daqp.native", "--presets", "high", "--steps", "10"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    folder = one_robot.robot_folder(_args(*argv))
    assert folder.startswith("z1-lock-jointGripper-identity-")
    (row,) = Results.read(tmp_path / "robots" / folder / "bench.csv").records()
    assert row["success"] is True and row["n_steps"] == 10 and row["scenario"].startswith("z1-pair")
