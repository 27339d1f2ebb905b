"""One adjustment: [`simulate`][statadj.runs.simulate.simulate], the m = 1 case of the engine, or
any solver step by step.

Both report the engine's guarantees ([`statadj.engine.GUARANTEES`][statadj.engine.state.GUARANTEES])
in ``Trajectory.summary``: the solver loop accounts each step with the engine's own
[`account`][statadj.engine.kernels.account].
"""

from __future__ import annotations

import numpy as np

from statadj import engine
from statadj.engine import ENGINES, Engine, guard, state
from statadj.engine.kernels import account
from statadj.exceptions import InputError
from statadj.model.paper import KAPPA, LAM, TAU, H
from statadj.model.robot import MDPR, Robot
from statadj.qp.check import solve_timed
from statadj.qp.presets import acceptance, check_preset
from statadj.qp.problem import EngineSettings, Solver
from statadj.runs.posed import PosedQPs, QPKeeper
from statadj.runs.trajectory import Trajectory
from statadj.scheme.adjustment import Scheme
from statadj.solvers import make_solver
from statadj.validation import (
    flag,
    one_of,
    robot_or_mdpr,
    run_length,
    vector,
    within,
)

__all__ = ["simulate"]

#: The robot of ``robot=None``: built once rather than at every call (building it is a
#: measurable part of a short run), and never handed out, so never changed.
_MDPR = MDPR()


def simulate(
    theta0,
    theta_d,
    *,
    lam: float = LAM,
    tau: float = TAU,
    kappa: float = KAPPA,
    h: float = H,
    ramp: bool = True,
    solver: str | Solver = "e47",
    preset: str = "default",
    robot: Robot | None = None,
    duration: float | None = None,
    weight=None,
    engine: Engine = "auto",
    record_qps: bool = False,
) -> Trajectory:
    """Adjust the robot from θ(0) to θd by solving the scheme's QP every h seconds.

    Parameters
    ----------
    theta0, theta_d : array_like, shape (n,)
        Initial and desired configurations, rad; both inside the joint limits.
    lam : float
        Convergence rate λ > 0, 1/s (Eq. 1).
    tau : float
        Task duration τ > 0 of the ramp, s (Eq. 14).
    kappa : float
        κ > 0 of Eq. (10), 1/s, with κh ≤ 1 so that a step never crosses a joint limit.
    h : float
        Sampling gap, s (the paper's 0.01 s).
    ramp : bool
        Impose the zero-initial-velocity ramp (Eqs. 13–14); else Eqs. (11)–(12).
    solver : str or Solver
        A registry name (see ``statadj.available_solvers()``) or a solver instance.
    preset : str
        Accuracy preset (``statadj.qp.presets.PRESETS``): ``default``, ``high``, ``mid``, ``low``. A
        name is built with it, ``make_solver(solver, preset=preset)``. An instance keeps the
        settings it was built with: ``preset`` must then be ``"default"`` or the instance's own
        ``preset``. Every step's answer is validated against the instance's preset
        (``statadj.qp.check``).
    robot : Robot, optional
        Defaults to [`MDPR`][statadj.model.robot.MDPR].
    duration : float, optional
        Simulated time T, s; defaults to τ. Must be a whole multiple of h.
    weight : None, str, array_like or callable
        W of Eq. (11), with z = λW(θ − θd): None (the identity, as in the paper), an (n, n)
        symmetric positive-definite array, a callable θ ↦ W(θ), or ``"inertia"`` (the robot's
        joint-space inertia M(θ)).
    engine : {"auto", "compiled", "stepwise"}
        How the run is executed, for a solver the engine can run (one whose
        [engine_settings][statadj.qp.problem.Solver.engine_settings] are not None: E47).
        ``"auto"`` (default): the whole time loop in compiled code when the robot's limits and
        W can be compiled (the MDPR, constant limits, a robot with ``compiled_limits``), else a
        compiled step with the limits evaluated in Python; ``"compiled"``: insist on the
        compiled loop; ``"stepwise"``: step by step through the common
        [Solver][statadj.qp.problem.Solver] interface, as every other solver runs.
    record_qps : bool
        Keep every step's QP on ``Trajectory.qps`` ([PosedQPs][statadj.runs.posed.PosedQPs]):
        bit for bit what the solver was handed (through the common interface) or what the
        compiled engine's E47 kernel solved, W stored once when it is the same at every step.
        Off by default: a run then records nothing more than its trajectory.

    Returns
    -------
    Trajectory
        The run, its samples and its guarantees ([Trajectory][statadj.runs.trajectory.Trajectory]).

    Raises
    ------
    InputError
        A bad argument; the message says which and what is allowed.
    SolverError
        The solver failed at a step: it raised, did not converge, or returned an answer that fails
        the independent validation of ``statadj.qp.check``.
    """
    robot = _MDPR if robot is None else robot_or_mdpr(robot)
    theta0 = vector("theta0", theta0, robot.n)
    within("theta0", theta0, robot.theta_lo, robot.theta_hi, " rad")
    if np.ndim(theta_d) != 1:
        raise InputError(f"theta_d must have shape ({robot.n},), got shape {np.shape(theta_d)}")
    scheme = Scheme(robot, theta_d, lam=lam, kappa=kappa, tau=tau, ramp=ramp, weight=weight)
    h, duration, n_steps = run_length(h, duration, scheme.kappa, scheme.tau)
    qp_solver = solver_for(solver, preset)
    eps = acceptance(qp_solver.preset)
    engine = one_of("engine", engine, ENGINES)
    record_qps = flag("record_qps", record_qps)
    settings = qp_solver.engine_settings()
    params = {
        "lam": scheme.lam,
        "tau": scheme.tau,
        "kappa": scheme.kappa,
        "h": h,
        "ramp": scheme.ramp,
        "solver": qp_solver.name,
        "preset": qp_solver.preset,
        "duration": duration,
        "weight": scheme.weight.kind,
    }
    if settings is not None and engine != "stepwise":
        return _engine_run(
            scheme, theta0, n_steps, h, qp_solver.name, settings, eps, engine, params, record_qps
        )
    if engine == "compiled":
        raise InputError(
            f"engine='compiled' runs a solver the engine can run (E47), not {qp_solver.name!r}; "
            "pass engine='auto'"
        )
    qp_rows = (1 + robot.n * (scheme.weight.matrix is None)) * record_qps
    guard(1, robot.n, np.array([n_steps]), h, record=True, qp_rows=qp_rows)
    return _solver_loop(scheme, theta0, n_steps, h, qp_solver, eps, params, record_qps)


def solver_for(solver: str | Solver, preset: str, start: str | None = None) -> Solver:
    """The solver a run uses: ``make_solver(solver, preset=preset, start=start)`` for a registry
    name; an instance as it is, when ``preset`` is ``"default"`` or its own and no ``start`` is
    asked (its settings are its own). [`InputError`][statadj.exceptions.InputError] otherwise."""
    preset = check_preset(preset)
    if isinstance(solver, str):
        return make_solver(solver, preset=preset, start=start)
    if not isinstance(solver, Solver):
        raise InputError(f"solver must be a registry name or a Solver, got {solver!r}")
    if preset not in ("default", solver.preset):
        raise InputError(
            f"solver {solver.name!r} was built with preset {solver.preset!r}, not {preset!r}: "
            f"build it with make_solver({solver.name!r}, preset={preset!r}), or pass its name"
        )
    if start is not None:
        raise InputError(
            f"solver {solver.name!r} is an instance, whose start is its own: build it with "
            f"make_solver({solver.name!r}, start={start!r}), or pass its name"
        )
    return solver


def _engine_run(
    scheme,
    theta0,
    n_steps,
    h,
    name: str,
    settings: EngineSettings,
    eps,
    path: Engine,
    params,
    record_qps: bool,
) -> Trajectory:
    """The solver ``name`` in the engine ([run][statadj.engine.run.run]), m = 1, with its
    settings (and its QPs, ``record_qps``); failures raised as a step would."""
    run = engine.run(
        scheme,
        theta0[None, :],
        np.array([n_steps]),
        h=h,
        tol=settings.tol,
        max_iter=settings.max_iter,
        eps=eps,
        warm=settings.warm,
        record_qps=record_qps,
        engine=path,
    )
    engine.raise_failure(run, scheme, name, eps, batch=False)
    t = np.arange(n_steps + 1) * h
    # The compiled loop has no clock per step: each step gets an equal share of the run's time
    # (Trajectory.solve_time says so).
    solve_time = np.full(n_steps, run.wall_time / n_steps)
    params["engine"] = "compiled" if run.compiled else "per-step limits"
    lower, upper = run.lower[0], run.upper[0]
    qps = None
    if record_qps:
        qps = PosedQPs(run.W if run.W.ndim == 2 else run.W[0], run.z[0], lower, upper)
    return Trajectory(
        t,
        run.theta[0],
        run.theta_dot[0],
        lower,
        upper,
        run.iteration_record[0],
        solve_time,
        scheme.theta_d.copy(),
        params,
        summary=_guarantees(run.summary[0]),
        qps=qps,
    )


def _guarantees(row: np.void) -> dict:
    """A summary row's [`GUARANTEES`][statadj.engine.state.GUARANTEES] as Python numbers, by
    name."""
    return {name: row[name].item() for name in state.GUARANTEES}


def _solver_loop(
    scheme, theta0, n_steps, h, qp_solver: Solver, eps, params, record_qps: bool
) -> Trajectory:
    """Any solver through the common interface, one validated solve per step (each step's QP
    kept too, ``record_qps``: [`QPKeeper`][statadj.runs.posed.QPKeeper]).

    Each step is accounted as the engine does ([`account`][statadj.engine.kernels.account]); its
    ``solve_time`` is the outside clock ([`solve_timed`][statadj.qp.check.solve_timed]: around
    ``qp_solver.solve(qp)`` alone, the same boundary for every solver), never the solver's report.
    """
    qp_solver.reset()
    robot = scheme.robot
    n = robot.n
    box = np.stack((robot.theta_lo, robot.theta_hi))
    buf = np.zeros((len(state.BUFFERS), n))
    summary = state.summary(theta0[None], scheme.theta_d[None])
    t = np.arange(n_steps + 1) * h
    theta = np.empty((n_steps + 1, n))
    theta_dot = np.empty((n_steps, n))
    lower = np.empty((n_steps, n))
    upper = np.empty((n_steps, n))
    iterations = np.empty(n_steps, dtype=np.int64)
    solve_time = np.empty(n_steps)
    keep = QPKeeper(scheme.weight.matrix, n_steps, n) if record_qps else None
    theta[0] = theta0
    for k in range(n_steps):
        qp, dlo, dhi = scheme.posed(t[k], theta[k])
        if keep is not None:
            keep.keep(k, qp)
        # The outside clock: perf_counter around qp_solver.solve alone, for every solver alike.
        result, solve_time[k] = solve_timed(qp_solver, qp, eps=eps, step=k)
        theta_dot[k] = result.x
        lower[k] = qp.lower
        upper[k] = qp.upper
        iterations[k] = result.iterations
        buf[state.DLO], buf[state.DHI] = dlo, dhi
        buf[state.LO], buf[state.HI] = qp.lower, qp.upper
        theta[k + 1] = theta[k]
        x = np.ascontiguousarray(result.x, dtype=np.float64)
        account(k, h, x, int(result.iterations), box, buf, theta[k + 1], scheme.theta_d, summary, 0)
    params["engine"] = "solver loop"
    return Trajectory(
        t,
        theta,
        theta_dot,
        lower,
        upper,
        iterations,
        solve_time,
        scheme.theta_d.copy(),
        params,
        summary=_guarantees(summary[0]),
        qps=None if keep is None else keep.posed(lower, upper),
    )
