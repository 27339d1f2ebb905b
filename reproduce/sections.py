"""The report's sections in Markdown: each table record of :mod:`reproduce.tables`, written out.

Every function takes one record and returns a ``## `` heading, its table and the sentences that
explain the differences; it formats the record's numbers and computes none.
"""

from __future__ import annotations

from reproduce import tables
from reproduce.runs import FIG_2, FIG_3, SITUATIONS
from statadj.io.render import md_table
from statadj.model import paper
from statadj.model.paper import TAU_TRAPEZOID

DASH = "—"


def section(heading: str, table: list[str], *notes: str) -> str:
    """``## heading``, the table, then one paragraph per note."""
    return "\n\n".join([f"## {heading}", "\n".join(table), *notes])


def table(header: list[str], rows: list[list[str]]) -> list[str]:
    """The report's tables: the first column left-aligned, the others right-aligned."""
    return md_table(header, rows, "l" + "r" * (len(header) - 1))


def cell(text: str) -> str:
    """``text`` in a table cell: a ``|`` escaped."""
    return text.replace("|", "\\|")


def compared(
    entry, paper_spec: str, statadj_spec: str, difference_spec: str, about: bool = False
) -> list[str]:
    """The paper, statadj and difference cells of ``entry``; a dash where the paper prints none.

    ``about``: the paper's value is read off a figure, and shown as ``≈ value``.
    """
    if entry.paper is None:
        return [DASH, format(entry.statadj, statadj_spec), DASH]
    return [
        ("≈ " if about else "") + format(entry.paper, paper_spec),
        format(entry.statadj, statadj_spec),
        format(entry.difference, difference_spec),
    ]


def joined(values, spec: str) -> str:
    """``values`` formatted with ``spec``, joined by commas."""
    return ", ".join(format(v, spec) for v in values)


def table_ii(r: tables.TableII) -> str:
    lam, tau = FIG_2
    rows = [[f"{e.key:g}", f"θ{e.joint}", *compared(e, ".5f", ".6f", "+.1e")] for e in r.rows]
    worst_joint, worst_t = r.others_worst
    a, b = r.late
    return section(
        f"Table II: θ(t) for λ = {lam:g}, τ = {tau:g} s, no ramp (Eqs. 11–12)",
        table(["t (s)", "joint", "paper (rad)", "statadj (rad)", "difference (rad)"], rows),
        f"All {len(r.rows)} entries agree within {r.max_difference:.1e} rad; the paper prints 5 "
        "decimals (±5e-6 rad).",
        f"Joint 1's differences shrink like δ(t) ({joined(r.joint_1_differences, '+.1e')} rad at "
        f"t = {joined(r.early_times, 'g')} s): they are a shift of its displacement, for the "
        f"paper's values fit θ1(0) − θd1 = {r.joint_1_fit:.5f} rad, which the 4-decimal printing "
        f"of θ(0) and θd turns into {r.joint_1_printed:.4f} (rounding of the printed inputs).",
        f"The other joints differ by at most {r.others_max:.1e} rad (θ{worst_joint} at t = "
        f"{worst_t:g} s), one or two units of the last printed digit, late in the run where the "
        "input rounding has decayed away, and they follow no single discretisation: the exact "
        f"exponential of Eq. (7) gives θ{a.joint}({a.t:g}) = {a.exact:.5f} and "
        f"θ{b.joint}({b.t:g}) = {b.exact:.5f}, Euler {a.euler:.5f} and {b.euler:.5f}, the paper "
        f"{a.paper:.5f} and {b.paper:.5f}. We put them down to the paper's iterative solver "
        "stopping short of the exact optimum.",
    )


def delta(r: tables.Delta) -> str:
    lam, tau = FIG_2
    rows = [
        [f"{e.t:g}", *compared(e, ".2f", ".4f", "+.4f"), f"{e.exponential:.4f}"] for e in r.rows
    ]
    header = ["t (s)", "paper (%)", "statadj (%)", "difference (points)", "exp(−λt) (%)"]
    return section(
        f"δ(t): the θd-difference ratio of Eq. (8), λ = {lam:g}, τ = {tau:g} s, no ramp",
        table(header, rows),
        "statadj's δ rounds to every printed value. Both are the forward-Euler decay "
        f"(1 − λh)^(t/h) with h = {r.h:g} s, slightly below the exp(−λt) of Eq. (8) that the paper "
        f"says they approximate (δ({r.first_t:g}) = {r.euler_first:.2f}% against "
        f"{r.exponential_first:.2f}%): the time discretisation.",
    )


def initial_velocity(r: tables.InitialVelocity) -> str:
    lam2 = FIG_3[0]
    rows = [[cell(e.label), *compared(e, ".4f", ".6f", "+.1e")] for e in r.rows]
    return section(
        f"θ̇(0): the initial joint velocity without the ramp, and the clamping at λ = {lam2:g}",
        table(["quantity (rad/s)", "paper", "statadj", "difference"], rows),
        f"Every value agrees to the 4 printed decimals. At λ = {lam2:g} the QP's optimum for "
        f"joints 4–6 is {'exactly' if r.clamped else 'not'} the VJVL θ̇+(θ(0)) of Eq. (16), below "
        "the unconstrained −λ(θ(0) − θd) of Eq. (6), as the paper describes for Fig. 3. So is "
        f"joint 3's, at its lower VJVL θ̇3−(θ(0)) = {r.joint_3_lower:.4f} rad/s against "
        f'−λ(θ3(0) − θd3) = {r.joint_3_eq6:.4f} rad/s: the paper\'s list ("for example") is not '
        "exhaustive.",
    )


def table_iii(r: tables.TableIII) -> str:
    rows = []
    for e in r.rows:
        lam, tau = SITUATIONS[e.key - 1]
        situation = f"{e.key} (λ = {lam:g}, τ = {tau:g} s)"
        rows.append([situation, str(e.joint), *compared(e, ".5e", ".5e", "+.2e")])
    floor = r.floor_paper
    return section(
        "Table III: final errors |e_i(τ)| with the ramp (Eqs. 13–14)",
        table(["situation", "joint", "paper (rad)", "statadj (rad)", "difference (rad)"], rows),
        f"Situation 2 agrees within {r.situation_2_agreement:.1%} on the joints that move. The "
        f"paper's differences from statadj are ±({floor[0]:.1e}, {floor[2]:.1e}) rad, the very "
        "values it prints for Situation 1: statadj's errors plus or minus the paper's "
        f"Situation-1 errors give its Situation 2 within {r.floor_fit:.0e} rad. The paper's E47 "
        "must stop at a finite residual, which leaves an error floor of that size; statadj's E47 "
        f"iterates to ‖E(x)‖₂ ≤ {r.e47_tol:g}.",
        f"Situation 1 is that floor alone: statadj ends at {r.situation_1_max:.1e} rad, while the "
        f"paper's joints 1 and 2 share the same {floor[0]:.4e} rad although joint 2 starts at its "
        "target and never moves (the stopping floor of the paper's iterative solver).",
        f"Situation 3 is the floor at λ = {SITUATIONS[2][0]:g}, halved: the paper's joint 2 "
        f"(never moving) has {r.situation_3_joint_2_paper:.5e} rad, {r.situation_3_ratio:.3f} "
        "times less than in Situation 1, as a solver stopped at a residual ε in θ̇ leaves the "
        f"state where λ|e| ≈ ε; statadj reaches {r.situation_3_max:.1e} rad, and its joint 2 "
        "stays at 0 throughout.",
    )


def settling(r: tables.Settling) -> str:
    rows = [
        [
            f"{e.situation}: all joints within {e.tol:.0e} rad of θd (s)",
            *compared(e, "g", ".2f", "+.2f", about=True),
        ]
        for e in r.rows
    ]
    rows.append([cell(r.peak.label), *compared(r.peak, "g", ".4f", "+.4f", about=True)])
    s2, s3 = (paper.SETTLE_TIME[key] for key in SITUATIONS[1:])
    return section(
        "Settle time and peak joint speed (Section 4.2, Figs. 6–7)",
        table(["situation: quantity", "paper", "statadj", "difference"], rows),
        f'The paper reads "converge to the desired values within {s2:.1f} s" (Situation 2) and '
        f'"within {s3:.1f} s" (Situation 3) off its figures, where 1e-4 rad is invisible. '
        "statadj's Situation 2 comes within 1e-4 rad only at "
        f"{r.settle(2, tables.SETTLE_TOLERANCES[-1]):.2f} s, since its final error is "
        f"{r.situation_2_final:.1e} rad (the paper's own Table III has 7.4e-5 rad at τ = 10 s, so "
        f"its joints cannot have been within 1e-4 rad at {s2:.1f} s either). At the paper's "
        f"{s2:.1f} s statadj's joints are within {r.at_paper_time[2]:.1e} rad of θd, and at "
        f"{s3:.1f} s of Situation 3 within {r.at_paper_time[3]:.1e} rad: both invisible on a plot "
        "of a 0.9 rad motion.",
        f"The peak speed is joint {r.peak_joint}'s at t = {r.peak_t:.2f} s, where it leaves the "
        f'ramped bound s(t)η−; the paper\'s "about {r.peak.paper:g} rad/s" is read off Fig. 6 '
        f"({r.peak_relative:.0%} from statadj's).",
    )


def experiment(r: tables.Experiment) -> str:
    rows = [
        [str(e.joint), *compared(e, ".5e", ".5e", "+.2e"), f"{e.from_theta0:.5e}"] for e in r.rows
    ]
    header = [
        "joint",
        "paper (rad)",
        "statadj (rad)",
        "difference (rad)",
        "statadj from Section 4's θ(0) (rad)",
    ]
    low, high = r.differences_3_6
    joint_1, joint_2 = r.rows[:2]
    return section(
        "Experiment: final errors of Section 5 (θd = [1.135, 0.349, π/12, …], λ = 1, τ = 10 s)",
        table(header, rows),
        "statadj starts from the θ(0) printed in Section 5, [1.222, 0.349, 0.506, 0.061, 0.035, "
        '0.035] rad, with which joint 2 starts at θd2 and "remains still" as the paper reports. '
        f"Joints 3–6 agree within {r.agreement_3_6:.1%}, differing by {low:.1e} to {high:.1e} "
        f"rad, and joint 2 ends exactly at θd in statadj but {joint_2.paper:.2e} rad off in the "
        "paper: the stopping floor of the paper's iterative solver, as in Table III. From Section "
        '4\'s 4-decimal θ(0) (last column; the paper says θ(0) is "set the same as before") '
        f"joints 3–6 differ by a uniform ±{r.from_theta0_shift:.1e} rad, half Situation 2's "
        f"floor, but joint 2 would move {r.joint_2_move:.0e} rad.",
        f"Joint 1 (which moves {r.joint_1_moved:.3f} rad) differs by {joint_1.difference:+.1e} "
        f"rad ({r.joint_1_relative:.0%}), more than that floor: it is not the printed θ(0) (the "
        f"two starts give {joint_1.statadj:.3e} and {joint_1.from_theta0:.3e} rad), and the same "
        f"scheme matches the paper's joint 1 in Situation 2 to {r.situation_2_joint_1:.2%} once "
        "the floor is added. The next section measures how much of it the solver floor explains.",
    )


def solver_floor(r: tables.SolverFloor) -> str:
    header = ["quantity", "paper (rad)", "statadj (rad)", "difference (rad)"] + [
        f"cold E47 from x{'+' if m.start == 'upper' else '−'}, ε = {m.tol:.2g} (rad)"
        for m in r.matches
    ]
    rows = [
        [cell(f"experiment |e{e.joint}(τ)|"), *compared(e, ".5e", ".5e", "+.2e")]
        + [f"{v:.5e}" for v in e.cold]
        for e in r.experiment
    ]
    rows += [
        [cell(f"Situation 1 |e{e.joint}(τ)|"), *compared(e, ".5e", ".2e", "+.2e")]
        + [f"{v:.5e}" for v in e.cold]
        for e in r.situation_1
    ]
    s1_joint_1, s1_joint_2 = r.situation_1
    tols = r.tolerances
    return section(
        "Solver floor: does the paper's E47 stopping explain the experiment's joint 1?",
        table(header, rows),
        f"Joint 2 starts at θd2 and should never move, yet the paper ends it {r.floor:.3e} rad "
        "off: the floor its E47 left at λ = 1 in the experiment. The paper's own Table III says "
        "how large joint 1's floor is: in Situation 1, where the true errors are below 1e-11 rad, "
        f"its joints 1 and 2 end equally far off ({s1_joint_1.paper:.5e} and "
        f"{s1_joint_2.paper:.5e} rad), and in Situation 3 its joint 1 exceeds statadj's by "
        f"{r.situation_3_excess:.3e} rad, as much as its joint 2's {r.situation_3_floor:.3e}. "
        f"With the experiment's floor, joint 1 would end {r.experiment[0].statadj:.3e} ± "
        f"{r.floor:.3e} rad off; the paper's {r.paper_joint_1:.4e} rad is still {r.left:.2e} rad "
        f"({r.left_percent:.1f}%) beyond. **The floor explains at most "
        f"{r.explained_percent:.0f}% of joint 1's {r.gap:.2e} rad ({r.gap_percent:.0f}%) "
        f"difference, not all of it; the remaining {r.left:.2e} rad stays unexplained.**",
        "The last columns try the other way round: the paper's iteration (Eqs. 18–21) started "
        "afresh at every step from a corner of the box and stopped at ‖E(x)‖₂ ≤ ε, with the ε "
        f"(of {len(tols)} between {tols[0]:.0e} and {tols[-1]:.0e}) whose experiment leaves "
        "joint 2 nearest the printed floor. (From x = 0 no ε gives joint 2 a floor at all: with "
        "W = I each iteration halves x − x* on the free coordinates, so a joint whose optimum is "
        "0 stays at 0.) Such a solver moves joint 1 by "
        f"{' and '.join(f'{v:+.2e}' for v in r.shift)} rad, enough to cover the difference "
        "either way, since joint 1's box (|θ̇1| ≤ 3.27 rad/s) puts its start ten times farther "
        "from the optimum than the stepping joints'. But the same solver leaves Situation 1's "
        f"joint 1 {' and '.join(f'{v:.1f}' for v in r.situation_1_ratio)} times as far off as "
        "joint 2 (from x+ and x−), where the paper has them equal: it is not the paper's solver, "
        "and it cannot be used to explain joint 1.",
    )


def dtheta_min(r: tables.DthetaMin) -> str:
    rows = [[e.label, *compared(e, ".6g", ".6f", "+.1e")] for e in r.rows]
    rows.append([r.t_1inc.label, *compared(r.t_1inc, ".15f", ".15f", "+.1e")])
    return section(
        "Appendix A: θ̇min+ (Eq. 16 at θ = 0) and t_1inc",
        table(["quantity", "paper", "statadj", "difference"], rows),
        "θ̇min+ is the upper VJVL of Eq. (16) at θ = 0, where it is smallest (it grows with θ on "
        "[0, π/2)); joint 1's printed 3.27 is 25π/24 = 3.27249 rounded (rounding of the printed "
        "inputs), and t_inc = √(|Δθ| τ / (12 θ̇min+)) with the printed 3.27 gives the paper's "
        f"t_1inc to the last of its 15 digits. With 25π/24 it would be {r.t_1inc_eq16:.6f} s, "
        f"which rounds to the same {r.t_1inc_rounded:.2f} s.",
    )


TRAPEZOID_HEADER = [
    "joint",
    "t_inc (s)",
    "t_inc rounded to h (s)",
    "θ(τ) paper (rad)",
    "θ(τ) statadj (rad)",
    "difference (rad)",
    "\\|e\\| paper (rad)",
    "\\|e\\| statadj (rad)",
    "difference (rad)",
]


def trapezoid_table(r: tables.Trapezoid) -> str:
    rows = [
        [
            str(e.joint),
            f"{e.t_inc:.5f}",
            f"{e.t_inc_rounded:.2f}",
            f"{e.state_paper:.5f}",
            f"{e.state:.6f}",
            f"{e.state_difference:+.1e}",
            f"{e.error_paper:.5e}",
            f"{e.error:.5e}",
            f"{e.error_difference:+.1e}",
        ]
        for e in r.rows
    ]
    return section(
        f"Appendix A: trapezoid final state θ(τ) and errors (Eq. 25, τ = {TAU_TRAPEZOID:g} s)",
        table(TRAPEZOID_HEADER, rows),
        "statadj's final state matches every printed digit (within "
        f"{r.state_max:.1e} rad), and so do the errors to within {r.error_max:.1e} rad "
        f"({r.error_relative:.2%} at most).",
        "The convention that does so: t_inc = √(|Δθ| τ / (12 θ̇min+)) rounded to the nearest "
        "multiple of h, and the velocity of Eq. (25) sampled at t_k = k h and integrated by "
        "θ_{k+1} = θ_k + h θ̇_k, with a cruise of 2 t_inc/h samples (one fewer than the closed "
        "interval [t_inc, 3 t_inc] holds on the grid), so each joint covers "
        "(4θ̇min+/τ) t_inc (3 t_inc − h). Integrating Eq. (25) exactly with the rounded t_inc "
        f"would leave joint 1 {r.exact_rounded:.2e} rad off, and the sampling without the "
        f"rounding {r.sampled_unrounded:.2e} rad: the paper's {r.rows[0].error_paper:.3e} rad is "
        "the two together (the time discretisation and the rounding of t_inc the paper names). "
        "The signs follow the rounding: joints 3 and 5, whose t_inc rounds up, overshoot θd.",
        f"The trapezoid's largest final error is {r.ratio:.0f} times the QP scheme's in "
        f"Situation 2 ({r.largest:.2e} against {r.qp:.2e} rad). With statadj's own θ̇min+ "
        f"(joint 1 at 25π/24 instead of 3.27) joint 1 ends {r.eq16_joint_1:.3e} rad off.",
    )


def pulses(r: list[tables.PulseEntry]) -> str:
    rows = [
        [str(e.motor), f"{e.sent:d}", f"{e.travel:.3f}", f"{e.difference:+.3f}", f"{e.peak:.0f}"]
        for e in r
    ]
    header = [
        "motor",
        "net pulses sent",
        "motor travel θ(0) → θ(τ) (pulses)",
        "difference",
        "peak PPS",
    ]
    return section(
        "Pulse schedule of the experiment (Eqs. 23–24, Fig. 8)",
        table(header, rows),
        "The paper prints no pulse counts; this table checks `statadj.pulse_schedule` "
        "(`statadj pulses`), which rounds the running total of h·PPS per 10 ms sample and carries "
        "the remainder, against the exact motor travel (γΔθ1/2π for the servo, 6400 pulses per "
        "turn times the push rod's length change over s for the stepping motors).",
    )


#: The report's sections, in order: (the record of :mod:`reproduce.tables`, its Markdown).
SECTIONS = [
    (tables.table_ii, table_ii),
    (tables.delta, delta),
    (tables.initial_velocity, initial_velocity),
    (tables.table_iii, table_iii),
    (tables.settling, settling),
    (tables.experiment, experiment),
    (tables.solver_floor, solver_floor),
    (tables.dtheta_min, dtheta_min),
    (tables.trapezoid_table, trapezoid_table),
    (tables.pulses, pulses),
]
