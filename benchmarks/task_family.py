"""The ``task`` family: the task-space QP of differential IK (Eqs. T2–T3) as benchmark scenarios.

Each scenario drives a frame of a URDF arm from a seeded start θ(0) to a seeded reachable target:
the frame's placement at a seeded state θ* (forward kinematics of a random θ within the middle
80 % of each joint's range, as the urdf family draws its pairs), so the target is reached exactly
by some θ inside the limits; θ(0) is drawn near θ* (:data:`START_OFFSET`). Every step poses
:class:`statadj.TaskScheme`'s QP (W(θ) = JᵀJ + μI, z = −JᵀK e, the box of Eq. 10 ramped by
Eq. 14) and the run goes through :func:`statadj.simulate_task`; a :class:`TaskTarget` on
:attr:`Scenario.scheme <benchmarks.scenarios.Scenario.scheme>` is what makes a scenario a task
one. The default matrix
has :data:`DEFAULT_TARGETS` target per arm of :data:`TASK_FRAMES` (``--task-targets``), and
``python -m benchmarks --robot urdf:PATH --task FRAME`` one family of them on any arm.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace

import numpy as np

import statadj
from benchmarks.scenarios import (
    BEYOND_PAPER_STEPS,
    Scenario,
    load_robot,
    posed_qps,
    robot_label,
)
from statadj.exceptions import InputError
from statadj.model.paper import H
from statadj.model.pose import frame_pose
from statadj.qp.problem import BoundQP
from statadj.scheme.task import DAMPING
from statadj.scheme.weight import STATE
from statadj.solvers.exact import exact_solution

__all__ = [
    "TASK_FRAMES",
    "DEFAULT_TARGETS",
    "TASK_GAIN",
    "TASK_TAU",
    "START_OFFSET",
    "TaskTarget",
    "task_scenarios",
    "robot_task_scenarios",
    "check_frame",
]

#: The frame each arm of the default ``task`` family drives (``--robot`` spec: frame).
TASK_FRAMES = {"panda": "panda_hand_tcp", "ur5": "tool0"}
#: Targets per arm in the default matrix: one keeps ``make bench`` within 10 minutes.
DEFAULT_TARGETS = 1
#: K of Eq. (T2), 1/s: the pose error decays as e^(−Kt) once the ramp is up, so that a run of
#: BEYOND_PAPER_STEPS steps (2 s) ends near the target, where the QP's box stops binding.
TASK_GAIN = 5.0
#: Most |θ(0)ᵢ − θ*ᵢ|, rad: a start drawn anywhere in a range of 4π (the UR5's) is often one
#: that differential IK, a local method, drives into a joint limit short of the target; within
#: this of θ* the run reaches it, and the error still moves the frame by tens of cm.
START_OFFSET = 0.5
#: τ of the ramp of Eq. (14), s: short beside the run, so that most steps are the full box.
TASK_TAU = 0.5


@dataclass(frozen=True)
class TaskTarget:
    """What makes a :class:`~benchmarks.scenarios.Scenario` a task-space one (Eqs. T2–T3).

    ``frame`` is driven to ``target``, the (4, 4) homogeneous placement as a tuple of rows (m),
    with gain K (1/s), damping μ and the ramp of Eq. (14) over ``tau`` (s). The scenario's θ(0)
    and ramp flag are the run's, its τ the run's duration (as the harness counts steps, τ/h),
    its λ the same K, its θd the state whose forward kinematics the target is (kept for the
    record: the QP never sees it).
    Its methods are those :class:`~benchmarks.scenarios.Scenario` hands a task scenario to.
    """

    frame: str
    target: tuple[tuple[float, ...], ...]
    gain: float = TASK_GAIN
    damping: float = DAMPING
    tau: float = TASK_TAU

    def scheme(self, scenario: Scenario) -> statadj.TaskScheme:
        """The scenario's :class:`statadj.TaskScheme` (its robot, frame, target, K, μ, τ, ramp)."""
        return statadj.TaskScheme(
            scenario.make_robot(),
            self.frame,
            np.array(self.target),
            gain=self.gain,
            damping=self.damping,
            tau=self.tau,
            ramp=scenario.ramp,
        )

    def simulate(self, scenario: Scenario, solver, n_steps: int, h: float, engine="auto"):
        """:func:`statadj.simulate_task` for ``n_steps`` steps of ``h`` s with ``solver``.

        Runs step by step through ``Solver.solve`` whatever ``engine`` says (the compiled
        engine poses the joint-space QP only; the matrix gives a task scenario no engine row).
        Its ``params["weight"]`` is ``state``: W(θ) changes every step, as E47's kernel is told.
        """
        traj = statadj.simulate_task(
            scenario.make_robot(),
            self.frame,
            np.array(self.target),
            scenario.theta0,
            gain=self.gain,
            damping=self.damping,
            tau=self.tau,
            ramp=scenario.ramp,
            h=h,
            solver=solver,
            duration=n_steps * h,
            record_qps=True,
        )
        return replace(traj, params={**traj.params, "weight": STATE})

    def recorded_qps(self, scenario: Scenario, traj) -> list[BoundQP]:
        """The QPs the run handed its solver, step by step, as the library recorded them
        (``TaskTrajectory.qps``, bit for bit)."""
        return list(posed_qps(traj))

    def exact_velocities(self, scenario: Scenario, traj) -> np.ndarray:
        """x*_k of every step's QP by the exact oracle (W is not diagonal), rad/s."""
        return np.array([exact_solution(qp) for qp in posed_qps(traj)])

    @staticmethod
    def final_errors(traj) -> dict:
        """The run's final pose errors (m, rad); ``final_error`` (|θ − θd|) is blank: the task
        is a pose, not a joint state."""
        return {
            "final_error": None,
            "final_error_time_s": float(traj.t[-1]),
            "final_position_error_m": traj.final_position_error,
            "final_orientation_error_rad": traj.final_orientation_error,
        }


def check_frame(spec: str, frame: str, lock: tuple[str, ...] = ()) -> None:
    """:class:`InputError` in one line, naming the arm's frames, unless ``spec`` has ``frame``."""
    robot = load_robot(spec, lock)
    model = getattr(robot, "model", None)
    if model is None:
        raise InputError(f"--task needs a URDF robot (panda, ur5, urdf:PATH), not {spec!r}")
    if not model.existFrame(frame):
        names = [f.name for f in model.frames if f.name != "universe"]
        raise InputError(
            f"--task: {robot_label(spec)} has no frame {frame!r}; its frames: {', '.join(names)}"
        )


def _stream(spec: str, frame: str) -> int:
    """The seed stream of an arm's targets: its label's and frame's CRC, the same from any path."""
    return zlib.crc32(f"{robot_label(spec)}:{frame}".encode())


def robot_task_scenarios(
    spec: str,
    frame: str,
    count: int,
    seed: int = 0,
    *,
    family: str = "task",
    steps: int = BEYOND_PAPER_STEPS,
    lock: tuple[str, ...] = (),
) -> list[Scenario]:
    """``count`` seeded task scenarios of ``frame`` on ``spec``: ``<label>-task-<seed>-<i>``.

    θ* is drawn uniformly in the middle 80 % of each joint's range (``lock``'s joints held at
    mid-range) and θ(0) within :data:`START_OFFSET` of it per joint (clipped to that middle);
    the target is the frame's placement at θ*, so it is reachable inside the limits.
    K = :data:`TASK_GAIN`, the ramp over :data:`TASK_TAU`, ``steps`` steps of h.
    """
    check_frame(spec, frame, lock)
    robot = load_robot(spec, lock)
    pose = frame_pose(robot, frame)
    rng = np.random.default_rng([seed, _stream(spec, frame)])
    margin = 0.1 * (robot.theta_hi - robot.theta_lo)
    out = []
    for i in range(count):
        lo, hi = robot.theta_lo + margin, robot.theta_hi - margin
        theta_t = rng.uniform(lo, hi)
        theta0 = np.clip(theta_t + rng.uniform(-START_OFFSET, START_OFFSET, robot.n), lo, hi)
        target = tuple(map(tuple, np.array(pose.placement(theta_t).homogeneous)))
        out.append(
            Scenario(
                f"{robot_label(spec)}-task-{seed}-{i:03d}",
                tuple(map(float, theta0)),
                tuple(map(float, theta_t)),
                TASK_GAIN,
                steps * H,
                True,
                family,
                robot=spec,
                steps=steps,
                lock=tuple(lock),
                scheme=TaskTarget(frame, target),
            )
        )
    return out


def task_scenarios(count: int = DEFAULT_TARGETS, seed: int = 0) -> list[Scenario]:
    """The default ``task`` family: ``count`` targets per arm of :data:`TASK_FRAMES`."""
    return [
        s
        for spec, frame in TASK_FRAMES.items()
        for s in robot_task_scenarios(spec, frame, count, seed)
    ]
