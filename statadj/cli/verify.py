"""``statadj verify``: run many random adjustments batched and check every guarantee at every
step.
"""

from __future__ import annotations

from statadj.cli.args import (
    add_command,
    add_off_switch,
    add_robot_options,
    add_step_options,
    add_tol_option,
    default_of,
    keywords,
)
from statadj.model.paper import LAM, TAU
from statadj.optional import require
from statadj.verify import verify
from statadj.verify.report import write


def add_parser(sub) -> None:
    p = add_command(sub, "verify", __doc__, run)
    n, seed = default_of(verify, "n"), default_of(verify, "seed")
    p.add_argument("--n", type=int, default=n, help=f"number of scenarios ({n})")
    p.add_argument("--seed", type=int, default=seed, help=f"seed of the random draws ({seed})")
    p.add_argument(
        "--lam", type=float, nargs="+", default=[LAM], help=f"λ values to draw from, 1/s ({LAM:g})"
    )
    p.add_argument(
        "--tau",
        type=float,
        nargs="+",
        default=[TAU],
        help=f"τ values to draw from, s; each run lasts its τ ({TAU:g})",
    )
    add_step_options(p)
    add_robot_options(p)
    add_tol_option(p)
    p.add_argument(
        "--compare",
        type=int,
        default=default_of(verify, "compare"),
        help="scenarios re-run batched by E47 and by its batched peers for the speed ratios;"
        f" 0 skips ({default_of(verify, 'compare')})",
    )
    p.add_argument("--out", default="results", help="directory for verify.md and verify.png")
    add_off_switch(p, "progress", "no progress bar on stderr")


def run(args) -> int:
    require("matplotlib", "report", "statadj verify (for verify.png)")  # before the long run
    result = verify(**keywords(verify, args))
    for v in result.violations:
        print(v.describe())
    b = result.batch
    print(
        f"{b.m} scenarios, {b.solves:,} QP solves in {result.wall_time:.2f} s "
        f"({result.solves_per_second:,.0f} solves/s), peak RSS {result.max_rss / 2**20:.0f} MB"
    )
    if result.peers is not None:
        sample = result.peers
        for peer in sample.peers:
            print(
                f"{peer.name}: {peer.solves_per_second:,.0f} solves/s on {sample.scenarios} "
                f"scenarios (batched E47 on them: {sample.e47_solves_per_second:,.0f})"
            )
    md, png = write(result, args.out)
    verdict = "all guarantees hold" if result.passed else f"{len(result.violations)} violating"
    print(f"{verdict}; report written to {md} and {png}")
    return 0 if result.passed else 1
