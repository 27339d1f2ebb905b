"""One task-space run: [`simulate_task`][statadj.runs.task_run.simulate_task] drives a frame to a
target through any solver.

Every step poses the task-space QP
([`statadj.scheme.task.TaskScheme`][statadj.scheme.task.TaskScheme], Eqs. T2–T3, 10, 14),
solves it through the common [`Solver`][statadj.qp.problem.Solver] interface with every answer
checked ([`statadj.qp.check.solve_checked`][statadj.qp.check.solve_checked]), and integrates θ ← θ +
h·θ̇ (the joint-space
runs' Euler step). The record is a [`TaskTrajectory`][statadj.runs.task_run.TaskTrajectory]: the
joint-space fields of a
[`Trajectory`][statadj.runs.trajectory.Trajectory], and the frame's position (m) and orientation
(rad)
errors at every sample.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from statadj.model.paper import KAPPA, TAU, H
from statadj.model.urdf import URDFRobot
from statadj.qp.check import solve_timed
from statadj.qp.presets import acceptance
from statadj.qp.problem import Solver
from statadj.runs.posed import PosedQPs, QPKeeper
from statadj.runs.simulate import solver_for
from statadj.scheme.task import DAMPING, GAIN, TaskScheme
from statadj.validation import flag, run_length, vector, within

__all__ = ["TaskTrajectory", "simulate_task"]


@dataclass(frozen=True)
class TaskTrajectory:
    """One task-space run of N control steps of length h.

    Attributes
    ----------
    t : ndarray, shape (N+1,)
        Sample times t_k = k h, s.
    theta : ndarray, shape (N+1, n)
        Joint angles θ(t_k), rad.
    theta_dot : ndarray, shape (N, n)
        The QPs' answers θ̇(t_k), rad/s.
    lower, upper : ndarray, shape (N, n)
        The bounds of each step's QP (Eq. 10 ramped by Eq. 14), rad/s.
    iterations : ndarray of int, shape (N,)
        Iterations the solver reported at each step.
    solve_time : ndarray, shape (N,)
        The outside clock of each step's call, s ([`solve_timed`][statadj.qp.check.solve_timed]:
        ``perf_counter`` around ``Solver.solve``, the same boundary for every solver).
    position_error : ndarray, shape (N+1,)
        ‖p* − p(θ(t_k))‖₂, m.
    orientation_error : ndarray, shape (N+1,)
        The angle between the frame's rotation and the target's, rad.
    params : dict
        The run's settings (frame, gain, damping, kappa, tau, h, ramp, solver, preset, …) and
        ``joint_violation``: how far θ ever left its limits, rad (0 when it never did).
    qps : PosedQPs or None
        Each step's QP, W(θ_k) = JᵀJ + μI per step, bit for bit as the solver was handed it
        ([PosedQPs][statadj.runs.posed.PosedQPs]), when the run was asked to keep them
        (``record_qps=True``); else None.
    """

    t: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    iterations: np.ndarray
    solve_time: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    params: dict = field(default_factory=dict)
    qps: PosedQPs | None = None

    @property
    def final_position_error(self) -> float:
        """The frame origin's distance to the target's at t = T, m."""
        return float(self.position_error[-1])

    @property
    def final_orientation_error(self) -> float:
        """The rotation angle left to the target's orientation at t = T, rad."""
        return float(self.orientation_error[-1])


def simulate_task(
    robot: URDFRobot,
    frame: str,
    target,
    theta0,
    *,
    gain: float = GAIN,
    damping: float = DAMPING,
    kappa: float = KAPPA,
    tau: float = TAU,
    h: float = H,
    ramp: bool = True,
    position_only: bool = False,
    posture: float = 0.0,
    theta_posture=None,
    solver: str | Solver = "e47",
    preset: str = "default",
    duration: float | None = None,
    record_qps: bool = False,
) -> TaskTrajectory:
    """Drive ``frame`` of ``robot`` from θ(0) towards ``target`` by the task-space QP every h s.

    Parameters
    ----------
    robot, frame, target, gain, damping, kappa, tau, ramp, position_only, posture, theta_posture
        The scheme's ([`TaskScheme`][statadj.scheme.task.TaskScheme]): K (1/s), μ, κ (1/s), τ (s).
    theta0 : array_like, shape (n,)
        Initial configuration, rad, inside the joint limits.
    h : float
        Sampling gap, s, with κh ≤ 1.
    solver : str or Solver
        A registry name or an instance; ``exact`` and the backends take the non-diagonal W.
    preset : str
        Accuracy preset; every answer is validated against it.
    duration : float, optional
        Simulated time T, s, a whole multiple of h; defaults to τ.
    record_qps : bool
        Keep every step's QP on ``TaskTrajectory.qps``, as the solver was handed it.

    Returns
    -------
    TaskTrajectory

    Raises
    ------
    InputError
        A bad argument; the message says which and what is allowed.
    SolverError
        The solver failed at a step, or its answer failed the check.
    """
    scheme = TaskScheme(
        robot,
        frame,
        target,
        gain=gain,
        damping=damping,
        kappa=kappa,
        tau=tau,
        ramp=ramp,
        position_only=position_only,
        posture=posture,
        theta_posture=theta_posture,
    )
    theta0 = vector("theta0", theta0, robot.n)
    within("theta0", theta0, robot.theta_lo, robot.theta_hi, " rad")
    h, duration, n_steps = run_length(h, duration, scheme.kappa, scheme.tau)
    qp_solver = solver_for(solver, preset)
    record_qps = flag("record_qps", record_qps)
    return _task_loop(scheme, theta0, n_steps, h, duration, qp_solver, record_qps)


def _task_loop(
    scheme: TaskScheme, theta0, n_steps: int, h: float, duration: float, qp_solver, record_qps
) -> TaskTrajectory:
    """The checked solves and Euler steps of [`simulate_task`][statadj.runs.task_run.simulate_task]
    from θ(0) (n,), its arguments checked; each step's QP kept too, ``record_qps``."""
    eps = acceptance(qp_solver.preset)
    robot = scheme.robot
    qp_solver.reset()
    n = robot.n
    keep = QPKeeper(None, n_steps, n) if record_qps else None
    t = np.arange(n_steps + 1) * h
    theta = np.empty((n_steps + 1, n))
    theta_dot = np.empty((n_steps, n))
    lower = np.empty((n_steps, n))
    upper = np.empty((n_steps, n))
    iterations = np.empty(n_steps, dtype=np.int64)
    solve_time = np.empty(n_steps)
    position = np.empty(n_steps + 1)
    orientation = np.empty(n_steps + 1)
    theta[0] = theta0
    for k in range(n_steps):
        qp, err = scheme.posed(t[k], theta[k])
        position[k], orientation[k] = err.position, err.orientation
        if keep is not None:
            keep.keep(k, qp)
        result, solve_time[k] = solve_timed(qp_solver, qp, eps=eps, step=k)
        theta_dot[k] = result.x
        lower[k], upper[k] = qp.lower, qp.upper
        iterations[k] = result.iterations
        theta[k + 1] = theta[k] + h * result.x
    # κh ≤ 1 keeps θ inside its limits (Eq. 10) up to h times the bound violation ε allows.
    outside = np.maximum(robot.theta_lo - theta, theta - robot.theta_hi).max()
    last = scheme.error(theta[-1])
    position[-1], orientation[-1] = last.position, last.orientation
    params = _params(scheme, h, duration, qp_solver, max(0.0, float(outside)))
    qps = None if keep is None else keep.posed(lower, upper)
    samples = (t, theta, theta_dot, lower, upper, iterations, solve_time, position, orientation)
    return TaskTrajectory(*samples, params, qps)


def _params(
    scheme: TaskScheme, h: float, duration: float, qp_solver: Solver, joint_violation: float
) -> dict:
    """The run's ``TaskTrajectory.params``: the scheme's settings, h, T, the solver, its preset
    and ``joint_violation``, how far θ ever left its limits, rad."""
    return {
        "frame": scheme.frame,
        "gain": scheme.gain,
        "damping": scheme.damping,
        "posture": scheme.posture,
        "position_only": scheme.position_only,
        "kappa": scheme.kappa,
        "tau": scheme.tau,
        "h": h,
        "ramp": scheme.ramp,
        "solver": qp_solver.name,
        "preset": qp_solver.preset,
        "duration": duration,
        "engine": "solver loop",
        "joint_violation": joint_violation,
    }
