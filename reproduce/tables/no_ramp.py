"""Section 4.1 without the ramp (Eqs. 11–12, Figs. 2–3): Table II, δ(t) and θ̇(0)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from reproduce.runs import FIG_2, FIG_3, Runs
from reproduce.tables.entries import Entry, JointEntry
from statadj import MDPR
from statadj.model import paper

#: The joints of Section 4's examples that Table II's late rows are checked on: (joint, t in s).
LATE_EXAMPLES = ((3, 6), (4, 10))
#: Joints 4–6, whose θ̇(0) at λ = 2 the paper gives by Eq. (6) and clamped by Eq. (16).
CLAMPED_JOINTS = (4, 5, 6)


class Decay(NamedTuple):
    """θ_i(t) by the exact exponential of Eq. (7), by forward Euler, and as the paper prints it."""

    joint: int
    t: float
    exact: float
    euler: float
    paper: float


@dataclass(frozen=True)
class TableII:
    """Table II (λ = 1, τ = 30 s, no ramp, Eqs. 11–12): θ_i(t) and why they differ.

    ``joint_1_fit`` is the θ1(0) − θd1 that the paper's joint-1 values at ``early_times`` fit
    under Euler's (1 − λh)^(t/h) decay; ``joint_1_printed`` is the one the printed inputs give.
    ``others_max`` is the largest difference of joints 2–6, at ``others_worst`` (joint, t).
    """

    rows: list[JointEntry]
    max_difference: float
    early_times: list[float]
    joint_1_differences: np.ndarray
    joint_1_fit: float
    joint_1_printed: float
    others_max: float
    others_worst: tuple[int, float]
    late: list[Decay]


def table_ii(runs: Runs) -> TableII:
    """Table II: θ(t) at the listed instants, λ = 1, τ = 30 s, no ramp."""
    traj = runs.no_ramp[FIG_2]
    lam, h = FIG_2[0], traj.params["h"]
    d = np.array([traj.at(t) - printed for t, printed in paper.TABLE_II.items()])
    rows = [
        JointEntry(t, i + 1, printed[i], traj.at(t)[i])
        for t, printed in paper.TABLE_II.items()
        for i in range(traj.n)
    ]
    early = [t for t in paper.TABLE_II if t <= 3]
    # θ1(t) − θd1 = (1 − λh)^(t/h) (θ1(0) − θd1) under Euler: fit the paper's displacement.
    fit = np.mean(
        [(paper.TABLE_II[t][0] - paper.THETA_D[0]) / (1 - lam * h) ** round(t / h) for t in early]
    )
    gap = paper.THETA0 - paper.THETA_D
    late = [
        Decay(
            joint,
            t,
            exact=paper.THETA_D[joint - 1] + gap[joint - 1] * np.exp(-lam * t),
            euler=paper.THETA_D[joint - 1] + gap[joint - 1] * (1 - lam * h) ** round(t / h),
            paper=paper.TABLE_II[t][joint - 1],
        )
        for joint, t in LATE_EXAMPLES
    ]
    others = np.abs(d[:, 1:])
    worst_t, worst_j = np.unravel_index(others.argmax(), others.shape)
    return TableII(
        rows=rows,
        max_difference=np.abs(d).max(),
        early_times=early,
        joint_1_differences=d[: len(early), 0],
        joint_1_fit=fit,
        joint_1_printed=gap[0],
        others_max=others.max(),
        others_worst=(int(worst_j) + 2, list(paper.TABLE_II)[worst_t]),
        late=late,
    )


class DeltaEntry(NamedTuple):
    """δ(t) of Eq. (8) in percent: the paper's, statadj's, and exp(−λt) it approximates."""

    t: float
    paper: float
    statadj: float
    exponential: float

    @property
    def difference(self) -> float:
        """statadj − paper, percentage points."""
        return self.statadj - self.paper


@dataclass(frozen=True)
class Delta:
    """δ(t) at Section 4.1's instants; at the first, ``euler_first`` = 100 (1 − λh)^(t/h) % and
    ``exponential_first`` = 100 exp(−λt) %."""

    rows: list[DeltaEntry]
    h: float
    first_t: float
    euler_first: float
    exponential_first: float


def delta(runs: Runs) -> Delta:
    """δ(t) of Eq. (8) at the instants of Section 4.1 against exp(−λt)."""
    traj = runs.no_ramp[FIG_2]
    lam, h = FIG_2[0], traj.params["h"]
    rows = [
        DeltaEntry(t, printed, 100 * traj.delta[traj.index(t)], 100 * np.exp(-lam * t))
        for t, printed in paper.DELTA_PERCENT.items()
    ]
    first = next(iter(paper.DELTA_PERCENT))
    return Delta(
        rows=rows,
        h=h,
        first_t=first,
        euler_first=100 * (1 - lam * h) ** round(first / h),
        exponential_first=100 * np.exp(-lam * first),
    )


@dataclass(frozen=True)
class InitialVelocity:
    """θ̇(0) without the ramp: λ = 1 (Eq. 6), and at λ = 2 clamped at the VJVL of Eq. (16).

    ``clamped``: the λ = 2 run's θ̇4..6(0) equal its upper bounds exactly. Joint 3 is clamped too,
    at ``joint_3_lower`` = θ̇3−(θ(0)), against ``joint_3_eq6`` = −λ(θ3(0) − θd3).
    """

    rows: list[Entry]
    clamped: bool
    joint_3_lower: float
    joint_3_eq6: float


def initial_velocity(runs: Runs) -> InitialVelocity:
    """θ̇(0) for λ = 1 without the ramp, and the VJVL clamping at λ = 2."""
    x1 = runs.no_ramp[FIG_2].theta_dot[0]
    fig3 = runs.no_ramp[FIG_3]
    lam1, lam2 = FIG_2[0], FIG_3[0]
    eq6 = -lam2 * (paper.THETA0 - paper.THETA_D)
    lower, upper = MDPR().velocity_limits(paper.THETA0)
    rows = [
        Entry(f"θ̇{i}(0), λ = {lam1:g}", paper.THETA_DOT0_LAM1[i - 1], x1[i - 1])
        for i in range(1, fig3.n + 1)
    ]
    for j, i in enumerate(CLAMPED_JOINTS):
        rows.append(
            Entry(
                f"−{lam2:g}(θ{i}(0) − θd{i}), Eq. (6), λ = {lam2:g}",
                paper.THETA_DOT0_LAM2_EQ6[j],
                eq6[i - 1],
            )
        )
    for j, i in enumerate(CLAMPED_JOINTS):
        rows.append(Entry(f"θ̇{i}+(θ(0)), Eq. (16)", paper.DTHETA_HI_THETA0[j], upper[i - 1]))
    for j, i in enumerate(CLAMPED_JOINTS):
        rows.append(
            Entry(
                f"θ̇{i}(0) of the λ = {lam2:g} run (clamped)",
                paper.DTHETA_HI_THETA0[j],
                fig3.theta_dot[0, i - 1],
            )
        )
    rows.append(Entry(f"θ̇3(0) of the λ = {lam2:g} run (clamped)", None, fig3.theta_dot[0, 2]))
    return InitialVelocity(
        rows=rows,
        clamped=bool(np.array_equal(fig3.theta_dot[0, 3:], fig3.upper[0, 3:])),
        joint_3_lower=lower[2],
        joint_3_eq6=eq6[2],
    )
