"""``python -m benchmarks --robot SPEC``: the whole matrix on one arm, in a folder of its own.

The arm is a ``--robot`` spec (:func:`statadj.runs.options.robot_from_spec`), some of its joints
optionally held at mid-range (``--lock``); its scenarios are seeded start/goal pairs in the middle
of each joint's range (:func:`~benchmarks.scenarios.pair_scenarios`) or the one pair given, and
its family is the robot. Its bench.csv and bench.md go to ``OUT/robots/<folder>/``
(:func:`robot_folder`, a name that identifies the arm: two URDF files of one stem get two
folders), beside the default report, which they leave alone.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
from pathlib import Path

import numpy as np

from benchmarks.scenarios import (
    BEYOND_PAPER_STEPS,
    Scenario,
    given_scenario,
    load_robot,
    pair_scenarios,
    robot_label,
)
from benchmarks.task_family import robot_task_scenarios
from statadj.engine.resources import MAX_STEPS
from statadj.exceptions import InputError
from statadj.model.robot import Robot
from statadj.runs.options import ROBOT_SPECS, WEIGHT_SPECS, joint_vector, weight_from_spec

__all__ = [
    "DEFAULT_PAIRS",
    "DEFAULT_STEPS",
    "MAX_PAIRS",
    "ROBOT_OPTIONS",
    "add_arguments",
    "DEFAULT_WEIGHT",
    "arm_digest",
    "joint_names",
    "robot_folder",
    "robot_scenarios",
]

#: Start/goal pairs, and steps per run, unless ``--pairs`` / ``--steps`` say otherwise.
DEFAULT_PAIRS = 2
DEFAULT_STEPS = BEYOND_PAPER_STEPS
#: Most ``--pairs``: each pair is a scenario that every solver runs at every preset.
MAX_PAIRS = 1000
#: ``--weight``'s default for every robot: the identity, the library's default W
#: (docs/guide/robots.md, *One default W for every robot*, says why).
DEFAULT_WEIGHT = "identity"
#: The options that only ``--robot`` takes (argparse dests, None when not given).
ROBOT_OPTIONS = ("lock", "weight", "pairs", "steps", "theta0", "theta_d", "task")


def add_arguments(p: argparse.ArgumentParser, *, count) -> None:
    """``--robot`` and the options only it takes (:data:`ROBOT_OPTIONS`, None when not given);
    ``count(low, high)`` is ``python -m benchmarks``'s parser of a bounded count."""
    g = p.add_argument_group(
        "one robot", "the whole matrix on one arm, into OUT/robots/NAME/ (the default report stays)"
    )
    g.add_argument("--robot", metavar="SPEC", help=f"the arm: {ROBOT_SPECS}")
    g.add_argument(
        "--lock",
        type=joint_names,
        metavar="JOINT,...",
        help="joints of --robot held at mid-range (a comma in a joint's name written \\,)",
    )
    g.add_argument(
        "--weight",
        choices=list(WEIGHT_SPECS),
        help=f"W of the QP: identity or inertia, M(theta) (default {DEFAULT_WEIGHT}, as statadj's)",
    )
    g.add_argument(
        "--pairs",
        type=count(1, MAX_PAIRS),
        metavar="N",
        help=f"seeded start/goal pairs mid-range of each joint ({DEFAULT_PAIRS}; at most"
        f" {MAX_PAIRS})",
    )
    g.add_argument(
        "--steps",
        type=count(1, MAX_STEPS),
        metavar="N",
        help=f"steps of each run ({DEFAULT_STEPS}; at most {MAX_STEPS:.0e})",
    )
    g.add_argument(
        "--theta0", type=joint_vector, metavar="V,...", help="the one start, rad (with --theta-d)"
    )
    g.add_argument("--theta-d", type=joint_vector, metavar="V,...", help="its goal, rad")
    g.add_argument(
        "--task",
        metavar="FRAME",
        help="the task-space QP instead (differential IK: W = JᵀJ + μI, z = −JᵀK e): FRAME of"
        " the arm driven to --pairs seeded reachable targets (benchmarks.task_family)",
    )


def joint_names(text: str) -> list[str]:
    """``--lock``'s joints: comma-separated, a comma inside a joint's name written ``\\,`` (a
    URDF joint may be named ``wrist,1``); ArgumentTypeError if no name is given."""
    names = [t.replace("\\,", ",").strip() for t in re.split(r"(?<!\\),", text)]
    names = [t for t in names if t]
    if not names:
        raise argparse.ArgumentTypeError("is empty; give one or more comma-separated joint names")
    return names


def _weight(args: argparse.Namespace) -> str:
    return args.weight or DEFAULT_WEIGHT


def robot_folder(args: argparse.Namespace) -> str:
    """The folder under ``OUT/robots/`` of a ``--robot`` run, also its family: the robot's label
    (``panda``, ``ur5``, ``mdpr`` or the URDF's stem), ``-lock-<joints>`` when joints are locked,
    then ``-<weight>`` (``identity`` or ``inertia``, always: a folder of a named arm made when its
    default W was M(θ) is no folder of today's default) or, for ``--task``, ``-task-<frame>``,
    each made of letters, digits, ``_`` and ``-`` only (a stem ``..`` is no way out of
    ``OUT/robots/``); for a ``urdf:`` arm, then ``-<digest>`` of :func:`arm_digest`. So a resumed
    run never takes rows of another arm, another W or other locked joints for its own, even of a
    file with the same stem (issue 30)."""
    parts = [robot_label(args.robot)]
    if args.lock:
        parts += ["lock", *args.lock]
    parts += [_weight(args)] if args.task is None else ["task", args.task]
    name = "-".join(re.sub(r"[^\w-]+", "_", part) or "_" for part in parts)
    return f"{name}-{arm_digest(args)}" if args.robot.startswith("urdf:") else name


def arm_digest(args: argparse.Namespace) -> str:
    """12 hex digits of SHA-256 over what makes a ``urdf:`` arm's QPs: its file's bytes, the
    locked joints (exact names, in order) and W. The named robots are known by name."""
    data = Path(args.robot.removeprefix("urdf:")).read_bytes()
    options = {"lock": list(args.lock or ()), "weight": _weight(args)}
    if args.task is not None:  # a task family's QPs are another W and z (the arm's own stay)
        options["task"] = args.task
    options = json.dumps(options)
    return hashlib.sha256(data + b"\0" + options.encode()).hexdigest()[:12]


def robot_scenarios(args: argparse.Namespace) -> list[Scenario]:
    """The scenarios of a ``--robot`` run: ``--pairs`` seeded pairs (``--seed``), or the one of
    ``--theta0``/``--theta-d``; each of ``--steps`` steps at ``--weight``'s W.

    Raises :class:`InputError` in one line: a robot that cannot be loaded, an unknown joint to
    lock, one of ``--theta0``/``--theta-d`` without the other or with ``--pairs``, a vector of
    the wrong length or outside the joint limits.
    """
    lock = tuple(args.lock or ())
    robot = load_robot(args.robot, lock)
    if args.task is not None:
        return _task_scenarios(args, lock)
    common = dict(
        family=robot_folder(args),
        weight=weight_from_spec(_weight(args)),
        steps=args.steps or DEFAULT_STEPS,
        lock=lock,
    )
    given = {"--theta0": args.theta0, "--theta-d": args.theta_d}
    if all(v is None for v in given.values()):
        return pair_scenarios(args.robot, args.pairs or DEFAULT_PAIRS, args.seed, **common)
    missing = [flag for flag, v in given.items() if v is None]
    if missing:
        raise InputError(f"{missing[0]} is needed too: --theta0 and --theta-d go together")
    if args.pairs is not None:
        raise InputError("--pairs draws pairs; --theta0/--theta-d give the one pair: not both")
    for flag, theta in given.items():
        _check_angles(robot, flag, theta)
    return [given_scenario(args.robot, args.theta0, args.theta_d, **common)]


def _check_angles(robot: Robot, flag: str, theta: np.ndarray) -> None:
    """InputError unless ``theta`` has one angle per joint, each inside its limits."""
    names = getattr(robot, "joint_names", None) or [f"θ{i + 1}" for i in range(robot.n)]
    if theta.shape != (robot.n,):
        raise InputError(
            f"{flag} has {theta.size} values; {robot.name} has {robot.n} joints"
            f" ({', '.join(names)})"
        )
    for name, v, lo, hi in zip(names, theta, robot.theta_lo, robot.theta_hi, strict=True):
        if not lo <= v <= hi:
            raise InputError(f"{flag}: joint {name} = {v:g} is outside its limits [{lo:g}, {hi:g}]")


def _task_scenarios(args: argparse.Namespace, lock: tuple[str, ...]) -> list[Scenario]:
    """``--task FRAME``'s scenarios: ``--pairs`` seeded start/target pairs; InputError in one
    line for a frame the arm has not, and for ``--weight`` or ``--theta0``/``--theta-d`` (the task
    poses its own W, and draws its targets)."""
    for flag, given in (("--weight", args.weight), ("--theta0", args.theta0)):
        if given is not None:
            raise InputError(
                f"{flag} is not for --task: the task-space QP's W is JᵀJ + μI and its targets"
                " are drawn (--pairs, --seed)"
            )
    if args.theta_d is not None:
        raise InputError("--theta-d is not for --task: its targets are drawn (--pairs, --seed)")
    return robot_task_scenarios(
        args.robot,
        args.task,
        args.pairs or DEFAULT_PAIRS,
        args.seed,
        family=robot_folder(args),
        steps=args.steps or DEFAULT_STEPS,
        lock=lock,
    )
