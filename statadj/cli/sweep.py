"""``statadj sweep``: run a parameter grid × N random start/goal pairs in chunks (in-process or
on Dask), write Parquet and sweep.md.
"""

from __future__ import annotations

import sys

from statadj.cli.args import add_command, keywords
from statadj.exceptions import InputError
from statadj.sweep.options import add_options
from statadj.sweep.report import write
from statadj.sweep.run import sweep


def add_parser(sub) -> None:
    add_options(add_command(sub, "sweep", __doc__, run))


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
