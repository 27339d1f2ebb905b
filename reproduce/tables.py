"""The report's tables as numbers: the paper's printed values, statadj's, and what explains the gap.

Each function takes the :class:`~reproduce.runs.Runs` and returns one record: its rows (the paper's
value, statadj's and their difference) and the numbers the report's sentences quote.
:mod:`reproduce.sections` writes them as Markdown.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from reproduce.floor import TOLERANCES, FloorMatch, match_joint_2
from reproduce.runs import (
    FIG_2,
    FIG_3,
    SITUATION_1,
    SITUATION_2,
    SITUATION_3,
    Runs,
)
from statadj import MDPR, pulse_schedule
from statadj.baselines import dtheta_min_plus, trapezoid
from statadj.model import paper
from statadj.model.paper import TAU_TRAPEZOID
from statadj.runs.metrics import settle_time
from statadj.solvers.e47 import DEFAULT_TOL as E47_TOL

#: The joints of Section 4's examples that Table II's late rows are checked on: (joint, t in s).
LATE_EXAMPLES = ((3, 6), (4, 10))
#: Tolerances of the settle times (rad); the paper's "converge ... within" is set against the last.
SETTLE_TOLERANCES = (1e-2, 1e-3, 1e-4)
#: Joints 4–6, whose θ̇(0) at λ = 2 the paper gives by Eq. (6) and clamped by Eq. (16).
CLAMPED_JOINTS = (4, 5, 6)


class Entry(NamedTuple):
    """One quantity: the paper's printed value (None where it prints none) and statadj's."""

    label: str
    paper: float | None
    statadj: float

    @property
    def difference(self) -> float | None:
        """statadj − paper, or None without a printed value."""
        return None if self.paper is None else self.statadj - self.paper


class JointEntry(NamedTuple):
    """Joint ``joint``'s value at ``key`` (a time in s, or a situation's number), paper and ours."""

    key: float
    joint: int
    paper: float
    statadj: float

    @property
    def difference(self) -> float:
        """statadj − paper."""
        return self.statadj - self.paper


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
