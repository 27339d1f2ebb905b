"""``statadj sweep``: run a parameter grid × N random start/goal pairs in chunks (in-process or
on Dask), write Parquet and sweep.md.
"""

from __future__ import annotations

import argparse
import sys

from statadj.cli.args import add_command, add_step_options, add_tol_option, default_of, keywords
from statadj.exceptions import InputError
from statadj.solvers.e47 import DEFAULT_MAX_ITER
from statadj.sweep.grid import GRID_AXES
from statadj.sweep.report import write
from statadj.sweep.run import sweep


def add_parser(sub) -> None:
    p = add_command(sub, "sweep", __doc__, run)
    p.add_argument("--n", type=int, required=True, help="random start/goal pairs per grid point")
    for axis in GRID_AXES:
        p.add_argument(
            f"--{axis.name}",
            type=float,
            nargs="+",
            default=None,
            metavar="V",
            help=f"values of {axis.name}, {axis.unit} ({' '.join(f'{v:g}' for v in axis.default)})",
        )
    seed, chunk = default_of(sweep, "seed"), default_of(sweep, "chunk")
    p.add_argument("--seed", type=int, default=seed, help=f"seed of the random pairs ({seed})")
    p.add_argument("--chunk", type=int, default=chunk, help=f"rows per chunk and file ({chunk})")
    add_step_options(p, kappa=False)  # κ is an axis of the grid
    add_tol_option(p)
    p.add_argument(
        "--max-iter", type=int, default=DEFAULT_MAX_ITER, help="E47 iterations per step, at most"
    )
    p.add_argument(
        "--threads",
        type=_threads,
        default=1,
        metavar="N|auto",
        help="numba threads per chunk (1); auto: every core, shared among a machine's workers",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--cluster",
        metavar="local[:K]",
        help="start a Dask LocalCluster of K worker processes (default K: CPU count)",
    )
    where.add_argument(
        "--scheduler", metavar="ADDRESS", help="use the Dask cluster at ADDRESS (tcp://HOST:PORT)"
    )
    p.add_argument("--out", required=True, help="folder of the Parquet chunks (resumable)")
    p.add_argument(
        "--report", default=None, help="folder for sweep.md and sweep.png (default: --out)"
    )


def _threads(text: str) -> int | None:
    if text == "auto":
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer or auto, got {text!r}") from None


def run(args) -> int:
    if args.cluster is not None and not args.cluster.startswith("local"):
        raise InputError(f"--cluster must be local or local:K, got {args.cluster!r}")

    def progress(done: int, total: int) -> None:
        print(f"\rchunks written: {done}/{total}", end="", file=sys.stderr, flush=True)

    try:
        result = sweep(
            **keywords(sweep, args, cluster=args.cluster or args.scheduler, progress=progress)
        )
    except KeyboardInterrupt:
        print(f"\ninterrupted: finished chunks are in {args.out}; rerun to resume", file=sys.stderr)
        return 130
    if result.written:
        print(file=sys.stderr)
    spec = result.spec
    if result.skipped:
        print(f"skipped {result.skipped} of {spec.chunks} chunks already in {result.out}")
    if result.written:
        workers = f"{result.workers} worker{'s' if result.workers > 1 else ''}"
        print(
            f"{result.rows_computed:,} adjustments ({result.solves:,} QP solves) in "
            f"{result.written} chunks on {result.where} ({workers}): "
            f"{result.wall_time:.2f} s, {result.rows_computed / result.wall_time:,.0f} "
            "adjustments/s"
        )
    md, png = write(result, args.report)
    print(f"{spec.rows:,} rows in {result.out}; report written to {md} and {png}")
    return 0
