"""The start arms: cold, warm and hot starts run apart on a trimmed matrix, and what each pays.

Every run of the matrix is at each solver's default start (what it does unasked:
:func:`~benchmarks.bench_entries.default_start`). The other starts a solver can run
(:attr:`~benchmarks.bench_entries.BenchEntry.starts`: ``cold`` every step from scratch, ``warm`` the
previous x and multipliers where the backend takes them, ``hot`` the model kept and updated) run on
the same scenarios (same θ(0), θd, scheme and steps) at :data:`ARM_PRESET` only, on the scenarios of
:data:`ARM_SCENARIOS` the matrix has: two per family, so that the arms add well under a minute to
``make bench``. :func:`payoff_rows` turns them into bench.md's payoff table: per solver and family,
the ratio of medians (over the family's arm scenarios) of iterations and of own-clock time,
warm/cold and hot/cold, each with a seeded 95 % bootstrap interval over those scenarios.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from benchmarks import bench_entries
from benchmarks.bench_entries import default_start
from benchmarks.recorded import RecordedSequence

__all__ = [
    "ARM_PRESET",
    "ARM_SCENARIOS",
    "BOOTSTRAP_RESAMPLES",
    "BOOTSTRAP_SEED",
    "arm_jobs",
    "bootstrap_ratio",
    "payoff_rows",
    "payoff_section",
]

#: The preset the arms run at: the one at which (nearly) every solver solves every scenario
#: (at ``default`` the first-order backends miss 1e-6 at step 0, leaving nothing to compare).
ARM_PRESET = "high"
#: The scenarios the arms run on, two per family (those the matrix has; ``--quick`` has the first
#: two of the paper family).
ARM_SCENARIOS = (
    "situation-2",
    "random-0-000",
    "inertia-situation-2",
    "inertia-experiment",
    "cond-1e2",
    "cond-1e5",
    "panda-0-000",
    "ur5-0-000",
    "panda-task-0-000",
    "ur5-task-0-000",
)
#: Bootstrap resamples of each interval, and the seed of their generator.
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0
#: A saving below this share is called small ("pays little").
SMALL_SAVING = 0.05
#: The arms compared with cold, in the table's order.
COMPARED = ("warm", "hot")


def arm_jobs(solver: str, presets: Sequence[str], scenarios: Sequence) -> list[tuple]:
    """The (preset, scenario, start) runs of ``solver``'s starts beyond its default: at
    :data:`ARM_PRESET` (when the matrix has it) on the :data:`ARM_SCENARIOS` it has; and a
    recorded sequence of ``--sequence`` at every preset (its arms are what a user replays it for,
    and it is one scenario)."""
    chosen = [(ARM_PRESET, c) for c in scenarios if c.name in ARM_SCENARIOS]
    chosen = chosen if ARM_PRESET in presets else []
    chosen += [(p, c) for p in presets for c in scenarios if isinstance(c.scheme, RecordedSequence)]
    return [(p, c, start) for start in bench_entries.entry(solver).starts[1:] for p, c in chosen]


def bootstrap_ratio(
    num: Sequence, den: Sequence, resamples: int = BOOTSTRAP_RESAMPLES, centre=np.median
) -> tuple[float, float, float]:
    """centre(num) / centre(den) and its 95 % percentile-bootstrap interval.

    ``num[i]`` and ``den[i]`` are one scenario's values under the two arms: a number, or the
    values of its repeated runs (the scenario's value is their mean). The scenarios are resampled
    with replacement, in pairs, and within each pick each arm's repeats with replacement,
    ``resamples`` times from a generator seeded with :data:`BOOTSTRAP_SEED` (so the interval is
    the same every run). ``centre(values, axis=-1)`` summarises the scenarios' values: the
    median, or the verdict's shifted geometric mean. NaN when there is no pair.
    """
    (num, num_repeats), (den, den_repeats) = _by_repeat(num), _by_repeat(den)
    if len(num) == 0 or len(num) != len(den):
        return math.nan, math.nan, math.nan
    ratio = float(
        centre(np.nanmean(num, axis=1), axis=-1) / centre(np.nanmean(den, axis=1), axis=-1)
    )
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    picks = rng.integers(0, len(num), size=(resamples, len(num)))
    ratios = centre(_resampled(num, num_repeats, picks, rng), axis=-1) / centre(
        _resampled(den, den_repeats, picks, rng), axis=-1
    )
    low, high = np.percentile(ratios, [2.5, 97.5])
    return ratio, float(low), float(high)


def _by_repeat(values: Sequence) -> tuple[np.ndarray, np.ndarray]:
    """Per scenario its repeats' values, as a (scenarios, most repeats) array padded with NaN,
    and how many each has."""
    runs = [np.atleast_1d(np.asarray(v, dtype=float)) for v in values]
    counts = np.array([r.size for r in runs], dtype=int)
    table = np.full((len(runs), max(counts, default=1)), np.nan)
    for i, r in enumerate(runs):
        table[i, : r.size] = r
    return table, counts


def _resampled(table: np.ndarray, counts: np.ndarray, picks: np.ndarray, rng) -> np.ndarray:
    """The value of each picked scenario with its repeats resampled: the mean of as many draws
    (with replacement) from them as it has."""
    if table.shape[1] == 1:
        return table[picks, 0]
    n = counts[picks][..., None]
    draws = (rng.random((*picks.shape, table.shape[1])) * n).astype(int)
    used = np.arange(table.shape[1]) < n  # the first n draws of a scenario with n repeats
    return np.where(used, table[picks[..., None], draws], 0.0).sum(axis=-1) / n[..., 0]


def _number(value) -> float:
    """A bench.csv cell as a float; NaN when it is blank or not a number."""
    numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
    return float(value) if numeric else math.nan


def _own_time(row: dict) -> float:
    """A row's own-clock median, µs (``backend_time_median_us``: the backend's clock, for E47
    its kernel call per QP); NaN when it keeps none."""
    return _number(row.get("backend_time_median_us"))


def _wall(row: dict) -> float:
    """A row's outside-clock time per step, median, µs (every solver has one)."""
    return _number(row.get("step_time_median_us"))


def _iterations(row: dict) -> float:
    """A row's mean iterations per step; NaN when it reports none (0 or blank)."""
    return _number(row.get("iterations_mean")) or math.nan


def payoff_rows(rows: Iterable[dict]) -> list[dict]:
    """The payoff table: one entry per (solver, family, arm compared with cold).

    Only successful runs at :data:`ARM_PRESET` on :data:`ARM_SCENARIOS` count, a scenario only
    where both arms solved it. Each entry has ``solver``, ``family``, ``arm``, ``scenarios``
    (pairs), ``iterations``, ``own_time`` and ``wall`` (the interface wall time), each
    ``(ratio, low, high)`` or None with ``<key>_why``.
    """
    by: dict[tuple, dict] = {}
    for r in rows:
        if r["preset"] != ARM_PRESET or r["scenario"] not in ARM_SCENARIOS or not r["success"]:
            continue
        by.setdefault((r["solver"], r["family"]), {}).setdefault(r["start"], {})[r["scenario"]] = r
    table = []
    for (solver, family), arms in sorted(by.items()):
        cold = arms.get("cold", {})
        for arm in COMPARED:
            if arm not in arms or bench_entries.entry(solver, maybe_plugin=True).engine:
                continue  # the compiled engine's one start is how it runs, no arm
            pairs = sorted(set(arms[arm]) & set(cold))
            entry = {"solver": solver, "family": family, "arm": arm, "scenarios": len(pairs)}
            if arm == default_start(solver):
                entry["arm"] = f"{arm} (default)"
            for key, read, missing in (
                ("iterations", _iterations, "reports no iteration count"),
                ("own_time", _own_time, "keeps no own clock"),
                ("wall", _wall, "no step time"),
            ):
                num = [read(arms[arm][s]) for s in pairs]
                den = [read(cold[s]) for s in pairs]
                ok = [i for i in range(len(pairs)) if math.isfinite(num[i] + den[i]) and den[i]]
                if not pairs:
                    entry[key], entry[f"{key}_why"] = None, "no scenario solved by both arms"
                elif not ok:
                    entry[key], entry[f"{key}_why"] = None, missing
                else:
                    entry[key] = bootstrap_ratio([num[i] for i in ok], [den[i] for i in ok])
            table.append(entry)
    return table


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
