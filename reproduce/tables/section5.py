"""Section 5's experiment (λ = 1, τ = 10 s, Fig. 8): its final errors, whether the paper's E47
floor explains its joint 1, and its pulse schedule (Eqs. 23–24)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from reproduce.floor import TOLERANCES, FloorMatch, match_joint_2
from reproduce.runs import SITUATION_1, SITUATION_2, SITUATION_3, Runs
from statadj import MDPR, pulse_schedule
from statadj.model import paper


class ExperimentEntry(NamedTuple):
    """Joint ``joint``'s |e(τ)| in Section 5: the paper's, statadj's, and from Section 4's θ(0)."""

    joint: int
    paper: float
    statadj: float
    from_theta0: float

    @property
    def difference(self) -> float:
        """statadj − paper, rad."""
        return self.statadj - self.paper


@dataclass(frozen=True)
class Experiment:
    """Section 5's final errors (λ = 1, τ = 10 s), from its printed θ(0) and from Section 4's.

    ``agreement_3_6``: the largest relative difference of joints 3–6; ``differences_3_6``: their
    smallest and largest |difference|, rad; ``from_theta0_shift``: the mean |difference| of joints
    3–6 from Section 4's θ(0); ``joint_2_move``: how far joint 2 would then move, rad;
    ``joint_1_moved``: |θ1(0) − θd1|; ``situation_2_joint_1``: the paper's Situation 2 joint 1
    against statadj's plus the floor, relative.
    """

    rows: list[ExperimentEntry]
    agreement_3_6: float
    differences_3_6: tuple[float, float]
    from_theta0_shift: float
    joint_2_move: float
    joint_1_moved: float
    situation_2_joint_1: float

    @property
    def joint_1_relative(self) -> float:
        """|difference / paper| of joint 1."""
        return abs(self.rows[0].difference / self.rows[0].paper)


def experiment(runs: Runs) -> Experiment:
    """Section 5's final errors: θd = [1.135, 0.349, π/12, …], λ = 1, τ = 10 s."""
    ours = runs.experiment.final_error
    alt = runs.experiment_theta0.final_error
    printed = paper.ERRORS_EXPERIMENT
    rows = [ExperimentEntry(i + 1, printed[i], ours[i], alt[i]) for i in range(len(printed))]
    d, d_alt = ours - printed, alt - printed
    s2p = paper.TABLE_III[SITUATION_2][0]
    situation_2_joint_1 = (
        abs(runs.ramp[SITUATION_2].final_error[0] + paper.TABLE_III[SITUATION_1][0] - s2p) / s2p
    )
    return Experiment(
        rows=rows,
        agreement_3_6=np.abs(d[2:] / printed[2:]).max(),
        differences_3_6=(np.abs(d[2:]).min(), np.abs(d[2:]).max()),
        from_theta0_shift=np.abs(d_alt[2:]).mean(),
        joint_2_move=abs(paper.THETA0[1] - paper.THETA_D_EXPERIMENT[1]),
        joint_1_moved=abs(paper.THETA0_EXPERIMENT[0] - paper.THETA_D_EXPERIMENT[0]),
        situation_2_joint_1=situation_2_joint_1,
    )


class FloorEntry(NamedTuple):
    """Joint ``joint``'s |e(τ)|: the paper's, statadj's, and each cold-started E47's (rad)."""

    joint: int
    paper: float
    statadj: float
    cold: tuple[float, ...]

    @property
    def difference(self) -> float:
        """statadj − paper, rad."""
        return self.statadj - self.paper


@dataclass(frozen=True)
class SolverFloor:
    """Whether the paper's E47 floor explains the experiment's joint-1 difference (Eqs. 18–21).

    ``floor``: the paper's joint-2 error in the experiment; ``gap``: its joint 1's excess over
    statadj's; ``left``: what the floor leaves of it (``gap − floor``). ``situation_3_excess``:
    the paper's Situation 3 joint 1 over statadj's. ``shift``: each cold E47's joint-1 change of
    the experiment; ``situation_1_ratio``: its Situation 1 joint 1 over joint 2.
    """

    matches: list[FloorMatch]
    experiment: list[FloorEntry]
    situation_1: list[FloorEntry]
    floor: float
    gap: float
    left: float
    situation_3_excess: float
    situation_3_floor: float
    tolerances: np.ndarray
    shift: list[float]
    situation_1_ratio: list[float]

    @property
    def paper_joint_1(self) -> float:
        """The paper's joint-1 error in the experiment, rad."""
        return self.experiment[0].paper

    @property
    def left_percent(self) -> float:
        """``left`` in percent of the paper's joint-1 error."""
        return 100 * self.left / self.paper_joint_1

    @property
    def gap_percent(self) -> float:
        """``gap`` in percent of the paper's joint-1 error."""
        return 100 * self.gap / self.paper_joint_1

    @property
    def explained_percent(self) -> float:
        """The floor in percent of ``gap``: how much of joint 1's difference it can explain."""
        return 100 * self.floor / self.gap


def solver_floor(runs: Runs) -> SolverFloor:
    """Whether the paper's E47 stopping floor explains the experiment's joint-1 difference."""
    ours = runs.experiment.final_error
    printed = paper.ERRORS_EXPERIMENT
    matches = match_joint_2()
    s1p, s1 = paper.TABLE_III[SITUATION_1], runs.ramp[SITUATION_1].final_error
    s3p, s3 = paper.TABLE_III[SITUATION_3], runs.ramp[SITUATION_3].final_error
    floor = printed[1]
    gap = printed[0] - ours[0]
    return SolverFloor(
        matches=matches,
        experiment=[
            FloorEntry(i + 1, printed[i], ours[i], tuple(m.experiment[i] for m in matches))
            for i in range(len(printed))
        ],
        situation_1=[
            FloorEntry(i + 1, s1p[i], s1[i], tuple(m.situation_1[i] for m in matches))
            for i in (0, 1)
        ],
        floor=floor,
        gap=gap,
        left=gap - floor,
        situation_3_excess=s3p[0] - s3[0],
        situation_3_floor=s3p[1],
        tolerances=TOLERANCES,
        shift=[m.experiment[0] - ours[0] for m in matches],
        situation_1_ratio=[m.situation_1[0] / m.situation_1[1] for m in matches],
    )


class PulseEntry(NamedTuple):
    """Motor ``motor`` in the experiment: net pulses sent, its exact travel (pulses), peak PPS."""

    motor: int
    sent: int
    travel: float
    peak: float

    @property
    def difference(self) -> float:
        """sent − travel, pulses."""
        return self.sent - self.travel


def pulses(runs: Runs) -> list[PulseEntry]:
    """The pulse schedule of the experiment (Eqs. 23–24, Fig. 8) against the exact motor travel.

    The servo turns γΔθ1/2π; a stepping motor 2π/(step angle / subdivision) pulses per turn times
    its push rod's length change over s (the rod √(a² + b² + 2ab sin θ)).
    """
    traj = runs.experiment
    robot = MDPR()
    schedule = pulse_schedule(traj, robot)
    rod = np.sqrt(robot.a**2 + robot.b**2 + 2 * robot.a * robot.b * np.sin(traj.theta[[0, -1], 1:]))
    travel = np.r_[
        robot.GAMMA * (traj.theta[-1, 0] - traj.theta[0, 0]) / (2 * np.pi),
        2 * np.pi / (robot.STEP_ANGLE / robot.SUBDIVISION) * np.diff(rod, axis=0)[0] / robot.S,
    ]
    peak = np.abs(robot.pulse_rates(traj.theta[:-1], traj.theta_dot)).max(axis=0)
    return [PulseEntry(i + 1, schedule.total[i], travel[i], peak[i]) for i in range(traj.n)]
