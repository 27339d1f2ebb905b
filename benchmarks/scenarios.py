"""Benchmark scenarios, in families, each ranked on its own.

``paper`` (the paper's runs and seeded random MDPR pairs, W = I), ``weighted`` (the paper's runs
with W = M(θ)), ``conditioned`` (Situation 2 with a constant SPD W of cond(W) = 1e1 … 1e6),
``urdf`` (the Panda and the UR5 with W = M(θ)) and ``task`` (their tool frames driven to
reachable targets by the task-space QP, :mod:`benchmarks.task_family`). A scenario carries its
robot as a ``--robot`` spec and its W as data, so that it pickles to the benchmark's worker
processes. ``python -m benchmarks --robot`` (:mod:`benchmarks.one_robot`) draws one arm's pairs
as the urdf family does (:func:`pair_scenarios`), or takes the one given
(:func:`given_scenario`); its family is the robot.
"""

from __future__ import annotations

import functools
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

import statadj
from statadj import MDPR, InputError, Robot
from statadj.model.paper import LAM, RUNS, TAU
from statadj.model.urdf import URDFRobot
from statadj.qp.problem import BoundQP
from statadj.runs.options import robot_from_spec
from statadj.scheme.weight import CONSTANT, IDENTITY, INERTIA, STATE
from statadj.solvers.exact import exact_solution


class ScenarioScheme(Protocol):
    """What a scenario that is not the paper's joint-space adjustment hands its run to: a task
    target (:class:`benchmarks.task_family.TaskTarget`) or a recorded sequence
    (:class:`benchmarks.recorded.RecordedSequence`). Those modules build scenarios, so this one
    names them only through this protocol (no import cycle)."""

    def simulate(self, scenario: Scenario, solver, n_steps: int, h: float, engine: str): ...

    def recorded_qps(self, scenario: Scenario, traj) -> list[BoundQP]: ...

    def exact_velocities(self, scenario: Scenario, traj) -> np.ndarray: ...

    def final_errors(self, traj) -> dict: ...


__all__ = [
    "Scenario",
    "FAMILIES",
    "FAMILY_DESCRIPTIONS",
    "ordered_families",
    "family_description",
    "CONDITION_NUMBERS",
    "URDF_ROBOTS",
    "paper_scenarios",
    "random_scenarios",
    "weighted_scenarios",
    "conditioned_scenarios",
    "urdf_scenarios",
    "load_robot",
    "robot_label",
    "pair_scenarios",
    "given_scenario",
    "conditioned_weight",
    "ACCURACY_SCENARIO",
]

#: The scenario whose |θ(t) − θd| curves bench_accuracy.png draws (Situation 2 of Table III).
ACCURACY_SCENARIO = "situation-2"

#: The families, in the order bench.md ranks them, each with its line in bench.md.
FAMILY_DESCRIPTIONS = {
    "paper": "the paper's runs and random MDPR pairs, W = I (every QP is a clip)",
    "weighted": "the paper's runs with W = M(θ), the MDPR's joint-space inertia",
    "conditioned": "Situation 2 with a constant SPD W, cond(W) = 1e1 … 1e6 (seeded)",
    "urdf": "the Panda and the UR5 (example-robot-data) with W = M(θ), seeded start/goal pairs",
    "task": "the Panda's and the UR5's tool frames driven to seeded reachable targets: the"
    " task-space QP of differential IK, W = JᵀJ + μI, z = −JᵀK e (benchmarks.task_family)",
}
FAMILIES = tuple(FAMILY_DESCRIPTIONS)


def ordered_families(families) -> list[str]:
    """``families`` in bench.md's order: those of FAMILIES first, then any other (a robot of
    ``--robot``, whose family is its name) by name."""
    return [f for f in FAMILIES if f in families] + sorted(set(families) - set(FAMILIES))


def family_description(family: str) -> str:
    """The family's line in bench.md; a ``--robot`` report's family is its robot (with
    ``-task-<frame>`` for ``--task``), a ``--sequence`` report's ``sequence-<stem>``."""
    if family.startswith("sequence-"):
        return (
            f"the recorded bound-QP sequence `{family.removeprefix('sequence-')}` of"
            " `python -m benchmarks --sequence`, replayed in order"
        )
    if "-task-" in family:
        return (
            "the task-space QP of differential IK (W = JᵀJ + μI, z = −JᵀK e) on the arm's frame"
            " of `python -m benchmarks --robot … --task`, driven to seeded reachable targets"
        )
    return FAMILY_DESCRIPTIONS.get(
        family,
        f"the robot `{family}` of `python -m benchmarks --robot`, its start/goal pairs in the"
        " middle 80 % of each joint's range (or the one given)",
    )


#: cond(W) of the conditioned family's constant weights.
CONDITION_NUMBERS = (1e1, 1e2, 1e3, 1e4, 1e5, 1e6)

#: Steps of the scenarios beyond the paper family: the first 2 s of each run (the start of the
#: ramp and the steps where the bounds bind, where W matters), so that ``make bench`` stays within
#: 10 minutes.
BEYOND_PAPER_STEPS = 200

#: The urdf family's robots (``--robot`` specs).
URDF_ROBOTS = ("panda", "ur5")


@functools.cache
def load_robot(spec: str, lock: tuple[str, ...] = ()) -> Robot:
    """One robot per spec and locked joints, per process: loading a URDF is done once.

    ``lock``'s joints are held at the middle of their ranges (:meth:`URDFRobot.locked`).
    """
    robot = robot_from_spec(spec)
    if not lock:
        return robot
    if not isinstance(robot, URDFRobot):
        raise InputError(f"--lock needs a URDF robot (panda, ur5, urdf:PATH), not {spec!r}")
    return robot.locked(lock)


@dataclass(frozen=True)
class Scenario:
    """One adjustment task: θ(0) → θd with λ (1/s), τ (s), the ramp on or off, a robot and a W.

    ``robot`` is a ``--robot`` spec (:func:`statadj.runs.options.robot_from_spec`), ``lock`` the
    joints of it held at mid-range (:meth:`~statadj.model.urdf.URDFRobot.locked`); ``weight`` is
    None (W = I), ``"inertia"`` (W = M(θ)) or a constant SPD W as a tuple of rows; ``cond`` is
    cond(W) for the conditioned family (else None); ``steps`` caps the run's steps (else τ/h).
    ``scheme`` is what poses the QPs when it is not the paper's joint-space scheme (None): a
    :class:`~benchmarks.task_family.TaskTarget` (the task family) or a
    :class:`~benchmarks.recorded.RecordedSequence` (``--sequence``); the methods below hand
    such a scenario to it.
    """

    name: str
    theta0: tuple[float, ...]
    theta_d: tuple[float, ...]
    lam: float
    tau: float
    ramp: bool
    family: str = "paper"
    robot: str = "mdpr"
    weight: str | tuple[tuple[float, ...], ...] | None = None
    cond: float | None = None
    steps: int | None = None
    lock: tuple[str, ...] = ()
    scheme: ScenarioScheme | None = None

    @property
    def engine(self) -> bool:
        """Whether the compiled engine can run it (:data:`~benchmarks.bench_entries.E47_ENGINE`):
        the joint-space scheme's scenarios only."""
        return self.scheme is None

    def make_robot(self) -> Robot:
        """The scenario's robot (cached per process)."""
        return load_robot(self.robot, self.lock)

    @property
    def weight_kind(self) -> str:
        """The kind of W, as :mod:`statadj.scheme.weight` names it: identity, inertia, constant
        (state for a scenario of another scheme: its W changes every step)."""
        if self.scheme is not None:
            return STATE
        if self.weight is None:
            return IDENTITY
        return INERTIA if self.weight == "inertia" else CONSTANT

    def weight_spec(self):
        """``weight=`` for simulate(): None, ``"inertia"`` or an (n, n) array."""
        if self.weight is None or isinstance(self.weight, str):
            return self.weight
        return np.array(self.weight)

    def weights(self, theta: np.ndarray) -> np.ndarray:
        """W at each state of θ (m, n): shape (m, n, n)."""
        n = theta.shape[1]
        if self.weight is None:
            return np.broadcast_to(np.eye(n), (theta.shape[0], n, n))
        if self.weight == "inertia":
            return self.make_robot().inertia(theta)
        return np.broadcast_to(np.array(self.weight), (theta.shape[0], n, n))

    def recorded_qps(self, traj: statadj.Trajectory) -> list[BoundQP]:
        """The QPs a run of this task posed, step by step: W_k, z_k = λW_k(θk − θd), the box.

        W as the scheme passes it: one array for every step when W is I or constant (a native
        adapter sets up once for it), M(θk) per step for W = M(θ). For W = I the QPs are the
        run's bit for bit; for W ≠ I, equal up to the rounding of W and of W(θk − θd).
        """
        if self.scheme is not None:
            return self.scheme.recorded_qps(self, traj)
        theta = traj.theta[:-1]
        d = theta - traj.theta_d
        if self.weight == "inertia":
            Ws = self.weights(theta)
            z = self.lam * np.einsum("kij,kj->ki", Ws, d)
        else:
            W = np.eye(traj.n) if self.weight is None else np.array(self.weight)
            z = self.lam * (d if self.weight is None else d @ W.T)
            Ws = [W] * theta.shape[0]
        return [BoundQP(Ws[k], z[k], traj.lower[k], traj.upper[k]) for k in range(z.shape[0])]

    def exact_velocities(self, traj: statadj.Trajectory) -> np.ndarray:
        """x*_k of every step's QP (:meth:`recorded_qps`), rad/s.

        The clip of −z_k for W = I; the exact oracle (:mod:`statadj.solvers.exact`) for any other W.
        """
        if self.scheme is not None:
            return self.scheme.exact_velocities(self, traj)
        if self.weight is None:
            theta = traj.theta[:-1]
            return np.clip(-self.lam * (theta - traj.theta_d), traj.lower, traj.upper)
        return np.array([exact_solution(qp) for qp in self.recorded_qps(traj)])

    def simulate(self, solver, n_steps: int, h: float, engine: str = "auto") -> statadj.Trajectory:
        """Run this task for ``n_steps`` steps of ``h`` s with ``solver`` (a name or a Solver).

        ``engine`` as :func:`statadj.simulate`'s: ``"auto"`` runs E47 in the compiled engine,
        ``"stepwise"`` runs any solver step by step through ``Solver.solve``.
        """
        if self.scheme is not None:
            return self.scheme.simulate(self, solver, n_steps, h, engine)
        weight = {} if self.weight is None else {"weight": self.weight_spec()}
        return statadj.simulate(
            self.theta0,
            self.theta_d,
            lam=self.lam,
            tau=self.tau,
            ramp=self.ramp,
            solver=solver,
            duration=n_steps * h,
            h=h,
            robot=self.make_robot(),
            engine=engine,
            **weight,
        )

    def final_errors(self, traj) -> dict:
        """``final_error`` (max |θ − θd| at the end, rad) and its time (s) of a run; a scenario of
        another scheme says its own (a task run's pose errors, a replay's none)."""
        if self.scheme is not None:
            return self.scheme.final_errors(traj)
        return {
            "final_error": float(traj.final_error.max()),
            "final_error_time_s": float(traj.t[-1]),
        }

    def joint_violation(self, traj) -> float | None:
        """How far θ ever left the joint limits, rad (None: a replay has no θ)."""
        if self.scheme is not None and not hasattr(traj, "theta"):
            return None
        robot = self.make_robot()
        return float(
            max(0.0, np.max(robot.theta_lo - traj.theta), np.max(traj.theta - robot.theta_hi))
        )

    def n_steps(self, h: float, max_steps: int | None) -> int:
        """Steps of the run: τ/h, capped at the scenario's ``steps`` and at ``max_steps``."""
        caps = [c for c in (self.steps, max_steps) if c is not None]
        return min([round(self.tau / h), *caps])


def paper_scenarios() -> list[Scenario]:
    """The runs the paper reports (:data:`~.paper.RUNS`): Figs. 2–3, Table III, Sec. 5."""
    return [
        Scenario(name, tuple(r.theta0), tuple(r.theta_d), r.lam, r.tau, r.ramp)
        for name, r in RUNS.items()
    ]


def random_scenarios(count: int, seed: int = 0) -> list[Scenario]:
    """``count`` start/goal pairs drawn uniformly inside the MDPR joint limits; λ = 1, τ = 10 s."""
    robot = MDPR()
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        theta0, theta_d = robot.random_states(rng, 2)
        out.append(
            Scenario(f"random-{seed}-{i:03d}", tuple(theta0), tuple(theta_d), LAM, TAU, True)
        )
    return out


def weighted_scenarios() -> list[Scenario]:
    """The paper's runs with W = M(θ), the MDPR's joint-space inertia: ``inertia-<paper name>``."""
    return [
        Scenario(
            f"inertia-{s.name}",
            s.theta0,
            s.theta_d,
            s.lam,
            s.tau,
            s.ramp,
            "weighted",
            weight="inertia",
            steps=BEYOND_PAPER_STEPS,
        )
        for s in paper_scenarios()
    ]


def conditioned_weight(n: int, cond: float, rng: np.random.Generator) -> np.ndarray:
    """A random SPD (n, n) W with cond(W) = ``cond``: Q diag(σ) Qᵀ, Q Haar-orthogonal.

    σ is log-spaced on [1/√cond, √cond], so that its geometric mean is 1, as for W = I (scaling
    W scales the objective only, not the optimum).
    """
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    q = q * np.sign(np.diag(r))  # the sign fix that makes Q Haar-distributed
    half = 0.5 * np.log10(cond)
    w = (q * np.logspace(-half, half, n)) @ q.T
    return (w + w.T) / 2


def conditioned_scenarios(seed: int = 0) -> list[Scenario]:
    """Situation 2 (λ = 1, τ = 10 s, ramp) with a constant W of each cond in CONDITION_NUMBERS."""
    rng = np.random.default_rng([seed, 12])
    run = RUNS[ACCURACY_SCENARIO]
    out = []
    for cond in CONDITION_NUMBERS:
        W = conditioned_weight(MDPR().n, cond, rng)
        out.append(
            Scenario(
                f"cond-{cond:.0e}".replace("+0", ""),
                tuple(run.theta0),
                tuple(run.theta_d),
                run.lam,
                run.tau,
                run.ramp,
                "conditioned",
                weight=tuple(map(tuple, W)),
                cond=cond,
                steps=BEYOND_PAPER_STEPS,
            )
        )
    return out


def robot_label(spec: str) -> str:
    """The short name of a ``--robot`` spec: ``mdpr``, ``panda``, ``ur5``, or a URDF's file stem."""
    return Path(spec.removeprefix("urdf:")).stem if spec.startswith("urdf:") else spec


def _stream(spec: str) -> int:
    """The seed stream of a robot's pairs: the urdf family's robots keep their index (the pairs
    bench.csv holds), any other robot its name's CRC (the same pairs from any path to it)."""
    if spec in URDF_ROBOTS:
        return URDF_ROBOTS.index(spec)
    return zlib.crc32(robot_label(spec).encode())


def pair_scenarios(
    spec: str,
    count: int,
    seed: int = 0,
    *,
    family: str = "urdf",
    weight: str | None,
    steps: int = BEYOND_PAPER_STEPS,
    lock: tuple[str, ...] = (),
) -> list[Scenario]:
    """``count`` seeded start/goal pairs of the robot ``spec``: ``<label>-<seed>-<i>``; λ = 1,
    τ = 10 s, ramp, at most ``steps`` steps, W = M(θ) (``weight="inertia"``) or I (None): the
    caller's choice, no default.

    θ(0) and θd are drawn uniformly in the middle 80 % of each joint's range, so that the start is
    not pressed against a limit; ``lock``'s joints are held at mid-range first. Needs the
    ``robots`` extra for a URDF robot (InputError otherwise).
    """
    robot = load_robot(spec, lock)
    rng = np.random.default_rng([seed, _stream(spec)])
    margin = 0.1 * (robot.theta_hi - robot.theta_lo)
    out = []
    for i in range(count):
        theta0, theta_d = rng.uniform(
            robot.theta_lo + margin, robot.theta_hi - margin, size=(2, robot.n)
        )
        name = f"{robot_label(spec)}-{seed}-{i:03d}"
        out.append(_robot_scenario(name, spec, theta0, theta_d, family, weight, steps, lock))
    return out


def given_scenario(
    spec: str,
    theta0,
    theta_d,
    *,
    family: str,
    weight: str | None,
    steps: int,
    lock: tuple[str, ...] = (),
) -> Scenario:
    """The one task θ(0) → θd of the robot ``spec``, named ``<label>-pair-<CRC of the angles>``
    (another pair is another scenario of bench.csv); otherwise as :func:`pair_scenarios`'s."""
    theta0, theta_d = tuple(map(float, theta0)), tuple(map(float, theta_d))
    crc = zlib.crc32(repr((theta0, theta_d)).encode())
    name = f"{robot_label(spec)}-pair-{crc:08x}"
    return _robot_scenario(name, spec, theta0, theta_d, family, weight, steps, lock)


def _robot_scenario(name, spec, theta0, theta_d, family, weight, steps, lock) -> Scenario:
    return Scenario(
        name,
        tuple(map(float, theta0)),
        tuple(map(float, theta_d)),
        LAM,
        TAU,
        True,
        family,
        robot=spec,
        weight=weight,
        steps=steps,
        lock=tuple(lock),
    )


def urdf_scenarios(count: int = 2, seed: int = 0) -> list[Scenario]:
    """``count`` start/goal pairs per robot of URDF_ROBOTS (:func:`pair_scenarios`), W = M(θ):
    the family's choice (what it measures is a real arm's inertia-weighted QP), not a default."""
    return [s for spec in URDF_ROBOTS for s in pair_scenarios(spec, count, seed, weight="inertia")]
