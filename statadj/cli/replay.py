"""``statadj replay``: re-solve a QP saved by a failure (.npz) and print the checks.

Load a QP saved by SolverError.save (the benchmark saves one per failed run under failures/ beside
bench.csv) or by qpsolvers' Problem.save, solve it cold with --solver, and print statadj's checks
of the answer. Exit status 0 when it passes, 1 when it fails.
"""

from __future__ import annotations

from statadj.cli.args import add_command
from statadj.io.replay import replay
from statadj.runs.options import add_preset_option


def add_parser(sub) -> None:
    p = add_command(sub, "replay", __doc__, run)
    p.add_argument("file", help="the .npz file")
    p.add_argument("--solver", required=True, help="solver name (see: statadj solvers)")
    add_preset_option(p, default=None)


def printable(text: object) -> str:
    """``text`` with every non-printable character escaped (``\\x1b``, ``\\n``): what a saved
    file says is printed, never obeyed by the terminal."""
    return "".join(c if c.isprintable() else ascii(c)[1:-1] for c in str(text))


def run(args) -> int:
    r = replay(args.file, args.solver, args.preset)
    s = r.saved
    where = "" if s.step is None else f" at step {s.step}"
    said = f"saved by {printable(repr(s.solver))}{where}, status {printable(repr(s.status))}"
    print(f"{printable(args.file)}: {s.qp.n} variables; {said}")
    print(f"  {printable(s)}")
    res = r.result
    got = "raised" if res is None else f"status {res.status.value}, {res.iterations} iterations"
    print(f"re-solved with {r.solver!r} at preset {r.preset!r} (ε = {r.tolerance:g}): {got}")
    labels = {
        "violation": "bound violation",
        "dual": "dual residual",
        "gap": "complementarity gap",
        "kkt": "natural residual ‖E(x)‖∞",
        "distance": "distance to the exact optimum",
    }
    limit = r.measures.get("limit")
    for key, label in labels.items():
        if key in r.measures and not (key == "distance" and r.measures[key] < 0):
            allowed = {"violation": r.tolerance, "dual": limit, "gap": limit}.get(key)
            bound = f"  (allowed {allowed:.3g})" if allowed is not None else ""
            print(f"  {label:<31} {r.measures[key]:.3g}{bound}")
    print("passes the checks" if r.passed else f"fails the checks: {printable(r.error)}")
    return 0 if r.passed else 1
