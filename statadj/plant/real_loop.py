"""The real loop: the QP scheme, or a replayed plan, driving the MDPR's motors through pulses.

[`closed_loop`][statadj.plant.real_loop.closed_loop] solves the scheme's QP (Eqs. 13–14) at the
measured θ every h and sends its motion as pulses, so the scheme corrects what the motors did not
do; [`open_loop`][statadj.plant.real_loop.open_loop] sends a plan's pulses
([`motor_schedule`][statadj.plant.motor.motor_schedule]) whatever the motors do. Each returns a
[`LoopRun`][statadj.plant.real_loop.LoopRun]. See docs/guide/real-loop.md and docs/theory.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from statadj.model.paper import KAPPA, LAM, TAU, H
from statadj.model.robot import Robot
from statadj.plant.motor import (
    MotorModel,
    Motors,
    PulseRounder,
    as_mdpr,
    motor_position,
    motor_schedule,
)
from statadj.qp.check import solve_timed
from statadj.qp.presets import acceptance, check_preset
from statadj.runs.trajectory import Trajectory
from statadj.scheme.adjustment import Scheme
from statadj.solvers import make_solver
from statadj.validation import run_length, vector, within

__all__ = ["LoopRun", "closed_loop", "open_loop"]


@dataclass(frozen=True)
class LoopRun:
    """One run of the motors.

    Attributes
    ----------
    trajectory : Trajectory
        The true motion: θ_k the joints' true angles, θ̇_k = (θ_{k+1} − θ_k)/h; ``lower``/``upper``
        are the bounds the driver commanded within (the QP's, or the plan's); ``params`` adds
        ``driver`` and the [`MotorModel`][statadj.plant.motor.MotorModel]'s fields.
    measured : ndarray, shape (N+1, n)
        What the encoders read at each t_k, rad.
    commanded : ndarray, shape (N, n)
        The real-valued pulses the driver asked for per sample (Eqs. 23–24 over the sample).
    sent : ndarray, shape (N, n)
        Pulses sent per sample (whole numbers unless ``integer_pulses=False``).
    executed : ndarray, shape (N, n)
        Pulses the motors executed (fewer when pulses were missed or a motor stalled).
    """

    trajectory: Trajectory
    measured: np.ndarray
    commanded: np.ndarray
    sent: np.ndarray
    executed: np.ndarray


def _record(t, theta, lower, upper, theta_d, params, iterations=None, solve_time=None):
    """The true motion θ (N+1, n) as a Trajectory, θ̇_k = (θ_{k+1} − θ_k)/h."""
    n_steps = t.size - 1
    h = t[1] - t[0]
    return Trajectory(
        t,
        theta,
        np.diff(theta, axis=0) / h,
        lower,
        upper,
        np.zeros(n_steps, dtype=np.int64) if iterations is None else iterations,
        np.zeros(n_steps) if solve_time is None else solve_time,
        theta_d,
        params,
    )


def closed_loop(
    theta0,
    theta_d,
    motor: MotorModel | None = None,
    *,
    lam: float = LAM,
    tau: float = TAU,
    kappa: float = KAPPA,
    h: float = H,
    solver: str = "e47",
    preset: str = "default",
    duration: float | None = None,
    robot: Robot | None = None,
) -> LoopRun:
    """Drive the motors with the QP scheme, closed loop on the measured θ.

    At t_k: θ_meas = the encoders' reading; x_k = the optimum of ``Scheme.qp(t_k, θ_meas)``
    (validated by [`statadj.qp.check.solve_checked`][statadj.qp.check.solve_checked]); the pulses
    P(θ_meas + h x_k) − P(θ_meas) ([`statadj.plant.motor`][statadj.plant.motor]) are rounded with
    the remainders carried and sent. With ``MotorModel(integer_pulses=False)`` (every imperfection
    off) the motors execute θ_meas + h x_k to rounding error, and the run is
    [`statadj.simulate`][statadj.runs.simulate.simulate]'s.

    Parameters
    ----------
    theta0, theta_d : array_like, shape (n,)
        The motors' true start and the target, rad; both inside the joint limits.
    motor : MotorModel, optional
        The plant's imperfections; default ``MotorModel()`` (integer pulses only).
    lam, tau, kappa, h : float
        The scheme's λ (1/s), τ (s), κ (1/s, κh ≤ 1) and the sampling gap h (s), as in
        [`statadj.simulate`][statadj.runs.simulate.simulate].
    solver, preset : str
        Registry name and accuracy preset of the QP solver.
    duration : float, optional
        Run time T, s (a multiple of h); default τ.
    robot : MDPR, optional
        Defaults to [`MDPR`][statadj.model.robot.MDPR].

    Returns
    -------
    LoopRun
        ``trajectory.params`` has ``driver="closed loop"``, ``lam``, ``tau``, ``kappa``, ``h``,
        ``solver``, ``duration`` and the motor model's fields.

    Raises
    ------
    InputError
        A bad argument.
    SolverError
        The solver failed at a step.
    """
    robot = as_mdpr(robot)
    motor = MotorModel() if motor is None else motor
    theta0 = vector("theta0", theta0, robot.n)
    within("theta0", theta0, robot.theta_lo, robot.theta_hi, " rad")
    scheme = Scheme(robot, theta_d, lam=lam, kappa=kappa, tau=tau, ramp=True)
    h, duration, n_steps = run_length(h, duration, scheme.kappa, scheme.tau)
    qp_solver = make_solver(solver, preset=check_preset(preset))
    eps = acceptance(qp_solver.preset)
    qp_solver.reset()
    plant = Motors(motor, theta0, h, robot)
    rounder = PulseRounder(robot.n, motor.integer_pulses)

    n = robot.n
    t = np.arange(n_steps + 1) * h
    theta = np.empty((n_steps + 1, n))
    measured = np.empty((n_steps + 1, n))
    commanded = np.empty((n_steps, n))
    sent = np.empty((n_steps, n))
    executed = np.empty((n_steps, n))
    lower = np.empty((n_steps, n))
    upper = np.empty((n_steps, n))
    iterations = np.empty(n_steps, dtype=np.int64)
    solve_time = np.empty(n_steps)
    for k in range(n_steps):
        theta[k] = plant.theta
        measured[k] = plant.measure()
        qp = scheme.qp(t[k], measured[k])
        result, solve_time[k] = solve_timed(qp_solver, qp, eps=eps, step=k)
        target = measured[k] + h * result.x
        commanded[k] = motor_position(target, robot) - motor_position(measured[k], robot)
        sent[k] = rounder(commanded[k])
        executed[k] = plant.drive(sent[k], t[k])
        lower[k], upper[k] = qp.lower, qp.upper
        iterations[k] = result.iterations
    theta[-1] = plant.theta
    measured[-1] = plant.measure()
    params = {
        "driver": "closed loop",
        "lam": scheme.lam,
        "tau": scheme.tau,
        "kappa": scheme.kappa,
        "h": h,
        "solver": qp_solver.name,
        "duration": duration,
        **vars(motor),
    }
    traj = _record(t, theta, lower, upper, scheme.theta_d.copy(), params, iterations, solve_time)
    return LoopRun(traj, measured, commanded, sent, executed)


def open_loop(plan: Trajectory, motor: MotorModel | None = None, robot: Robot | None = None):
    """Replay a plan's pulses ([`motor_schedule`][statadj.plant.motor.motor_schedule]) open loop,
    from its θ(0).

    The measurements are recorded but never used. With ``integer_pulses=False`` the plan's exact
    real-valued pulses P(θ_{k+1}) − P(θ_k) are sent instead of the rounded schedule.

    Parameters
    ----------
    plan : Trajectory
        Any run of [`statadj.simulate`][statadj.runs.simulate.simulate] or of a planner in
        [`statadj.baselines`][statadj.baselines].
    motor : MotorModel, optional
        The plant's imperfections; default ``MotorModel()`` (integer pulses only).
    robot : MDPR, optional
        Defaults to [`MDPR`][statadj.model.robot.MDPR].

    Returns
    -------
    LoopRun
        ``trajectory.params`` has ``driver="open loop"``, ``planner`` (the plan's planner or
        solver), ``h``, ``duration`` and the motor model's fields; ``lower``/``upper`` are the
        plan's.
    """
    robot = as_mdpr(robot)
    motor = MotorModel() if motor is None else motor
    commanded = np.diff(motor_position(plan.theta, robot), axis=0)
    if motor.integer_pulses:
        sent = motor_schedule(plan, robot).counts.astype(np.float64)
    else:
        sent = commanded
    h = float(plan.t[1] - plan.t[0])
    plant = Motors(motor, plan.theta[0], h, robot)
    theta = np.empty_like(plan.theta)
    measured = np.empty_like(plan.theta)
    executed = np.empty_like(sent)
    for k in range(sent.shape[0]):
        theta[k] = plant.theta
        measured[k] = plant.measure()
        executed[k] = plant.drive(sent[k], plan.t[k])
    theta[-1] = plant.theta
    measured[-1] = plant.measure()
    params = {
        "driver": "open loop",
        "planner": plan.params.get("planner", plan.params.get("solver", "")),
        "h": h,
        "duration": float(plan.t[-1]),
        **vars(motor),
    }
    traj = _record(
        plan.t.copy(), theta, plan.lower.copy(), plan.upper.copy(), plan.theta_d.copy(), params
    )
    return LoopRun(traj, measured, commanded, sent, executed)
