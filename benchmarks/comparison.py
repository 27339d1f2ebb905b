"""Two benchmark runs side by side: rows matched on their key, and the rules saying what regressed.

Pure functions on bench.csv rows (dicts of typed cells, as :mod:`benchmarks.compare` reads them).
The rules, whose defaults follow DAQP's CI benchmark gate (iterations at 5 %, wall time at 25 %
with a minimum absolute change, best of 3 runs):

- **correctness**, per run (always fatal): a run that succeeded and now fails; a run that was
  ``accurate`` and no longer is; a final error newly past its bound (:data:`FINAL_ERROR_BOUNDS`);
- **exact counts**, per case (a key but its repeat): ``iterations_mean`` or ``iterations_max`` up
  by more than ``iterations`` (a fraction);
- **timing**, per case over its repeats, for ``step_time_median_us`` and ``step_time_p999_us``
  (the outside clock): the best NEW repeat above the best BASE one × (1 + ``time``), by more than
  ``time_floor_us``, and above BASE's worst repeat (a change inside the repeats' spread is noise);
  only between rows of the same ``machine`` (a blank ``machine``, from a bench.csv older than the
  column, is "unknown": it matches another unknown one only).

An improvement is the same rule with BASE and NEW exchanged.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

from benchmarks.bench_entries import default_start
from benchmarks.run_keys import RunKey
from statadj.model.paper import RUNS, TABLE_III

__all__ = [
    "KEY",
    "CASE",
    "COUNT_COLUMNS",
    "TIME_COLUMNS",
    "NEEDED",
    "FINAL_ERROR_BOUNDS",
    "BOUND_PRESETS",
    "TIME_THRESHOLD",
    "TIME_FLOOR_US",
    "ITERATIONS_THRESHOLD",
    "Thresholds",
    "Change",
    "MachinePair",
    "Comparison",
    "run_key",
    "final_error_bound",
    "compare_rows",
]

#: The columns two rows are matched on.
KEY = ("solver", "preset", "scenario", "family", "robot", "start", "repeat", "n_steps")
#: A case: the key but its repeat (its repeats are timed together).
CASE = tuple(c for c in KEY if c != "repeat")
#: Exact counts: deterministic, so compared at a tight threshold.
COUNT_COLUMNS = ("iterations_mean", "iterations_max")
#: Outside-clock step times (µs), compared best repeat against best repeat.
TIME_COLUMNS = ("step_time_median_us", "step_time_p999_us")
#: Every column the comparison reads but ``machine`` (a bench.csv older than it lacks it) and
#: ``start`` / ``repeat`` (an older bench.csv lacks them too: :func:`_with_defaults`).
NEEDED = (
    *(c for c in KEY if c not in ("start", "repeat")),
    "package",
    "version",
    "success",
    "failure",
    "accurate",
    "final_error",
    "final_error_time_s",
    *COUNT_COLUMNS,
    *TIME_COLUMNS,
)

#: The final-error bounds CI guards (rad, max_i |θi(τ) − θdi|), reused: ``tests/test_simulate.py``
#: holds E47's Situation 2 within 3 % of Table III and Situations 1 and 3 at most Table III's, and
#: ``tests/test_backends.py`` every backend's Situation 2 at ``high`` within 3 %. bench.csv keeps
#: the largest joint's error only, so the bound is on it: Table III's largest joint (× 1.03 for
#: Situation 2).
FINAL_ERROR_BOUNDS = {
    "situation-1": float(TABLE_III[(1.0, 30.0)].max()),
    "situation-2": float(1.03 * TABLE_III[(1.0, 10.0)].max()),
    "situation-3": float(TABLE_III[(2.0, 10.0)].max()),
}
#: The presets CI checks those bounds at (``low`` is looser than Table III by design).
BOUND_PRESETS = ("default", "high")


#: The defaults of the thresholds, DAQP's CI benchmark gate's: wall time at 25 % ...
TIME_THRESHOLD = 0.25
#: ... with a minimum absolute change (µs) ...
TIME_FLOOR_US = 1.0
#: ... and exact counts (iterations) at 5 %.
ITERATIONS_THRESHOLD = 0.05


@dataclass(frozen=True)
class Thresholds:
    """The rules' thresholds: fractions of the BASE value, and an absolute floor (µs)."""

    #: Step times: the best NEW repeat more than this fraction above the best BASE one ...
    time: float = TIME_THRESHOLD
    #: ... and by more than this many µs.
    time_floor_us: float = TIME_FLOOR_US
    #: Mean or max iterations more than this fraction above BASE's.
    iterations: float = ITERATIONS_THRESHOLD


@dataclass(frozen=True)
class Change:
    """One regression or improvement.

    ``kind`` is ``"correctness"``, ``"iterations"`` or ``"timing"``; ``run`` names the run
    (correctness) or the case (the others) as :attr:`~benchmarks.run_keys.RunKey.name` does;
    ``column`` the bench.csv column; ``base`` and ``new`` its values, as text; ``what`` one
    short phrase.
    """

    kind: str
    solver: str
    family: str
    run: str
    column: str
    base: str
    new: str
    what: str


@dataclass(frozen=True)
class MachinePair:
    """The machines of some common cases in BASE and in NEW ("" unknown; several joined by " | "),
    and how many cases they are."""

    base: str
    new: str
    #: Whether these cases' timings were compared: one machine on each side, the same (or
    #: unknown on both).
    timed: bool
    cases: int


@dataclass
class Comparison:
    """What :func:`compare_rows` found.

    ``versions`` maps each solver of both runs whose packages' versions differ to
    ``(BASE's, NEW's)`` (``"package version"`` text); ``only_base`` / ``only_new`` are the runs
    one side lacks; ``machines`` the machine pairs of the common cases.
    """

    common: int
    regressions: list[Change] = field(default_factory=list)
    improvements: list[Change] = field(default_factory=list)
    versions: dict[str, tuple[str, str]] = field(default_factory=dict)
    only_base: list[str] = field(default_factory=list)
    only_new: list[str] = field(default_factory=list)
    machines: list[MachinePair] = field(default_factory=list)


def run_key(row: dict) -> tuple:
    """``row``'s :data:`KEY`, its start and repeat the defaults of an older bench.csv's rows
    (:func:`_with_defaults`)."""
    return _key(_with_defaults(row))


def _key(row: dict) -> tuple:
    return tuple(row[c] for c in KEY)


def _name(row: dict) -> str:
    return RunKey.of(_with_defaults(row)).name


def _case_name(row: dict) -> str:
    """A case's name: its first run's (repeat 0) name."""
    return RunKey.of(_with_defaults(row)).first().name


def _num(value) -> float:
    """A numeric cell, NaN when blank."""
    return math.nan if value == "" or value is None else float(value)


def final_error_bound(row: dict) -> float | None:
    """The bound CI guards on ``row``'s final error (:data:`FINAL_ERROR_BOUNDS`), or None: only
    the paper family's Situations 1–3 on the MDPR at :data:`BOUND_PRESETS`, taken at T = τ (a run
    ``--max-steps`` capped stops before the bound applies)."""
    bound = FINAL_ERROR_BOUNDS.get(row["scenario"])
    if (
        bound is None
        or row["family"] != "paper"
        or row["robot"] != "mdpr"
        or row["preset"] not in BOUND_PRESETS
    ):
        return None
    tau = RUNS[row["scenario"]].tau
    at = _num(row.get("final_error_time_s", ""))
    return bound if math.isclose(at, tau, rel_tol=1e-9) else None


def _past_bound(row: dict) -> bool:
    bound = final_error_bound(row)
    return bound is not None and row["success"] is True and _num(row["final_error"]) > bound


def _correctness(base: dict, new: dict) -> tuple[list[Change], list[Change]]:
    """(regressions, improvements) of one run present in both."""
    worse, better = [], []

    def change(column, b, n, what) -> Change:
        return Change("correctness", new["solver"], new["family"], _name(new), column, b, n, what)

    if base["success"] is True and new["success"] is not True:
        worse.append(change("success", "True", "False", f"succeeded, now fails: {new['failure']}"))
    elif base["success"] is not True and new["success"] is True:
        better.append(change("success", "False", "True", "failed, now succeeds"))
    if base["accurate"] is True and new["accurate"] is False:
        worse.append(change("accurate", "True", "False", "accurate, no longer"))
    elif base["accurate"] is False and new["accurate"] is True:
        better.append(change("accurate", "False", "True", "not accurate, now accurate"))
    if _past_bound(new) and not _past_bound(base):
        bound = final_error_bound(new)
        worse.append(
            change(
                "final_error",
                f"{_num(base['final_error']):.3g}" if base["final_error"] != "" else "",
                f"{_num(new['final_error']):.3g}",
                f"final error {_num(new['final_error']):.3g} rad, past its bound {bound:.3g}",
            )
        )
    elif _past_bound(base) and not _past_bound(new) and new["success"] is True:
        better.append(
            change(
                "final_error",
                f"{_num(base['final_error']):.3g}",
                f"{_num(new['final_error']):.3g}",
                "final error back within its bound",
            )
        )
    return worse, better


def _up(base: float, new: float, fraction: float) -> bool:
    """``new`` more than ``fraction`` above ``base`` (a count from 0 up is up)."""
    return new > base * (1.0 + fraction) if base > 0 else new > base


def _counts(base: list[dict], new: list[dict], t: Thresholds) -> tuple[list, list]:
    """(regressions, improvements) of the exact counts of one case: its repeats' largest value
    (counts are deterministic, so the repeats agree; the largest is the safe one)."""
    worse, better = [], []
    for column in COUNT_COLUMNS:
        b = _largest(base, column)
        n = _largest(new, column)
        if math.isnan(b) or math.isnan(n):
            continue
        row = new[0]
        change = Change(
            "iterations",
            row["solver"],
            row["family"],
            _case_name(row),
            column,
            f"{b:g}",
            f"{n:g}",
            f"{column} {b:g} → {n:g} ({_percent(b, n)})",
        )
        if _up(b, n, t.iterations):
            worse.append(change)
        elif _up(n, b, t.iterations):
            better.append(change)
    return worse, better


def _largest(rows: list[dict], column: str) -> float:
    values = [_num(r[column]) for r in rows if r["success"] is True and r[column] != ""]
    return max(values) if values else math.nan


def _percent(base: float, new: float) -> str:
    return f"{100 * (new - base) / base:+.0f} %" if base > 0 else "from 0"


def _slower(base: list[float], new: list[float], t: Thresholds) -> bool:
    """NEW's best repeat slower than BASE's by the rule: above best × (1 + time), by more than the
    floor, and above BASE's worst repeat."""
    best_b, best_n = min(base), min(new)
    return (
        best_n > best_b * (1.0 + t.time)
        and best_n - best_b > t.time_floor_us
        and best_n > max(base)
    )


def _timings(base: list[dict], new: list[dict], t: Thresholds) -> tuple[list, list]:
    """(regressions, improvements) of one case's outside-clock step times over its repeats."""
    worse, better = [], []
    for column in TIME_COLUMNS:
        b = [_num(r[column]) for r in base if r["success"] is True and r[column] != ""]
        n = [_num(r[column]) for r in new if r["success"] is True and r[column] != ""]
        if not b or not n:
            continue
        row = new[0]
        what = (
            f"{column} {min(b):.4g} → {min(n):.4g} µs ({_percent(min(b), min(n))}; the best of"
            f" {len(b)} and of {len(n)} repeats, BASE's worst {max(b):.4g})"
        )
        change = Change(
            "timing",
            row["solver"],
            row["family"],
            _case_name(row),
            column,
            f"{min(b):.4g}",
            f"{min(n):.4g}",
            what,
        )
        if _slower(b, n, t):
            worse.append(change)
        elif _slower(n, b, t):
            better.append(change)
    return worse, better


def _versions(rows: Iterable[dict]) -> dict[str, str]:
    """Each solver's package versions, as ``"package version"`` text (joined if several)."""
    out: dict[str, set] = {}
    for r in rows:
        out.setdefault(r["solver"], set()).add(f"{r['package']} {r['version']}".strip())
    return {s: ", ".join(sorted(v)) for s, v in out.items()}


def _machines(rows: list[dict]) -> set[str]:
    """The machines of a case's rows ("": unknown, from a bench.csv older than the column)."""
    return {r.get("machine") or "" for r in rows}


def _cases(rows: list[dict]) -> dict[tuple, list[dict]]:
    """Rows by case (:data:`CASE`), each case's repeats in order."""
    out: dict[tuple, list[dict]] = {}
    for row in sorted(rows, key=lambda r: r["repeat"]):
        out.setdefault(tuple(row[c] for c in CASE), []).append(row)
    return out


def compare_rows(base: Iterable[dict], new: Iterable[dict], thresholds: Thresholds) -> Comparison:
    """Match ``base``'s and ``new``'s rows on :data:`KEY` and apply the rules (module docstring).

    Rows carry the :data:`NEEDED` columns, typed (``success`` / ``accurate`` True, False or
    ``""``; numbers or ``""``); ``machine``, ``start`` and ``repeat`` may be missing. A key in one
    run only is listed in ``only_base`` / ``only_new``, never compared.
    """
    b_rows = {_key(r): r for r in map(_with_defaults, base)}
    n_rows = {_key(r): r for r in map(_with_defaults, new)}
    common = sorted(b_rows.keys() & n_rows.keys(), key=lambda k: tuple(map(str, k)))
    out = Comparison(common=len(common))
    out.only_base = sorted(_name(b_rows[k]) for k in b_rows.keys() - n_rows.keys())
    out.only_new = sorted(_name(n_rows[k]) for k in n_rows.keys() - b_rows.keys())
    for k in common:
        worse, better = _correctness(b_rows[k], n_rows[k])
        out.regressions += worse
        out.improvements += better
    b_cases = _cases([b_rows[k] for k in common])
    n_cases = _cases([n_rows[k] for k in common])
    machines: dict[tuple[str, str, bool], int] = {}
    for case, n_list in n_cases.items():
        b_list = b_cases[case]
        b_machine, n_machine = _machines(b_list), _machines(n_list)
        timed = len(b_machine) == 1 and b_machine == n_machine
        pair = (" | ".join(sorted(b_machine)), " | ".join(sorted(n_machine)), timed)
        machines[pair] = machines.get(pair, 0) + 1
        for rule in (_counts, _timings) if timed else (_counts,):
            worse, better = rule(b_list, n_list, thresholds)
            out.regressions += worse
            out.improvements += better
    out.machines = [MachinePair(b, n, t, c) for (b, n, t), c in sorted(machines.items())]
    b_versions = _versions(b_rows[k] for k in common)
    n_versions = _versions(n_rows[k] for k in common)
    out.versions = {
        s: (b_versions[s], n_versions[s])
        for s in sorted(n_versions)
        if b_versions[s] != n_versions[s]
    }
    order = {"correctness": 0, "iterations": 1, "timing": 2}
    out.regressions.sort(key=lambda c: (order[c.kind], c.solver, c.family, c.run, c.column))
    out.improvements.sort(key=lambda c: (order[c.kind], c.solver, c.family, c.run, c.column))
    return out


def _with_defaults(row: dict) -> dict:
    """``row`` with the key columns a bench.csv older than them lacks: the solver's default
    start, which is what such a run ran, and the first run (a baseline may come from an older
    harness than the one comparing)."""
    start = row.get("start") or default_start(row["solver"])
    repeat = int(row.get("repeat") or 0)
    return {**row, "start": start, "repeat": repeat, "n_steps": int(row["n_steps"])}
