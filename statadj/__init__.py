"""statadj: QP-based state adjustment of redundant robot manipulators.

>>> import statadj
>>> traj = statadj.simulate(statadj.THETA0, statadj.THETA_D, lam=1.0, tau=10.0, solver="e47")
>>> traj.final_error.max() < 1e-4
True
"""

import logging

from statadj.baselines import dtheta_min_plus, ruckig_profile, toppra_profile, trapezoid
from statadj.exceptions import (
    DependencyError,
    InputError,
    MissingDependencyError,
    SolverError,
    SolverNotInstalledError,
    StatadjError,
    UnknownSolverError,
)
from statadj.io.export import QPSequence, qp_sequence
from statadj.io.sequence import read_sequences
from statadj.model.inertia import planar_inertia
from statadj.model.paper import THETA0, THETA_D
from statadj.model.robot import MDPR, Robot
from statadj.model.urdf import URDFRobot, named_robot
from statadj.plant.motor import MotorModel, motor_schedule
from statadj.plant.pulses import PulseSchedule, pulse_schedule
from statadj.plant.real_loop import LoopRun, closed_loop, open_loop
from statadj.qp.check import solve_checked
from statadj.qp.presets import PRESETS
from statadj.qp.problem import BoundQP, QPResult, Solver, Status
from statadj.runs.batch import BatchResult, BatchSummary, simulate_batch
from statadj.runs.metrics import MotionMetrics, motion_metrics
from statadj.runs.options import SolveOptions
from statadj.runs.sequence_run import SequenceRun, solve_sequence
from statadj.runs.simulate import simulate
from statadj.runs.task_run import TaskTrajectory, simulate_task
from statadj.runs.trajectory import Trajectory
from statadj.scheme.adjustment import Scheme
from statadj.scheme.task import TaskScheme
from statadj.solvers import (
    SolverSpec,
    available_solvers,
    make_solver,
    register,
    solver_spec,
    solver_specs,
)
from statadj.solvers.e47 import E47Solver
from statadj.sweep.run import SweepResult, sweep
from statadj.sweep.store import read_sweep

__version__ = "0.1.0"

# A library logs and lets the application choose the handlers (the CLI prints its own lines).
logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "BatchResult",
    "BatchSummary",
    "BoundQP",
    "DependencyError",
    "E47Solver",
    "InputError",
    "LoopRun",
    "MDPR",
    "MissingDependencyError",
    "MotionMetrics",
    "MotorModel",
    "PRESETS",
    "PulseSchedule",
    "QPResult",
    "QPSequence",
    "Robot",
    "Scheme",
    "SequenceRun",
    "SolveOptions",
    "Solver",
    "SolverError",
    "SolverNotInstalledError",
    "SolverSpec",
    "StatadjError",
    "SweepResult",
    "Status",
    "THETA0",
    "THETA_D",
    "TaskScheme",
    "TaskTrajectory",
    "Trajectory",
    "URDFRobot",
    "UnknownSolverError",
    "available_solvers",
    "closed_loop",
    "dtheta_min_plus",
    "make_solver",
    "motion_metrics",
    "motor_schedule",
    "open_loop",
    "named_robot",
    "planar_inertia",
    "pulse_schedule",
    "qp_sequence",
    "read_sweep",
    "read_sequences",
    "register",
    "ruckig_profile",
    "simulate",
    "simulate_batch",
    "simulate_task",
    "solve_checked",
    "solve_sequence",
    "solver_spec",
    "solver_specs",
    "sweep",
    "toppra_profile",
    "trapezoid",
]
