"""``python -m benchmarks``: run the solver × preset × scenario matrix and write the report."""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from pathlib import Path

import statadj
from benchmarks import cluster, compare, confirm, one_robot, one_sequence, peers_report
from benchmarks.bench_csv import StoreError
from benchmarks.families import family_scenarios
from benchmarks.matrix import REPLAY_REPEATS, Matrix, routes, slices
from benchmarks.options import (
    DEFAULT_PRESETS,
    DEFAULT_RANDOM,
    DEFAULT_URDF_PAIRS,
    bench_solvers,
    default_solvers,
    parser,
)
from benchmarks.plots import write_figures
from benchmarks.report import write_report
from benchmarks.results import Results
from benchmarks.runner import run_matrix
from benchmarks.scenarios import ACCURACY_SCENARIO, FAMILIES, conditioned_scenarios
from benchmarks.store import FolderLock, Store
from benchmarks.task_family import DEFAULT_TARGETS
from statadj.atomic import sub_folder
from statadj.engine.resources import check_environment
from statadj.model.paper import H
from statadj.qp.presets import PRESETS
from statadj.signals import ending_signals


def _check_robot_options(p: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Exit 2 through ``p`` for an option of one robot without ``--robot``, or one of the default
    families' with it."""
    if args.robot is None:
        given = [o for o in one_robot.ROBOT_OPTIONS if getattr(args, o) is not None]
        if given:
            flag = "--" + given[0].replace("_", "-")
            p.error(f"argument {flag}: needs --robot (it sets up the matrix of one robot)")
        if args.sequence is None:
            return
    family_options = {
        "--families": args.families != list(FAMILIES),
        "--random": args.random != DEFAULT_RANDOM,
        "--urdf-pairs": args.urdf_pairs != DEFAULT_URDF_PAIRS,
        "--task-targets": args.task_targets != DEFAULT_TARGETS,
        "--quick": args.quick,
    }
    wrong = one_sequence.check_options(args, family_options)  # --sequence's company
    if wrong:
        p.error(wrong)
    given = [flag for flag, on in family_options.items() if on]
    if given:
        p.error(
            f"argument {given[0]}: is for the default families, not --robot (use --pairs, --steps)"
        )


def _matrix(p: argparse.ArgumentParser, args: argparse.Namespace) -> Matrix:
    """The runs the options ask for; a bad name exits 2 through ``p``."""
    for name in args.plugin:
        try:
            importlib.import_module(name)
        except ImportError as exc:
            p.error(f"argument --plugin: cannot import {name!r}: {exc}")
    solvers = args.solvers or default_solvers()
    presets = args.presets or list(PRESETS if args.all_presets else DEFAULT_PRESETS)
    max_steps = 100 if args.quick else args.max_steps
    if args.sequence is not None:
        try:
            scenarios = one_sequence.scenarios(args.sequence)
        except statadj.InputError as exc:
            p.error(str(exc))
    elif args.robot is None:
        scenarios = _family_scenarios(p, args)
    else:
        try:
            scenarios = one_robot.robot_scenarios(args)
        except statadj.InputError as exc:
            p.error(str(exc))
    if args.quick and not args.scenarios:
        args.scenarios = [ACCURACY_SCENARIO] + [s.name for s in scenarios if "random" in s.name]
    by_name = {s.name: s for s in scenarios}
    for what, given, allowed in [
        ("solver", solvers, bench_solvers()),
        ("preset", presets, list(PRESETS)),
        ("scenario", args.scenarios or [], list(by_name)),
    ]:
        bad = [g for g in given if g not in allowed]
        if bad:
            p.error(f"unknown {what} {bad[0]!r}; allowed: {', '.join(allowed)}")
    if args.scenarios:
        scenarios = [by_name[s] for s in args.scenarios]
    return Matrix(
        tuple(solvers),
        tuple(presets),
        tuple(scenarios),
        max_steps=max_steps,
        timeout=args.timeout,
        setup_timeout=args.setup_timeout,
        plugins=tuple(args.plugin),
        replay_repeats=args.replay_repeats,
        arms=not args.no_arms,
        routes=frozenset() if args.all_presets or args.presets or args.solvers else routes(solvers),
        pin=args.pin,
        slices=frozenset() if args.solvers else slices(solvers),
        deadline=args.deadline,
    )


def _family_scenarios(p: argparse.ArgumentParser, args: argparse.Namespace) -> list:
    """The scenarios of ``--families``; a bad one exits 2 through ``p``."""
    bad = [f for f in args.families if f not in FAMILIES]
    if bad:
        p.error(f"unknown family {bad[0]!r}; allowed: {', '.join(FAMILIES)}")
    n_random = 2 if args.quick else args.random
    try:
        return family_scenarios(
            args.families, n_random, args.seed, args.urdf_pairs, args.task_targets
        )
    except statadj.InputError as exc:  # the urdf or task family without the robots extra
        p.error(f"{exc} (or leave urdf and task out: --families paper,weighted,conditioned)")


def _is_default(args: argparse.Namespace) -> bool:
    """True when the options ask for the default matrix (the one the 10-minute bar is for)."""
    return (
        args.robot is None
        and args.sequence is None
        and args.task_targets == DEFAULT_TARGETS
        and not args.solvers
        and not args.presets
        and not args.scenarios
        and not args.quick
        and args.random == DEFAULT_RANDOM
        and args.seed == 0
        and args.families == list(FAMILIES)
        and args.urdf_pairs == DEFAULT_URDF_PAIRS
        and args.max_steps is None
        and args.replay_repeats == REPLAY_REPEATS
        and not args.no_arms
        and not args.all_presets
        and args.repeats == confirm.DEFAULT_REPEATS
        and args.deadline == H
    )


def main(argv: list[str] | None = None) -> int:
    """``python -m benchmarks``: run the runs of the matrix bench.csv lacks, then the report.

    SIGTERM and SIGHUP end it as Ctrl-C does (:func:`statadj.signals.ending_signals`): the
    finished rows kept, no temporary file left, every worker killed. ``compare BASE NEW`` and
    ``peers`` are commands of their own (:mod:`benchmarks.compare`,
    :mod:`benchmarks.peers_report`)."""
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["compare"]:
        return compare.main(argv[1:])
    if argv[:1] == ["peers"]:
        return peers_report.main(argv[1:])
    p = parser()
    args = p.parse_args(argv)
    _check_robot_options(p, args)
    try:  # an error of the environment, before any run: never recorded as a solver's failure
        check_environment()
    except statadj.InputError as exc:
        p.error(str(exc))
    full = _is_default(args)  # before _matrix: --quick fills in args.scenarios
    matrix = _matrix(p, args)
    levels = () if args.robot is None else ("robots", one_robot.robot_folder(args))
    if args.sequence is not None:
        levels = ("sequences", one_sequence.sequence_folder(args.sequence))
    out = args.out.joinpath(*levels)
    try:  # no link planted under --out is followed (issue 30)
        out = sub_folder(args.out, *levels)
    except OSError as exc:  # the level that is a link or a file is named
        where = f"{exc.filename} " if exc.filename is not None else ""
        p.error(f"argument --out: cannot create {str(out)!r}: {where}{exc.strerror or exc}")
    with ending_signals():
        return _locked(p, out, matrix, args, full)


def _locked(
    p: argparse.ArgumentParser, out: Path, matrix: Matrix, args: argparse.Namespace, full: bool
) -> int:
    """The run in ``out``, whose lock it takes; a folder it cannot use exits 2 through ``p``."""
    try:
        with FolderLock(out, wait=args.wait, on_wait=lambda m: print(m, file=sys.stderr)):
            described = {**matrix.describe(), "rerun": args.rerun}
            store = Store(out, described, rerun=args.rerun, retry=matrix.retries, warn=_warn)
            return _run(store, matrix, args, full)
    except StoreError as exc:
        p.error(str(exc))
    except OSError as exc:  # the report or a figure cannot be written: every row is kept
        where = f"{exc.filename} " if exc.filename is not None else ""
        p.error(
            f"{where}{exc.strerror or exc}: the report is not written (the finished runs are in "
            f"{out / 'bench.csv'}); make it writable, or choose another --out"
        )
    except KeyboardInterrupt:  # waiting for the folder, or writing the report
        print(f"\ninterrupted: finished runs, if any, are in {out / 'bench.csv'}", file=sys.stderr)
        return 130


def _warn(message: str) -> None:
    """Print a one-line warning on stderr, on a line of its own while a progress bar runs."""
    try:
        from tqdm import tqdm
    except ImportError:  # the report extra is absent: no bar either
        print(message, file=sys.stderr)
    else:
        tqdm.write(message, file=sys.stderr)


def _progress_bar(store: Store, keys: list):
    """A tqdm bar over ``keys`` with the skipped ones done (None without tqdm); says what it
    skips. Returns (bar, how many were skipped)."""
    skipped = sum(store.finished(k) for k in keys)
    try:
        from tqdm import tqdm

        bar = tqdm(total=len(keys), unit="run", desc="benchmark", file=sys.stderr)
    except ImportError:  # the report extra is absent: run without a bar
        bar = None
    if store.resumed:
        print(f"resuming the interrupted run {store.run_id}", file=sys.stderr)
    if skipped:
        print(
            f"{skipped} of {len(keys)} runs are already in {store.csv_path}: skipped "
            "(--rerun runs them again)",
            file=sys.stderr,
        )
        if bar is not None:
            bar.update(skipped)
    return bar, skipped


def _run(store: Store, matrix: Matrix, args: argparse.Namespace, full: bool) -> int:
    """Run the missing keys into ``store`` (whose folder the caller holds), then the report."""
    keys = matrix.keys()
    t0 = time.perf_counter()
    bar, skipped = _progress_bar(store, keys)
    runner = run_matrix if args.scheduler is None else cluster.ClusterRunner(args.scheduler)
    progress = bar.update if bar is not None else None
    try:
        runner(store, matrix, progress=progress)
        again = confirm.candidate_jobs(store.matrix_rows(keys), matrix)
        if args.repeats > 1 and bar is not None:
            bar.total += (args.repeats - 1) * sum(map(len, again.values()))
            bar.refresh()
        confirm.run_repeats(store, matrix, again, args.repeats, runner, progress)
    except KeyboardInterrupt:
        print(
            f"\ninterrupted: finished runs are in {store.csv_path}; run the same command "
            "again to resume",
            file=sys.stderr,
        )
        return 130
    finally:
        if bar is not None:
            bar.close()
    store.complete()
    wall = time.perf_counter() - t0
    keys += confirm.repeat_keys(store, matrix, args.repeats)
    results = Results.from_rows(store.matrix_rows(keys))
    _write_report(store, results, matrix, args.seed, wall, full, skipped)
    out = store.out_dir
    failed = len(results.failed())
    saved = store.failure_files(results.failed().records())  # not a folder: the files saved
    saved = f"; {len(saved)} failure QP(s) in {out / 'failures'}" if saved else ""
    print(
        f"{len(results)} runs ({failed} failed) in {out / 'bench.csv'}; report {out / 'bench.md'}"
        + saved
    )
    return 0


def _write_report(
    store: Store, results: Results, matrix: Matrix, seed: int, wall: float, full: bool, resumed: int
) -> None:
    """bench.md and the figures of ``results`` into the store's folder."""
    out = store.out_dir
    traces = store.traces(results.on([ACCURACY_SCENARIO]).records())
    conds = {c.name: c.cond for c in conditioned_scenarios(seed)}
    figures = write_figures(results, traces, out, list(matrix.presets), conds)
    write_report(
        results, out / "bench.md", wall_time=wall, full=full, resumed=resumed, figures=figures
    )


if __name__ == "__main__":
    sys.exit(main())
