"""bench.md: the machine, the versions, a ranking per preset, the E47 bars and every failure."""

from __future__ import annotations

import datetime as dt

from benchmarks.bench_entries import E47_ROWS, ClockScope, entry
from benchmarks.findings import high_failure
from benchmarks.machine import machine
from benchmarks.matrix import TRIMS
from benchmarks.policy import Treatment, reason
from benchmarks.report_tables import (
    PRESET_ORDER,
    correct_rate,
    failures,
    group_heading,
    kernel_rankings,
    ranking_table,
    time_table,
    worst_case,
)
from benchmarks.results import Results
from benchmarks.scenarios import (
    family_description,
    paper_scenarios,
)
from benchmarks.starts_report import payoff_section
from benchmarks.summary import CLOCKS, e47_bars, e47_ratios
from benchmarks.verdict import KERNEL, PYTHON, verdicts
from benchmarks.verdict_report import verdict_section
from statadj.atomic import atomic_write_text
from statadj.io.render import md_table
from statadj.model.paper import H

__all__ = ["PRESET_ORDER", "machine", "write_report"]


def _clock_ratios(results: Results, orders: dict[str, list[str]]) -> list[str]:
    ratios = e47_ratios(results, "high", orders)
    lines = [
        "- E47 against the fastest other solver on each clock (on the outside clock and the own"
        " clock the verdict's fastest other candidate; on the replay's, the lowest shifted"
        " geometric mean, failures counted at h; the ratio of medians over the scenarios both"
        " solved, no interval: the verdicts give the intervals):",
    ]
    for clock, what in CLOCKS.items():
        r = ratios[clock]
        if r is None:
            lines.append(f"  - {what}: not measured.")
            continue
        side = "faster" if r.ratio < 1 else "slower"
        lines.append(
            f"  - {what}: `{r.rival}`, {r.rival_us:.3g} µs against E47's {r.e47_us:.3g} µs:"
            f" ratio **{r.ratio:.3g}** (E47 {side}; {r.scenarios} scenarios)."
        )
    r = ratios.get("backend_time_median_us")
    if r is not None:
        lines.append(
            f"- E47's kernel time per QP against the fastest other own clock (`{r.rival}`):"
            f" {r.e47_us:.3g} µs against {r.rival_us:.3g} µs, so E47's kernel (the one the engine"
            " runs for W = I) is "
            + (
                f"{r.rival_us / r.e47_us:.3g}× faster."
                if r.ratio < 1
                else f"{r.ratio:.3g}× slower."
            )
        )
    return lines


def _e47_rows(results: Results) -> list[str]:
    """E47's rows (of :data:`~benchmarks.bench_entries.E47_ROWS`) that ``results`` has, in that
    order."""
    present = results.distinct("solver")
    return [e for e in E47_ROWS if e in present]


def _e47_note(results: Results) -> str:
    """What E47's rows in ``results`` time ("" without any)."""
    rows = _e47_rows(results)
    if not rows:
        return ""
    return (
        f" E47 has {'two rows' if len(rows) == 2 else 'one row here'}: "
        + "; ".join(entry(e).about for e in rows)
        + ". E47's own clock is its kernel timed per QP, the kernel its calls actually run."
    )


def _bars(
    results: Results, table: list, wall_time: float | None, full: bool, resumed: int
) -> list[str]:
    paper_rows = results.of_family("paper")
    # The rival: the verdict's fastest candidate (of a kind, for the bars), paper at high.
    orders = {
        v.clock.columns[0]: [st.solver for st in v.ranking]
        for v in table
        if (v.group, v.preset) == ("paper", "high")
    }
    order = orders.get(PYTHON.columns[0], [])
    lines = [
        "## Bars",
        "",
        "Measured in this run, at the `high` preset, on the `paper` family: the fastest solver of"
        " a kind is the verdict's fastest candidate of that kind (see its ranking), and the"
        " ratios are taken on the scenarios it and the E47 row both solved. Each of E47's rows is"
        " set against it: the row through `Solver.solve` compares per-call outside clocks; the"
        " compiled engine's row sets its whole run's wall time per step (the scheme, the check of"
        " every answer and the Euler step included) against the rival's per-call time. The"
        " clock-by-clock ratios after them compare E47 through `Solver.solve` with like.",
        "",
    ]
    names = {"qpsolvers": "fastest qpsolvers backend", "native": "fastest native adapter"}
    rows = _e47_rows(results)
    for e47 in rows:
        for family, bar in e47_bars(paper_rows, "high", e47, order).items():
            lines.append(
                f"- `{e47}` (E47 {entry(e47).label}) vs the {names[family]}" + _bar(family, bar)
            )
    if not rows:
        lines.append("- E47: not measured (no E47 runs).")
    lines += _clock_ratios(paper_rows, orders)
    return lines + _wall_time(wall_time, full, resumed) + _success_at_high(results) + [""]


def _bar(family: str, bar) -> str:
    """The rest of one bar's line, after who is compared."""
    if bar is None:
        return (
            ": not measured (no candidate of the verdict of that kind, or no scenario both solved)."
        )
    held = family == "qpsolvers"  # the bars are set against the fastest qpsolvers backend
    step_ok = "meets" if bar.step_ratio <= 0.25 else "MISSES"
    run_ok = "meets" if bar.run_ratio <= 0.5 else "MISSES"
    return (
        f" (`{bar.rival}`, {bar.scenarios} scenarios): median per-step time ratio"
        f" **{bar.step_ratio:.3f}**"
        + (f" ({step_ok} the bar ≤ 0.25)" if held else "")
        + f"; whole `simulate()` time ratio **{bar.run_ratio:.3f}**"
        + (f" ({run_ok} the bar ≤ 0.5)" if held else "")
        + "."
    )


def _one_preset_note(results: Results, presets: list[str]) -> str:
    """Which solvers ran at one preset of several, and why (the default matrix's
    :func:`benchmarks.__main__.routes`)."""
    by_solver: dict[str, set] = {}
    for solver, preset in results.distinct("solver", "preset"):
        by_solver.setdefault(solver, set()).add(preset)
    one = sorted(s for s, ps in by_solver.items() if len(ps) == 1 < len(presets))
    if not one:
        return ""
    declared = [s for s in one if reason(s, Treatment.ONE_PRESET)]
    whole_run = [s for s in one if entry(s, maybe_plugin=True).scope is ClockScope.RUN]
    routes = [s for s in one if s not in declared and s not in whole_run]
    parts = [
        f"`{s}`: its step time is its whole run's over its steps, no per-call time; its row is"
        " the compiled engine's bar"
        for s in whole_run
    ]
    if routes:
        parts.append(
            f"{_names(routes)}: the qpsolvers route of a backend with a native adapter answers as"
            " its native does, and what it adds (qpsolvers' build and Python layer) does not"
            " depend on the preset but is most of the run's time"
        )
    parts += [f"`{s}`: {reason(s, Treatment.ONE_PRESET)}" for s in declared]
    return (
        f", but {_names(one)} at `{min(by_solver[one[0]])}` on Situations 1–3 only ("
        + "; ".join(parts)
        + "; `--all-presets` runs them at every preset)"
    )


def _names(solvers: list[str]) -> str:
    return ", ".join(f"`{s}`" for s in solvers)


def _budget(results: Results) -> list[str]:
    """What the matrix trims to keep ``make bench`` within 10 minutes: this run's families (their
    steps, the random pairs), then the default matrix's trims and why
    ([`TRIMS`][benchmarks.matrix.TRIMS])."""
    beyond = sorted({r["n_steps"] for r in results.records() if r["family"] != "paper"})
    random = sum(1 for s in results.distinct("scenario") if s.startswith("random-"))
    own = []
    if beyond:
        own.append(
            f"the families beyond `paper` run the first {', '.join(map(str, beyond))} steps of"
            " each task: the ramp and the steps where the bounds bind, where W matters"
        )
    if random:
        own.append(f"the `paper` family has {random} random pairs (`--random`)")
    return [
        "To keep `make bench` within 10 minutes:",
        "",
        *(f"- {line}." for line in own),
        *(f"- {t.what}: {t.why}." for t in TRIMS),
    ]


def _wall_time(wall_time: float | None, full: bool, resumed: int) -> list[str]:
    """The run's wall time against the 10-minute bar, which only a whole default run can meet."""
    if wall_time is None:
        return []
    if not full:
        scope = " (not the default matrix, so the 10-minute bar does not apply)"
    elif resumed:
        scope = (
            f" ({resumed} of its runs were already in bench.csv and were not run again, so the "
            "10-minute bar does not apply)"
        )
    else:
        scope = ", which " + ("meets" if wall_time <= 600 else "MISSES") + " the 10-minute bar"
    return [f"- Wall time of this `python -m benchmarks` run: {wall_time:.0f} s{scope}."]


def _success_at_high(results: Results) -> list[str]:
    """Which solvers solved every paper scenario at `high`, and the first failure of the rest."""
    lines = []
    high = results.at("high").on(s.name for s in paper_scenarios())
    failures = high.failed().records()
    failed = sorted({r["solver"] for r in failures})
    solvers = sorted(high.distinct("solver"))
    if solvers:
        lines.append(
            "- Success at `high` on every paper scenario: "
            + (
                f"all {len(solvers)} solvers."
                if not failed
                else f"{len(solvers) - len(failed)} of {len(solvers)}; not these, for the"
                " first reason each met (all of them under Failures):"
            )
        )
        for solver in failed:
            first = next(r for r in failures if r["solver"] == solver)
            cause = high_failure(solver)
            lines.append(
                f"  - `{solver}`: {cause + ' ' if cause else ''}"
                f"first failure here: {first['scenario']}: {first['failure']}"
            )
    return lines


def _family_rankings(results: Results, table: list) -> list[str]:
    """A ranking per group and preset on the outside clock: the verdict's own order, by its
    rules and on its scenarios (the table cannot disagree with the verdict line)."""
    lines = []
    for v in table:
        if v.clock is not PYTHON:
            continue
        family = v.group.partition(" / ")[0]
        runs = results.of_family(family).at(v.preset)
        lines += [
            f"## Ranking at `{v.preset}`, {group_heading(v.group)}",
            "",
            f"Family `{family}`: {family_description(family)}. The verdict's candidates"
            " (every run ε-KKT and within δ, every scenario of the group) by the geometric mean"
            " over the scenarios of the outside clock's medians, as a ratio to the winner; then"
            " the solvers it does not rank, and why. Median and p99: medians over the runs of"
            " each run's; worst: the largest step of any run; max ‖x − x*‖∞: the largest"
            " per-step distance to the exact optimum; deadline misses: steps over the deadline."
            + _final_error_note(runs, family),
            "",
            *ranking_table(v),
            "",
        ]
    return lines


def _final_error_note(runs: Results, family: str) -> str:
    """When bench.csv's ``final_error`` of these runs is taken: T = τ in the paper family unless
    ``--max-steps`` capped it, at the step cap beyond it."""
    times = sorted({t for t in runs.values("final_error_time_s") if t == t})
    if not times:
        return ""
    at = " or ".join(f"{t:g}" for t in times)
    if family == "paper":
        return (
            f" bench.csv's `final_error` here is max_i |θi − θdi| at t = {at} s"
            " (`final_error_time_s`): T = τ, unless `--max-steps` capped the run."
        )
    return (
        f" These runs stop at the step cap, so bench.csv's `final_error` here is max_i |θi − θdi|"
        f" at t = {at} s (`final_error_time_s`), not at T = τ: the error left when the run stops,"
        " not a divergence."
    )


def write_report(
    results: Results,
    path,
    *,
    wall_time: float | None = None,
    full: bool = False,
    resumed: int = 0,
    figures: list[str] = (),
) -> None:
    """Write bench.md for ``results`` (the rows of the matrix, whichever run wrote them).

    ``full``: the default matrix; ``resumed``: how many of its runs an earlier run had done.
    """
    everything, results = results, results.full_runs()  # slices: only their own table
    presets = [p for p in PRESET_ORDER if p in results.distinct("preset")]
    solvers = sorted(results.distinct("solver"))
    scenarios = sorted(results.distinct("scenario"))
    versions = sorted(everything.distinct("solver", "package", "version"))
    families = set(results.families())
    paper_rows = results.of_family("paper")
    table = verdicts(results, clocks=(PYTHON, KERNEL))
    lines = ["# statadj solver benchmark", "", *verdict_section(everything)]
    lines += [
        f"Generated {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M UTC} by"
        f" `python -m benchmarks`. {len(results)} runs: {len(solvers)} solvers ×"
        f" {len(presets)} presets × {len(scenarios)} scenarios in"
        f" {len(families)} families (each ranked on its own)"
        f" (h = {H * 1e3:g} ms)" + _one_preset_note(results, presets) + ".",
        "",
        "Every step's QP is validated independently of the solver (bound violation, KKT residual,"
        " distance to the exact optimum); a run succeeds when every step is solved and"
        " validated. Each solver runs in its own process, one run at a time, after a discarded"
        " warm-up run per robot and kind of W. The **outside clock**, the harness's own around"
        " `Solver.solve` (from handing over the step's QP to holding its answer; the checks and"
        " copies outside it), is the same boundary for every solver and the only clock that"
        " ranks; the solver's own report (`backend_time_*`) is a second column, flagged in"
        " `own_clock_flag` when negative, not finite or above the outside clock; the binding"
        " floor (`floor_median_us`) is the backend's raw Python API in a bare loop, and"
        " `adapter_overhead_us` what the adapter costs over it." + _e47_note(results),
        "",
        *_budget(results),
        "",
        "## Machine",
        "",
    ]
    lines += [f"- {k}: {v}" for k, v in machine().items()] + [""]
    if len(paper_rows):
        lines += _bars(results, table, wall_time, full, resumed)
    else:
        lines += _wall_time(wall_time, full, resumed) + [""]
    lines += time_table(paper_rows if len(paper_rows) else results)
    lines += _family_rankings(results, table)
    lines += _profiles(figures)
    lines += worst_case(table)
    lines += kernel_rankings(table)
    lines += correct_rate(results)
    if results.arms:
        lines += payoff_section(results.records() + results.arms)
    lines += failures(results)
    lines += ["## Versions", ""]
    lines += md_table(["solver", "package", "version"], [[f"`{s}`", p, v] for s, p, v in versions])
    lines += [""]
    if figures:
        lines += ["## Figures", ""] + [f"![{f}]({f})" for f in figures] + [""]
    atomic_write_text(path, "\n".join(lines))


def _profiles(figures) -> list[str]:
    """Links to the performance profiles among ``figures`` (``bench_profile_<family>.png``)."""
    mine = [f for f in figures if f.startswith("bench_profile_")]
    if not mine:
        return []
    return [
        "## Performance profiles",
        "",
        "Dolan–Moré: per family and preset, on the outside clock, the share ρ_s(τ) of the"
        " group's scenarios a solver solves (ε-KKT and δ) within a factor τ of the fastest on"
        " each; a failure counts as not solved.",
        "",
        *[f"- [{f}]({f})" for f in mine],
        "",
    ]
