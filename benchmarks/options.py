"""The options of ``python -m benchmarks`` (:func:`parser`), in ``--help``'s order, by group:
the solvers and presets, the scenarios, how each run goes (limits, replays, arms, the deadline),
the output folder; and the default solver rows (:func:`default_solvers`)."""

from __future__ import annotations

import argparse

import statadj
from benchmarks import cluster, confirm, one_robot, one_sequence
from benchmarks.arguments import count, deadline, names, out_dir, seconds
from benchmarks.bench_entries import bench_names, entry
from benchmarks.matrix import REPLAY_REPEATS, ROUTE_PRESET, SETUP_TIMEOUT, slices
from benchmarks.one_robot import MAX_PAIRS
from benchmarks.scenarios import FAMILIES
from benchmarks.task_family import DEFAULT_TARGETS
from statadj.engine.resources import MAX_STEPS
from statadj.model.paper import H
from statadj.qp.presets import PRESETS
from statadj.solvers import bench_exclusion

__all__ = [
    "DEFAULT_PRESETS",
    "DEFAULT_RANDOM",
    "DEFAULT_URDF_PAIRS",
    "MAX_REPLAY_REPEATS",
    "bench_solvers",
    "default_solvers",
    "parser",
]

#: What ``python -m benchmarks`` does (its ``--help``'s first line).
DESCRIPTION = (
    "``python -m benchmarks``: run the solver × preset × scenario matrix and write the report."
)
#: Random start/goal pairs joining the paper family: 2 keeps `make bench` within 10 minutes.
DEFAULT_RANDOM = 2
#: The presets of the default matrix: qpbenchmark's but ``mid`` (ε = 1e-6, which ``default``'s
#: acceptance already asks), left out to keep ``make bench`` within 10 minutes (``--presets``).
DEFAULT_PRESETS = ("default", "high", "low")
#: Start/goal pairs per robot of the urdf family.
DEFAULT_URDF_PAIRS = 2
#: Most ``--replay-repeats``: each replays a paper scenario's whole QP sequence once more.
MAX_REPLAY_REPEATS = 100


class _Parser(argparse.ArgumentParser):
    """Exits 2 with one line, ``benchmarks: error: …``, on a bad option."""

    def error(self, message: str):
        self.exit(2, f"benchmarks: error: {message}\n")


def bench_solvers() -> list[str]:
    """The solver rows a run may ask for: the installed solvers and, after ``e47``, E47 in the
    compiled engine (:data:`~benchmarks.bench_entries.E47_ENGINE`)."""
    return bench_names(statadj.available_solvers())


def default_solvers() -> list[str]:
    """Every solver row but those :func:`statadj.solvers.bench_exclusion` gives a reason for
    (the `exact` oracle, which the runs are measured against, one not usable here), except a
    backend too slow for the whole matrix, which runs a short slice
    (:func:`benchmarks.matrix.slices`), so that every backend has a number."""
    listed = bench_solvers()
    sliced = slices(listed)
    return [s for s in listed if entry(s).pseudo or s in sliced or not bench_exclusion(s)]


def _count_option(
    p: argparse.ArgumentParser, flag: str, default: int, high: int, help: str, metavar="N"
):
    """An option taking a count in [0, high]."""
    p.add_argument(
        flag, type=count(0, high), default=default, metavar=metavar, help=f"{help}; at most {high}"
    )


def parser() -> argparse.ArgumentParser:
    """The options of ``python -m benchmarks``, in ``--help``'s order."""
    p = _Parser(
        prog="python -m benchmarks",
        description=DESCRIPTION
        + " By default every (solver, preset, scenario, steps) that bench.csv already holds is "
        "skipped and only the missing ones run; --rerun runs them all again.",
    )
    _solver_options(p)
    _scenario_options(p)
    _run_options(p)
    _output_options(p)
    p.add_argument(
        "--plugin",
        action="append",
        default=[],
        metavar="MODULE",
        help="import MODULE in every worker first (to register extra solvers)",
    )
    confirm.add_arguments(p)
    cluster.add_arguments(p)
    one_robot.add_arguments(p, count=count)
    one_sequence.add_arguments(p)
    return p


def _solver_options(p: argparse.ArgumentParser) -> None:
    """The solvers and the presets they run at."""
    p.add_argument(
        "--solvers",
        type=names,
        help="comma-separated names (default: installed, and e47.engine: E47 in the compiled"
        " engine beside e47 through Solver.solve)",
    )
    p.add_argument(
        "--presets",
        type=names,
        help=f"comma-separated presets (default: {', '.join(DEFAULT_PRESETS)}; all: "
        f"{', '.join(PRESETS)})",
    )
    p.add_argument(
        "--all-presets",
        action="store_true",
        help="every preset (mid too), and the qpsolvers route of a backend that has a native"
        f" adapter at every preset and scenario too (by default at {ROUTE_PRESET} on Situations"
        " 1-3 only, unless --presets or --solvers is given)",
    )


def _scenario_options(p: argparse.ArgumentParser) -> None:
    """The scenarios: names, families, random pairs, steps."""
    p.add_argument("--scenarios", type=names, help="comma-separated scenario names (default: all)")
    _count_option(
        p,
        "--random",
        DEFAULT_RANDOM,
        MAX_PAIRS,
        f"random start/goal pairs (default {DEFAULT_RANDOM})",
    )
    p.add_argument("--seed", type=count(0), default=0, help="seed of the random scenarios (0)")
    p.add_argument(
        "--families",
        type=names,
        default=list(FAMILIES),
        help=f"comma-separated scenario families (default: all of {', '.join(FAMILIES)})",
    )
    _count_option(
        p,
        "--urdf-pairs",
        DEFAULT_URDF_PAIRS,
        MAX_PAIRS,
        f"start/goal pairs per robot of the urdf family (default {DEFAULT_URDF_PAIRS})",
    )
    _count_option(  # the task family (benchmarks.task_family)
        p,
        "--task-targets",
        DEFAULT_TARGETS,
        MAX_PAIRS,
        f"seeded reachable targets per arm of the task family (default {DEFAULT_TARGETS})",
    )
    p.add_argument(
        "--max-steps",
        type=count(1, MAX_STEPS),
        default=None,
        help=f"cap the steps of every run (at most {MAX_STEPS:.0e})",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="smoke run: Situation 2 and 2 random pairs, 100 steps each",
    )


def _run_options(p: argparse.ArgumentParser) -> None:
    """How each run goes: its limits, its replays, its arms, its deadline."""
    p.add_argument(
        "--timeout",
        type=seconds,
        default=300.0,
        help="seconds per run, the run alone; what follows it (checks, replay, trace) gets it once"
        " per replay repeat and once more (300)",
    )
    p.add_argument(
        "--setup-timeout",
        type=seconds,
        default=SETUP_TIMEOUT,
        help="seconds for a worker's start-up and each warm-up: imports, compiling, a short run"
        f" ({SETUP_TIMEOUT:g})",
    )
    _count_option(
        p,
        "--replay-repeats",
        REPLAY_REPEATS,
        MAX_REPLAY_REPEATS,
        "replays of each paper scenario's QP sequence, min per QP kept; 0 skips"
        f" ({REPLAY_REPEATS})",
        metavar="K",
    )
    p.add_argument(
        "--no-arms",
        action="store_true",
        help="each solver at its default start only (no cold, warm or hot arms)",
    )
    p.add_argument(
        "--deadline",
        type=deadline,
        default=H,
        metavar="SECONDS",
        help="the control period deadline misses are counted against, on the outside clock"
        f" (default h = {H:g} s)",
    )


def _output_options(p: argparse.ArgumentParser) -> None:
    """The output folder and what it already holds."""
    p.add_argument("--out", type=out_dir, default="results", help="output folder (results)")
    p.add_argument(
        "--rerun",
        action="store_true",
        help="run every key again, also those bench.csv already holds (default: skip them)",
    )
    p.add_argument(
        "--no-wait",
        dest="wait",
        action="store_false",
        help="refuse, instead of waiting, when another run is using --out",
    )
