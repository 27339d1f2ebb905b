"""``statadj solvers``: list every solver: installed or not, version, warm start, extra; then
every one the benchmark's default matrix leaves out, and why."""

from __future__ import annotations

from statadj.cli.args import add_command
from statadj.solvers import bench_exclusion, discover_qpsolvers_backends, solver_specs


def add_parser(sub) -> None:
    add_command(sub, "solvers", __doc__, run)


def run(args) -> int:
    discover_qpsolvers_backends()
    rows = [("name", "installed", "version", "warm", "extra", "what")]
    for spec in solver_specs():
        installed = spec.installed
        rows.append(
            (
                spec.name,
                "yes" if installed else "no",
                (spec.version or "-") if installed else "-",
                "yes" if spec.warm_starts else "no",
                spec.extra or "-",
                spec.description,
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r[:5], widths, strict=True)) + "  " + r[5])
    left_out = [(s.name, bench_exclusion(s.name)) for s in solver_specs()]
    left_out = [(name, why) for name, why in left_out if why]
    if left_out:
        print("Not in the benchmark's default matrix (python -m benchmarks without --solvers):")
        for name, why in left_out:
            print(f"  {name}: {why}")
    return 0
