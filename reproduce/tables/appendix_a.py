"""Appendix A: θ̇min+ (Eq. 16 at θ = 0), t_inc, and the trapezoid of Eq. (25) against the QP."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from reproduce.runs import SITUATION_2, Runs
from reproduce.tables.entries import Entry
from statadj import MDPR
from statadj.baselines import dtheta_min_plus, trapezoid
from statadj.model import paper
from statadj.model.paper import TAU_TRAPEZOID


@dataclass(frozen=True)
class DthetaMin:
    """Appendix A's θ̇min+ (Eq. 16 at θ = 0) and t_1inc from the printed θ̇min+ (unrounded).

    ``t_1inc_eq16``: t_1inc with statadj's own θ̇min+1 = 25π/24; ``t_1inc_rounded``: it rounded to
    h as statadj's trapezoid uses it, s.
    """

    rows: list[Entry]
    t_1inc: Entry
    t_1inc_eq16: float
    t_1inc_rounded: float


def t_inc(dtheta_min: np.ndarray, tau: float = TAU_TRAPEZOID) -> np.ndarray:
    """Appendix A's acceleration time t_inc = √(|θd − θ(0)| τ / (12 θ̇min+)) per joint, s."""
    return np.sqrt(np.abs(paper.THETA_D - paper.THETA0) * tau / (12 * dtheta_min))


def dtheta_min(runs: Runs) -> DthetaMin:
    """Appendix A's θ̇min+ and t_1inc."""
    ours = dtheta_min_plus(MDPR())
    printed = paper.DTHETA_MIN_PLUS
    exact = trapezoid(
        paper.THETA0, paper.THETA_D, tau=TAU_TRAPEZOID, dtheta_min=printed, round_t_inc=False
    )
    return DthetaMin(
        rows=[Entry(f"θ̇min{i + 1}+ (rad/s)", printed[i], ours[i]) for i in range(len(ours))],
        t_1inc=Entry("t_1inc (s), printed θ̇min+", paper.T1_INC, exact.params["t_inc"][0]),
        t_1inc_eq16=t_inc(ours)[0],
        t_1inc_rounded=runs.trapezoid_eq16.params["t_inc"][0],
    )


class TrapezoidEntry(NamedTuple):
    """Joint ``joint`` of Appendix A's trapezoid: t_inc (s), θ(τ) and |e(τ)| (rad), paper, ours."""

    joint: int
    t_inc: float
    t_inc_rounded: float
    state_paper: float
    state: float
    error_paper: float
    error: float

    @property
    def state_difference(self) -> float:
        """θ(τ) statadj − paper, rad."""
        return self.state - self.state_paper

    @property
    def error_difference(self) -> float:
        """|e(τ)| statadj − paper, rad."""
        return self.error - self.error_paper


@dataclass(frozen=True)
class Trapezoid:
    """Appendix A's trapezoid (Eq. 25, τ = 10 s) and the two sources of its open-loop error.

    ``state_max``, ``error_max``: the largest |difference| of θ(τ) and |e(τ)|; ``error_relative``:
    the largest relative one. Joint 1's error with Eq. (25) integrated exactly with the rounded
    t_inc is ``exact_rounded``, sampled without the rounding ``sampled_unrounded``, rad.
    ``largest`` and ``qp``: the largest final error of the trapezoid and of Situation 2's QP run;
    ``eq16_joint_1``: joint 1's final error with statadj's θ̇min+.
    """

    rows: list[TrapezoidEntry]
    state_max: float
    error_max: float
    error_relative: float
    exact_rounded: float
    sampled_unrounded: float
    largest: float
    qp: float
    eq16_joint_1: float

    @property
    def ratio(self) -> float:
        """The trapezoid's largest final error over the QP scheme's."""
        return self.largest / self.qp


def trapezoid_table(runs: Runs) -> Trapezoid:
    """Appendix A's trapezoid: t_inc, the final state and the final errors."""
    traj = runs.trapezoid
    exact_t = t_inc(paper.DTHETA_MIN_PLUS)
    t_r = np.array(traj.params["t_inc"])
    state, error = traj.theta[-1], traj.final_error
    rows = [
        TrapezoidEntry(
            k + 1,
            exact_t[k],
            t_r[k],
            paper.TRAPEZOID_FINAL_STATE[k],
            state[k],
            paper.TRAPEZOID_ERRORS[k],
            error[k],
        )
        for k in range(traj.n)
    ]
    # Two sources of the open-loop error, for joint 1: the rounding of t_inc, and the sampling.
    slope = 4 * paper.DTHETA_MIN_PLUS / TAU_TRAPEZOID
    moved_eq25 = 3 * slope * t_r**2  # Eq. (25) integrated exactly with the rounded t_inc
    distance = abs(paper.THETA_D - paper.THETA0)
    h = traj.params["h"]
    off = paper.TRAPEZOID_ERRORS > 0
    return Trapezoid(
        rows=rows,
        state_max=np.abs(state - paper.TRAPEZOID_FINAL_STATE).max(),
        error_max=np.abs(error - paper.TRAPEZOID_ERRORS).max(),
        error_relative=np.abs(error[off] / paper.TRAPEZOID_ERRORS[off] - 1).max(),
        exact_rounded=abs(distance - moved_eq25)[0],
        sampled_unrounded=abs(distance[0] - slope[0] * exact_t[0] * (3 * exact_t[0] - h)),
        largest=error.max(),
        qp=runs.ramp[SITUATION_2].final_error.max(),
        eq16_joint_1=runs.trapezoid_eq16.final_error[0],
    )
