"""Section 4.2 with the ramp (Eqs. 13–14, Figs. 5–7): Table III, settle times, peak speed."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from reproduce.runs import SITUATION_1, SITUATION_2, SITUATION_3, Runs
from reproduce.tables.entries import Entry, JointEntry
from statadj.model import paper
from statadj.runs.metrics import settle_time
from statadj.solvers.e47 import DEFAULT_TOL as E47_TOL

#: Tolerances of the settle times (rad); the paper's "converge ... within" is set against the last.
SETTLE_TOLERANCES = (1e-2, 1e-3, 1e-4)


@dataclass(frozen=True)
class TableIII:
    """Table III (with the ramp, Eqs. 13–14): |e_i(τ)| of Situations 1–3, keyed by their number.

    ``floor_paper`` is the paper's Situation 1, its E47's stopping floor: statadj's Situation 2
    plus or minus it gives the paper's within ``floor_fit``. ``situation_3_ratio`` is the paper's
    joint-2 floor in Situation 1 over that in Situation 3 (λ = 2), about 2 since λ|e| ≈ ε.
    """

    rows: list[JointEntry]
    situation_2_agreement: float
    floor_paper: np.ndarray
    floor_fit: float
    e47_tol: float
    situation_1_max: float
    situation_3_joint_2_paper: float
    situation_3_ratio: float
    situation_3_max: float


def table_iii(runs: Runs) -> TableIII:
    """Table III: the final errors of Situations 1–3 (with the ramp)."""
    rows = [
        JointEntry(n, i + 1, paper.TABLE_III[key][i], runs.ramp[key].final_error[i])
        for n, key in enumerate(paper.TABLE_III, start=1)
        for i in range(len(paper.TABLE_III[key]))
    ]
    s1 = paper.TABLE_III[SITUATION_1]
    s2p, s2 = paper.TABLE_III[SITUATION_2], runs.ramp[SITUATION_2].final_error
    s3p = paper.TABLE_III[SITUATION_3]
    moving = np.flatnonzero(paper.THETA0 != paper.THETA_D)
    floor_fit = np.min(
        np.abs(np.abs(s2[moving, None] + [[-1, 1]] * s1[moving, None]) - s2p[moving, None]),
        axis=1,
    ).max()
    return TableIII(
        rows=rows,
        situation_2_agreement=np.abs(s2[moving] / s2p[moving] - 1).max(),
        floor_paper=s1,
        floor_fit=floor_fit,
        e47_tol=E47_TOL,
        situation_1_max=runs.ramp[SITUATION_1].final_error.max(),
        situation_3_joint_2_paper=s3p[1],
        situation_3_ratio=s1[1] / s3p[1],
        situation_3_max=runs.ramp[SITUATION_3].final_error.max(),
    )


class SettleEntry(NamedTuple):
    """A situation's settle time at ``tol`` (s), and the paper's "converge ... within" or None."""

    situation: int
    tol: float
    paper: float | None
    statadj: float

    @property
    def difference(self) -> float | None:
        """statadj − paper, s, or None without a printed value."""
        return None if self.paper is None else self.statadj - self.paper


@dataclass(frozen=True)
class Settling:
    """Settle times of Situations 2–3 (:func:`~.metrics.settle_time`), Situation 2's peak.

    ``at_paper_time``: situation → max_i |θ_i − θd_i| at the paper's time, rad. ``peak`` is
    max |θ̇| of Situation 2 (joint ``peak_joint`` at ``peak_t``, s) against the paper's "about".
    """

    rows: list[SettleEntry]
    peak: Entry
    peak_joint: int
    peak_t: float
    situation_2_final: float
    at_paper_time: dict[int, float]

    @property
    def peak_relative(self) -> float:
        """|statadj / paper − 1| of the peak speed."""
        return abs(self.peak.statadj / self.peak.paper - 1)

    def settle(self, situation: int, tol: float) -> float:
        """statadj's settle time of Situation ``situation`` at ``tol``, s."""
        return next(r.statadj for r in self.rows if (r.situation, r.tol) == (situation, tol))


def settling(runs: Runs) -> Settling:
    """The settle times of Situations 2–3 and the peak joint speed of Situation 2 (Section 4.2)."""
    situations = {2: SITUATION_2, 3: SITUATION_3}
    rows = [
        SettleEntry(
            n,
            tol,
            paper.SETTLE_TIME[key] if tol == SETTLE_TOLERANCES[-1] else None,
            settle_time(runs.ramp[key], tol),
        )
        for n, key in situations.items()
        for tol in SETTLE_TOLERANCES
    ]
    s2 = runs.ramp[SITUATION_2]
    speed = np.abs(s2.theta_dot)
    k, j = np.unravel_index(speed.argmax(), speed.shape)
    at_paper_time = {
        n: runs.ramp[key].error[runs.ramp[key].index(paper.SETTLE_TIME[key])].max()
        for n, key in situations.items()
    }
    return Settling(
        rows=rows,
        peak=Entry("2: max |θ̇| (rad/s)", paper.MAX_SPEED_SITUATION_2, speed.max()),
        peak_joint=int(j) + 1,
        peak_t=s2.t[k],
        situation_2_final=s2.final_error.max(),
        at_paper_time=at_paper_time,
    )
