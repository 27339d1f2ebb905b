"""``statadj verify``: run many random adjustments batched and check every guarantee at every
step.
"""

from __future__ import annotations

from statadj.cli.args import add_command, keywords
from statadj.cli.paths import check_out_folder
from statadj.optional import require
from statadj.runs.options import locked
from statadj.verify import verify
from statadj.verify.options import add_options
from statadj.verify.report import write


def add_parser(sub) -> None:
    add_options(add_command(sub, "verify", __doc__, run))


def run(args) -> int:
    require("matplotlib", "report", "statadj verify (for verify.png)")  # before the long run
    check_out_folder(args.out)
    result = verify(**keywords(verify, args, robot=locked(args.robot, args.lock)))
    for v in result.violations:
        print(v.describe())
    b = result.batch
    print(
        f"{b.m} scenarios, {b.solves:,} QP solves in {result.wall_time:.2f} s "
        f"({result.solves_per_second:,.0f} solves/s), peak RSS {result.max_rss / 2**20:.0f} MB"
    )
    md, png = write(result, args.out)
    verdict = "all guarantees hold" if result.passed else f"{len(result.violations)} violating"
    print(f"{verdict}; report written to {md} and {png}")
    return 0 if result.passed else 1
