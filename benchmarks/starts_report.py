"""bench.md's section on the start arms: the payoff table of :func:`benchmarks.starts.payoff_rows`
in Markdown, with each arm's verdict against cold."""

from __future__ import annotations

from collections.abc import Iterable

from benchmarks.bench_entries import default_start
from benchmarks.starts import (
    ARM_PRESET,
    ARM_SCENARIOS,
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    payoff_rows,
)

__all__ = ["SMALL_SAVING", "payoff_section"]

#: A saving below this share is called small ("pays little").
SMALL_SAVING = 0.05


def _cell(entry: dict, key: str) -> str:
    value = entry[key]
    if value is None:
        return f"— ({entry[f'{key}_why']})"
    ratio, low, high = value
    return f"{ratio:.3g} [{low:.3g}, {high:.3g}]"


def _verdict(entry: dict) -> str:
    """Whether the arm pays against cold: on the own clock, else the interface wall time."""
    on = "own clock" if entry["own_time"] else "wall time"
    value = entry["own_time"] or entry["wall"]
    if value is None:
        return "nothing to compare"
    ratio, low, high = value
    if ratio >= 1:
        return f"**does not pay** ({on} ratio ≥ 1)"
    if ratio > 1 - SMALL_SAVING:
        return f"pays little ({on}: under {SMALL_SAVING:.0%})"
    if high < 1:
        return f"pays ({on})"
    return f"pays at the median ({on}); the interval reaches 1"


def payoff_section(rows: Iterable[dict]) -> list[str]:
    """bench.md's section on the start arms (its lines), or [] when no arm ran."""
    rows = list(rows)
    arm_rows = [r for r in rows if r["start"] != default_start(r["solver"])]
    if not arm_rows:
        return []
    table = payoff_rows(rows)
    arm_time, all_time = (
        sum(float(r["run_time_s"]) for r in some if isinstance(r.get("run_time_s"), float))
        for some in (arm_rows, rows)
    )
    lines = [
        "## Cold, warm and hot starts",
        "",
        "Each solver ran at its default start everywhere (column `start` of bench.csv); the other "
        "starts it can run (`cold`: every step from scratch, the model set up again and no "
        "initial point; `warm`: the previous x, and multipliers where the backend takes them, "
        "handed to a fresh solve; `hot`: the model kept and updated, with what it keeps) ran on "
        f"the same scenarios at preset `{ARM_PRESET}` only, on {', '.join(ARM_SCENARIOS)} "
        "(those of this matrix: two per family, the scenarios of the cheaper families capped "
        "at their steps as every run of them is), to keep `make bench` near its 10 minutes: "
        f"their {len(arm_rows)} runs took {arm_time:.1f} s of run time (`run_time_s`) of the "
        f"{all_time:.1f} s of every run here; the cold and warm arms of a native that sets its "
        "model up again every step cost most. `--no-arms` leaves them out.",
        "",
        "Ratios are of medians over the family's arm scenarios solved by both arms (arm / cold: "
        "below 1, the arm saves); the 95 % intervals are percentile bootstraps over those "
        f"scenarios, {BOOTSTRAP_RESAMPLES} resamples, seed {BOOTSTRAP_SEED} (with two "
        "scenarios a family they are wide). Own clock: the backend's (bench.csv "
        "`backend_time_median_us`), for `e47` its kernel call per QP; "
        "wall time: the outside clock's (`step_time_median_us`: for a cold native, the set-up "
        "every step included). The verdict reads the own clock, else the wall time. "
        "`e47.engine` runs warm only and is not in the table.",
        "",
        "| solver | family | arm vs cold | scenarios | iterations arm/cold [95 %] | "
        "own clock arm/cold [95 %] | wall time arm/cold [95 %] | verdict |",
        "|---|---|---|---:|---|---|---|---|",
    ]
    for e in table:
        lines.append(
            f"| `{e['solver']}` | {e['family']} | {e['arm']} | {e['scenarios']} | "
            f"{_cell(e, 'iterations')} | {_cell(e, 'own_time')} | {_cell(e, 'wall')} | "
            f"{_verdict(e)} |"
        )
    failed = sorted(
        (r["solver"], r["start"], r["scenario"], r.get("failure", ""))
        for r in arm_rows
        if not r["success"]
    )
    if failed:
        lines += ["", "Arm runs that failed (their scenario is left out of that arm's ratios):", ""]
        lines += [f"- `{s}` {a} on {c}: {why}" for s, a, c, why in failed]
    return [*lines, ""]
