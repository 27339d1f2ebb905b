"""The confirmation pass: the verdict's candidates run again, interleaved with each other.

A ratio of two solvers' times measured once each says nothing of how much it moves from one
run to the next on a shared machine. After the matrix, per group (a family, or one robot of it)
at each of :data:`REPEAT_PRESETS`, the :data:`CANDIDATES` fastest solvers that pass every run of
the group run all that group's runs again, ``repeats - 1`` more times, each repeat a pass over
the candidates in the matrix's order: A, B, …, A, B, …, so that a drift of the machine falls on
every candidate alike. bench.md's verdict (:mod:`benchmarks.verdict`) bootstraps over scenarios
and these repeats, and flags a run whose repeats disagree.
"""

from __future__ import annotations

import argparse
import os
from collections import defaultdict
from dataclasses import replace

from benchmarks.bench_entries import default_start, entry
from benchmarks.matrix import Matrix
from benchmarks.run_keys import RunKey
from benchmarks.runner import run_matrix
from benchmarks.verdict import KERNEL, PYTHON, groups, ranked

__all__ = [
    "CANDIDATES",
    "DEFAULT_REPEATS",
    "MAX_REPEATS",
    "REPEAT_PRESETS",
    "add_arguments",
    "candidate_jobs",
    "repeat_keys",
    "run_repeats",
]

#: Solvers per (group, preset) and clock that run again: the verdict's winner and runner-up, and
#: the third, in case the repeats put it second.
CANDIDATES = 3
#: Runs of each candidate's key, the first included (``--repeats``): 3, the fewest a paired
#: interval over the repeats of each scenario is drawn from (issue 29).
DEFAULT_REPEATS = 3
#: The presets whose candidates run again: every preset the verdicts report, so that each verdict
#: line stands on at least :data:`DEFAULT_REPEATS` runs of each of its two solvers per scenario.
REPEAT_PRESETS = ("high", "default", "low")
#: Most ``--repeats``: each is one more run of every candidate's keys.
MAX_REPEATS = 100


def _cpu(text: str) -> int:
    """``--pin``'s CPU: one this process may run on."""
    allowed = sorted(os.sched_getaffinity(0))
    try:
        cpu = int(text)
    except ValueError:
        cpu = None
    if cpu not in allowed:
        raise argparse.ArgumentTypeError(
            f"--pin must be a CPU this process may run on ({', '.join(map(str, allowed))}),"
            f" got {text!r}"
        )
    return cpu


def _repeats(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"--repeats must be a whole number >= 1, got {text!r}")
    if value > MAX_REPEATS:
        raise argparse.ArgumentTypeError(f"--repeats must be at most {MAX_REPEATS}, got {text!r}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--repeats`` and ``--pin``: how the timings are taken."""
    parser.add_argument(
        "--repeats",
        type=_repeats,
        default=DEFAULT_REPEATS,
        metavar="R",
        help=f"runs of each verdict candidate's keys ({CANDIDATES} fastest that pass, per group"
        f" and preset), interleaved; 1: no confirmation pass (default {DEFAULT_REPEATS})",
    )
    parser.add_argument(
        "--pin",
        type=_cpu,
        metavar="CPU",
        help="pin every worker to this CPU (os.sched_setaffinity), so that timings do not hop"
        " cores (default: not pinned)",
    )


def candidate_jobs(rows: list[dict], matrix: Matrix) -> dict[str, list[tuple]]:
    """Per solver, the (preset, scenario, start) jobs of the groups where it is a candidate:
    one of the :data:`CANDIDATES` fastest of :func:`benchmarks.verdict.ranked` on either verdict's
    clock (the outside one and the solver's own), among the
    first runs (repeat 0) at each solver's default start of ``matrix``'s solvers, at its presets
    of :data:`REPEAT_PRESETS`. A slice (:attr:`~benchmarks.matrix.Matrix.slices`) and a row with
    no per-call clock (``e47.engine``) are no candidates."""
    scenarios = {c.name: c for c in matrix.scenarios}
    mine = [
        r
        for r in rows
        if r["repeat"] == 0
        and r["start"] == default_start(r["solver"])
        and r["solver"] in matrix.solvers
        and r["preset"] in matrix.presets
        and r["preset"] in REPEAT_PRESETS
        and r["scenario"] in scenarios
        and r["solver"] not in matrix.slices
        and entry(r["solver"], maybe_plugin=True).ranks
    ]
    jobs: dict[str, list[tuple]] = defaultdict(list)
    for (_, preset), group in groups(mine).items():
        # Both verdicts rank on repeats: the first two of each clock run again.
        fastest = [s for clock in (PYTHON, KERNEL) for s in ranked(group, clock)[:CANDIDATES]]
        for solver in dict.fromkeys(fastest):
            start = default_start(solver)
            names = sorted({r["scenario"] for r in group if r["solver"] == solver})
            jobs[solver] += [(preset, scenarios[name], start) for name in names]
    return {s: jobs[s] for s in matrix.solvers if s in jobs}


def run_repeats(
    store,
    matrix: Matrix,
    jobs: dict[str, list[tuple]],
    repeats: int,
    runner=run_matrix,
    progress=None,
) -> int:
    """Run ``jobs`` (:func:`candidate_jobs`) of ``matrix`` into ``store`` at repeats 1 to
    ``repeats - 1``, each repeat a pass over the solvers in order; return how many runs ran.

    ``runner`` is :func:`~benchmarks.runner.run_matrix` or a cluster's, ``progress`` as theirs.
    """
    done = 0
    for repeat in range(1, repeats):
        for solver, todo in jobs.items():
            again = replace(
                matrix, solvers=(solver,), jobs=tuple(todo), repeat=repeat, replay_repeats=0
            )
            done += runner(store, again, progress=progress)
    return done


def repeat_keys(store, matrix: Matrix, repeats: int) -> list[RunKey]:
    """The keys of the repeats 1 to ``repeats - 1`` that ``store`` holds for ``matrix``'s keys.

    Only those this run asked for: after ``--rerun`` with fewer ``--repeats``, the rows an earlier
    run left at higher repeats are not this run's and must not enter its verdict.
    """
    first = {k.first() for k in matrix.keys()}
    return [k for k in store.rows if 0 < k.repeat < repeats and k.first() in first]
