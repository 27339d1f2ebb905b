"""The task family (issue 32, point 2): seeded reachable targets on the Panda and the UR5, run
through the same harness as every family; a task row's errors are the frame's pose errors."""

import numpy as np
import pytest

from benchmarks.bench_entries import E47_ENGINE
from benchmarks.families import family_scenarios
from benchmarks.matrix import Matrix
from benchmarks.measure import COLUMNS, run_one
from benchmarks.scenarios import FAMILIES, family_description, paper_scenarios
from benchmarks.starts import arm_jobs
from benchmarks.task_family import (
    START_OFFSET,
    TASK_FRAMES,
    robot_task_scenarios,
    task_scenarios,
)
from statadj import InputError
from statadj.scheme.weight import STATE

pytest.importorskip("pinocchio")

STEPS = 30


@pytest.fixture(scope="module")
def scenarios():
    return task_scenarios(2)


def test_targets_are_reachable_inside_the_limits(scenarios):
    """Each target is the frame's placement at θd (the state it was drawn from), θd and θ(0)
    inside the limits, θ(0) within START_OFFSET of θd."""
    from statadj.model.pose import frame_pose

    assert {s.robot for s in scenarios} == set(TASK_FRAMES)
    for s in scenarios:
        robot = s.make_robot()
        assert s.family == "task" and s.scheme.frame == TASK_FRAMES[s.robot] and not s.engine
        theta0, theta_t = np.array(s.theta0), np.array(s.theta_d)
        for theta in (theta0, theta_t):
            assert np.all(theta > robot.theta_lo) and np.all(theta < robot.theta_hi)
        assert np.max(np.abs(theta0 - theta_t)) <= START_OFFSET
        placed = frame_pose(robot, s.scheme.frame).placement(theta_t).homogeneous
        np.testing.assert_array_equal(np.array(s.scheme.target), placed)
        error = s.scheme.scheme(s).error(theta_t)
        assert error.position < 1e-12 and error.orientation < 1e-7
        assert s.scheme.scheme(s).error(theta0).position > 1e-3  # the run has somewhere to go


def test_targets_are_seeded(scenarios):
    again = task_scenarios(2)
    assert again == scenarios
    other = task_scenarios(2, seed=1)
    assert all(a.scheme.target != b.scheme.target for a, b in zip(scenarios, other, strict=True))
    # one arm's targets do not depend on how many targets the matrix draws
    assert robot_task_scenarios("panda", "panda_hand_tcp", 1) == scenarios[:1]


def test_the_family_is_in_the_default_matrix_and_named():
    assert "task" in FAMILIES
    made = family_scenarios(["task"], task_targets=2)
    assert [s.name for s in made] == [
        "panda-task-0-000",
        "panda-task-0-001",
        "ur5-task-0-000",
        "ur5-task-0-001",
    ]
    assert "differential IK" in family_description("task")
    assert "--task" in family_description("z1-task-link6-0123456789ab")


def test_a_task_row_has_pose_errors_and_no_joint_error(scenarios):
    """daqp at high on a Panda target: every answer within δ of the exact optimum; the row's
    final_error is blank and the pose errors are the run's own."""
    s = scenarios[0]
    row = run_one("daqp.native", "high", s, STEPS).row.cells()
    assert row["success"], row["failure"]
    assert row["accurate"] and row["max_dev_exact"] < 1e-9
    assert row["final_error"] is None
    traj = s.simulate("exact", STEPS, 0.01)
    assert row["final_position_error_m"] == pytest.approx(traj.final_position_error, abs=1e-9)
    assert row["final_orientation_error_rad"] == pytest.approx(
        traj.final_orientation_error, abs=1e-9
    )
    assert row["final_position_error_m"] < s.scheme.scheme(s).error(s.theta0).position
    assert {"final_position_error_m", "final_orientation_error_rad"} <= set(COLUMNS)


def test_the_recorded_qps_are_the_runs(scenarios):
    """The QPs the harness judges against are those the run posed: their boxes are the run's
    bit for bit, and the exact oracle's answers are the exact solver's run."""
    s = scenarios[1]
    traj = s.simulate("exact", STEPS, 0.01)
    assert traj.params["weight"] == STATE and s.weight_kind == STATE
    qps = s.recorded_qps(traj)
    assert len(qps) == STEPS
    np.testing.assert_array_equal(np.stack([q.lower for q in qps]), traj.lower)
    np.testing.assert_array_equal(np.stack([q.upper for q in qps]), traj.upper)
    np.testing.assert_array_equal(s.exact_velocities(traj), traj.theta_dot)
    assert not np.allclose(qps[5].W, np.diag(np.diag(qps[5].W)))  # W = JᵀJ + μI is not diagonal


def test_no_engine_row_and_arms_on_the_family(scenarios):
    """The compiled engine poses the joint-space QP only: e47.engine runs no task scenario; the
    start arms run on the family's first scenario per arm."""
    paper = paper_scenarios()[:1]
    matrix = Matrix(("e47", E47_ENGINE), ("high",), tuple(paper + scenarios))
    assert [c for _, c, _ in matrix.runs(E47_ENGINE)] == paper
    assert {c for _, c, _ in matrix.runs("e47")} == set(paper + scenarios)
    armed = {c.name for _, c, _ in arm_jobs("osqp.native", ("high",), scenarios)}
    assert armed == {"panda-task-0-000", "ur5-task-0-000"}


def test_an_unknown_frame_names_the_arms_frames():
    with pytest.raises(InputError, match=r"panda has no frame 'nosuch'; its frames: .*panda_hand"):
        robot_task_scenarios("panda", "nosuch", 1)
    with pytest.raises(InputError, match="--task needs a URDF robot"):
        robot_task_scenarios("mdpr", "tool0", 1)
