"""Arguments shared by the subcommands, and the one-run simulation they describe."""

from __future__ import annotations

import argparse
import inspect

import numpy as np

from statadj.exceptions import InputError
from statadj.model.paper import KAPPA, LAM, TAU, THETA0, THETA_D, H
from statadj.model.robot import MDPR, Robot
from statadj.runs.simulate import simulate
from statadj.runs.trajectory import Trajectory
from statadj.solvers.e47 import DEFAULT_TOL

#: What ``--robot`` accepts, and what ``--weight`` accepts (the name of the W it selects).
ROBOT_SPECS = "mdpr, panda, ur5, iiwa or urdf:PATH"
WEIGHT_SPECS = {"identity": None, "inertia": "inertia"}


def robot_from_spec(text: str) -> Robot:
    """The robot a ``--robot`` value names: ``mdpr``, ``panda``, ``ur5``, ``iiwa``, ``urdf:PATH``.

    Raises :class:`InputError` saying what is allowed, or why the robot cannot be loaded (no
    pinocchio, a model example-robot-data does not ship, a URDF without finite limits).
    """
    from statadj.model.urdf import NAMED_ROBOTS, load_urdf, named_robot

    if text == "mdpr":
        return MDPR()
    if text in NAMED_ROBOTS:
        return named_robot(text)
    if text.startswith("urdf:"):
        path = text[len("urdf:") :]
        if not path:
            raise InputError("--robot urdf:PATH needs a path after 'urdf:'")
        return load_urdf(path)
    raise InputError(f"--robot must be {ROBOT_SPECS}, got {text!r}")


def weight_from_spec(text: str) -> str | None:
    """The ``weight=`` of a ``--weight`` value: None for ``identity`` (W = I), ``"inertia"``."""
    if text not in WEIGHT_SPECS:
        raise InputError(f"--weight must be {' or '.join(WEIGHT_SPECS)}, got {text!r}")
    return WEIGHT_SPECS[text]


def add_command(sub, name: str, doc: str | None, run) -> argparse.ArgumentParser:
    """The subparser of ``statadj NAME``, which calls ``run``, described by its module's ``doc``.

    The docstring's first paragraph, after ``statadj NAME``:, is the command's ``--help`` line
    (its final period dropped), the rest its description: each is written once.
    """
    summary, _, rest = (doc or "").strip().partition("\n\n")
    help_text = " ".join(summary.partition(": ")[2].split()).removesuffix(".")
    p = sub.add_parser(name, help=help_text or None, description=" ".join(rest.split()) or None)
    p.set_defaults(run=run)
    return p


def keywords(function, args: argparse.Namespace, **overrides) -> dict:
    """The options of ``args`` that ``function`` takes, by name, then ``overrides``.

    An option's dest is the name of the parameter it sets, so a subcommand passes its options on
    without naming each twice.
    """
    takes = inspect.signature(function).parameters
    return {**{k: v for k, v in vars(args).items() if k in takes}, **overrides}


def default_of(function, name: str):
    """The default of ``function``'s parameter ``name``: an option's default, defined once."""
    return inspect.signature(function).parameters[name].default


def _argument(parse):
    """``parse`` as an argparse ``type=``: its InputError becomes the one-line message."""

    def convert(text: str):
        try:
            return parse(text)
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = parse.__name__
    return convert


def add_robot_options(parser) -> None:
    """``--robot`` (parsed into a :class:`Robot`) and ``--weight`` (into simulate's ``weight=``)."""
    parser.add_argument(
        "--robot",
        type=_argument(robot_from_spec),
        default="mdpr",
        help=f"the arm: {ROBOT_SPECS} (default mdpr, the paper's)",
    )
    parser.add_argument(
        "--weight",
        type=_argument(weight_from_spec),
        default="identity",
        help="W of the QP: identity (the paper) or inertia, M(theta) (default identity)",
    )


def require_mdpr(robot: Robot, command: str) -> MDPR:
    """``robot`` if it is the MDPR; else an :class:`InputError` naming ``command``."""
    if not isinstance(robot, MDPR):
        raise InputError(
            f"{command} works for the MDPR only (its servo and stepping motors, Eqs. 23-24); "
            f"got --robot {robot.name}"
        )
    return robot


def default_states(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """(θ(0), θd), rad: the paper's for the MDPR, else 30 % and 70 % across each joint's limits."""
    if isinstance(robot, MDPR):
        return THETA0.copy(), THETA_D.copy()
    span = robot.theta_hi - robot.theta_lo
    return robot.theta_lo + 0.3 * span, robot.theta_lo + 0.7 * span


def joint_vector(text: str) -> np.ndarray:
    """Parse ``v1,...,vn`` (rad) into a float array; argparse reports a bad entry in one line."""
    try:
        return np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers such as 0.35,0.35,0.26, got {text!r}"
        ) from None


def add_step_options(parser, *, kappa: bool = True) -> None:
    """κ (unless ``kappa`` is False), h and the ramp switch, with simulate()'s defaults."""
    if kappa:
        parser.add_argument(
            "--kappa", type=float, default=KAPPA, help=f"κ of Eq. (10), 1/s ({KAPPA:g})"
        )
    parser.add_argument("--h", type=float, default=H, help=f"sampling gap, s ({H:g})")
    add_off_switch(parser, "ramp", "drop the zero-initial-velocity ramp (Eqs. 11-12)")


def add_off_switch(parser, name: str, help: str) -> None:
    """``--no-NAME``, which sets ``NAME`` (True unless given) to False."""
    parser.add_argument(f"--no-{name}", dest=name, action="store_false", help=help)


def add_tol_option(parser) -> None:
    """``--tol``, E47's tolerance, with its default."""
    parser.add_argument(
        "--tol", type=float, default=DEFAULT_TOL, help=f"E47 tolerance on ||E||_2 ({DEFAULT_TOL:g})"
    )


def add_preset_option(parser, default: str | None = "default") -> None:
    """``--preset``, with the presets it takes."""
    parser.add_argument(
        "--preset",
        default=default,
        help="accuracy preset: default, high (1e-9), mid (1e-6), low (1e-3) "
        f"(default: {default or 'the one the file records, else default'})",
    )


def add_run_options(parser) -> None:
    """Everything :func:`run_simulation` passes to simulate(), with its defaults."""
    parser.add_argument(
        "--solver", default="e47", help="solver name (default e47; see: statadj solvers)"
    )
    add_preset_option(parser)
    add_task_options(parser)


def add_task_options(parser) -> None:
    """The adjustment task: λ, τ, κ, h, the ramp, θ(0), θd and the duration."""
    parser.add_argument("--lam", type=float, default=LAM, help=f"convergence rate λ, 1/s ({LAM:g})")
    parser.add_argument("--tau", type=float, default=TAU, help=f"task duration τ, s ({TAU:g})")
    add_step_options(parser)
    add_robot_options(parser)
    parser.add_argument(
        "--theta0",
        type=joint_vector,
        default=None,
        help="initial angles v1,...,vn, rad (default: the paper's θ(0) for the MDPR, else 30%% "
        "of the way across each joint's limits)",
    )
    parser.add_argument(
        "--theta-d",
        type=joint_vector,
        default=None,
        help="desired angles v1,...,vn, rad (default: the paper's θd for the MDPR, else 70%%)",
    )
    parser.add_argument("--duration", type=float, default=None, help="simulated time T, s (τ)")


def run_simulation(args) -> Trajectory:
    """simulate() with the options of :func:`add_run_options`."""
    theta0, theta_d = default_states(args.robot)
    return simulate(
        theta0 if args.theta0 is None else args.theta0,
        theta_d if args.theta_d is None else args.theta_d,
        robot=args.robot,
        weight=args.weight,
        lam=args.lam,
        tau=args.tau,
        kappa=args.kappa,
        h=args.h,
        ramp=args.ramp,
        solver=args.solver,
        preset=args.preset,
        duration=args.duration,
    )
