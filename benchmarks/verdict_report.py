"""bench.md's opening: the verdict lines, then the detail table, the real-time verdict and the
labelled slices (:mod:`benchmarks.verdict` computes them all; this module only writes them)."""

from __future__ import annotations

from collections.abc import Iterable

from benchmarks.bench_entries import E47_ENGINE, entry
from benchmarks.intervals import Interval
from benchmarks.noise import NOISE_SPREAD
from benchmarks.realtime import LOADED_PER_CORE, MACHINE_FACTOR, RealTime, real_time
from benchmarks.results import Results
from benchmarks.verdict import (
    BOOTSTRAP_NOTE,
    DELTAS,
    KERNEL,
    NOT_RANKED,
    PYTHON,
    Verdict,
    slice_rows,
    verdicts,
)
from statadj.io.render import md_table

__all__ = [
    "E47_NOTE",
    "detail_table",
    "interval_text",
    "real_time_lines",
    "slice_table",
    "verdict_line",
    "verdict_section",
]

#: What the report says where E47 wins: whose solver it is.
E47_NOTE = "E47 is statadj's own numba solver"


def _us(value: float | None) -> str:
    return "—" if value is None else f"{value:.3g}"


def interval_text(iv: Interval | None) -> str:
    """ "2.9× [2.5, 3.3]", "2.9× (no interval)", or "—"."""
    if iv is None or iv.ratio != iv.ratio:
        return "—"
    if not iv.has_interval:
        return f"{iv.ratio:.3g}× (no interval)"
    return f"{iv.ratio:.3g}× [{iv.low:.3g}, {iv.high:.3g}]"


def _per_scenario(v: Verdict) -> str:
    return "; ".join(
        f"{task[0]} {interval_text(iv)}"
        for task, iv in zip(v.scenarios, v.per_scenario, strict=True)
    )


def _who(v: Verdict) -> str:
    """The verdict proper, after "group at preset, clock:"."""
    if v.status in ("not measured", "none passes every run"):
        return v.status + "."
    winner, runner = f"`{v.winner}`", f"`{v.runner_up}`"
    if v.runner_up is None:
        return f"{winner}, the only candidate."
    if v.status == "too few repeats":
        return (
            f"too few repeats ({v.repeats} run{'s' if v.repeats != 1 else ''} a scenario of"
            f" {winner} and {runner}; a verdict "
            f"needs 3): fastest measured {winner}, {runner} {interval_text(v.ratio)}."
        )
    if v.depends:
        who = "; ".join(f"`{s}` on {', '.join(sc)}" for s, sc in sorted(v.winners.items()))
        return (
            f"**depends on the scenario**: {who} (overall {runner} ÷ {winner} "
            f"{interval_text(v.ratio)}; per scenario: {_per_scenario(v)})."
        )
    if v.tied and not v.ratio.has_interval:  # fewer than 3 scenarios: each its own interval
        return f"{winner} and {runner} **tied** ({runner} per scenario: {_per_scenario(v)})."
    if v.tied:
        return f"{winner} and {runner} **tied** ({runner} ÷ {winner} {interval_text(v.ratio)})."
    if not v.ratio.has_interval:
        return f"{winner}; {runner} per scenario: {_per_scenario(v)}."
    return f"{winner}; {runner} {interval_text(v.ratio)} slower."


def verdict_line(v: Verdict) -> str:
    """One bullet: the group, preset and clock, the verdict, and who E47 is where it wins."""
    line = f"- **{v.group}** at `{v.preset}`, {v.clock.name}: {_who(v)}"
    if v.winner and entry(v.winner, maybe_plugin=True).own and v.runner_up and not v.status:
        line += f" {E47_NOTE}; the best deployable alternative is `{v.runner_up}`."
    if v.reference is not None and v.clock is PYTHON:
        line += f" Reference, not ranked: `{E47_ENGINE}` {v.reference:.3g} µs a step (whole run)."
    return line


def detail_table(table: list[Verdict]) -> list[str]:
    """The verdicts' numbers, 7 columns (the page is 1280 px wide)."""
    header = [
        "group · preset · clock",
        "scenarios × runs",
        "pass ε-KKT / δ / both",
        "winner",
        "median / p99 / worst (µs)",
        "runner-up ÷ winner [95 %]",
        "noise (winner, runner-up)",
    ]
    cells = []
    for v in table:
        top = v.ranking[:2]
        cells.append(
            [
                f"{v.group} · `{v.preset}` · {'Python' if v.clock is PYTHON else 'kernel'}",
                f"{len(v.scenarios)} × {v.repeats}",
                f"{v.passing['success']} / {v.passing['accurate']} / {v.passing['both']}"
                f" of {v.solvers}",
                f"`{v.winner}`" if v.winner else v.status,
                " / ".join(map(_us, top[0].stats)) if top else "—",
                (f"`{v.runner_up}` " + interval_text(v.ratio)) if v.runner_up else "—",
                ", ".join(st.noise for st in top) or "—",
            ]
        )
    return md_table(header, cells, align="lrrlrrl")


def real_time_lines(table: list[RealTime]) -> list[str]:
    """The real-time verdict: one bullet per group and preset."""
    lines = []
    for rt in table:
        if not rt.by_worst:
            continue
        (worst, w_us), best_p = rt.by_worst[0], rt.by_p999[0] if rt.by_p999 else (None, None)
        missed = (
            ", ".join(f"`{s}` {m}/{n}" for s, (m, n) in sorted(rt.misses.items()) if m) or "none"
        )
        line = (
            f"- **{rt.group}** at `{rt.preset}`: by worst step `{worst}` ({w_us:.3g} µs); by"
            f" p99.9 "
            + (f"`{best_p[0]}` ({best_p[1]:.3g} µs)" if best_p[0] else "not measured")
            + f"; deadline misses against {rt.deadline_us:,.0f} µs: {missed}."
        )
        if rt.machine:
            line += (
                " The worst step of "
                + ", ".join(f"`{s}`" for s in rt.machine)
                + " measures the machine (over"
                f" {MACHINE_FACTOR:g}× its p99.9 on a loaded machine)."
            )
        lines.append(line)
    return lines


def slice_table(rows: Iterable[dict]) -> list[str]:
    """The labelled slices, one row each: never ranked against full runs."""
    cells = [
        [
            f"`{r['solver']}`",
            f"`{r['preset']}`",
            str(r["scenario"]),
            str(r["slice"]),
            _us(r.get("step_time_median_us") if r.get("step_time_median_us") != "" else None),
            "yes" if r.get("success") is True else "no",
        ]
        for r in sorted(slice_rows(rows), key=lambda r: (r["solver"], r["preset"], r["scenario"]))
    ]
    if not cells:
        return []
    header = ["solver", "preset", "scenario", "slice", "median step (µs)", "solved"]
    return [
        "### Labelled slices",
        "",
        "Slow backends run only a short labelled part of a run (`slice`); never ranked against"
        " full runs.",
        "",
        *md_table(header, cells, align="lllllr"),
        "",
    ]


def verdict_section(results_or_rows) -> list[str]:
    """bench.md's opening section (its lines): the verdict lines, the detail table, the
    real-time verdict, the slices; [] when there are no rows. The same from a robot report's
    own rows."""
    rows = results_or_rows
    if not isinstance(rows, Results):
        rows = list(rows)  # read three times below
    table = verdicts(rows, clocks=(PYTHON, KERNEL))
    if not table:
        return []
    skipped = "; ".join(f"`{s}`: {why}" for s, why in NOT_RANKED.items())
    lines = [
        "## Verdict",
        "",
        "Per family (per robot where a family has several) and preset, two verdicts on the same"
        f" candidates and scenarios: *{PYTHON.name}*, on {PYTHON.what}; and *{KERNEL.name}*, on"
        f" {KERNEL.what}, only for solvers whose own clock is present and unflagged on every run."
        " A candidate passes both accuracy rules on every run (ε-KKT `success`, and `accurate`:"
        f" within δ of the exact optimum, δ = {DELTAS}) and ran every scenario (*of N*: the"
        " solvers that did). Fastest: the lowest geometric mean over the scenarios of each"
        " scenario's geometric mean of its repeats' medians. The runner-up ÷ winner ratio has"
        f" {BOOTSTRAP_NOTE}. A verdict needs at least 3 runs of each of the two per scenario;"
        " *depends on the scenario* where a scenario's interval lies wholly on the other side"
        " of 1; *tied* where the interval holds 1 and no scenario turns. *noise*: a solver's"
        f" repeats spreading more than {NOISE_SPREAD:.0%} ((max − min) / min) are *noisy*,"
        f" *not measured* without two repeats. Not candidates: {skipped}.",
        "",
        *[verdict_line(v) for v in table],
        "",
        *detail_table(table),
        "",
    ]
    rt = real_time_lines(real_time(rows))
    if rt:
        lines += [
            "### Real time",
            "",
            "On the outside clock, over the same candidates: the fastest by its worst step (the"
            " largest of any run) and by p99.9 (its worst run's), and the steps over the deadline"
            f" (`deadline_us`, `--deadline`). A worst step over {MACHINE_FACTOR:g}× the run's"
            f" p99.9 while the machine's 1-minute load was at least {LOADED_PER_CORE:g} a core"
            " (`load_1min`) is flagged as the machine's.",
            "",
            *rt,
            "",
        ]
    return lines + slice_table(rows.records() + rows.repeats if isinstance(rows, Results) else rows)
