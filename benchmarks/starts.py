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
