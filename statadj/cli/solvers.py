"""``statadj solvers``: list every solver: installed or not, version, warm start, extra; then
those whose calls are slow, and those installed but unusable here, and why."""

from __future__ import annotations

from statadj.cli.args import add_command
from statadj.solvers import solver_specs


def add_parser(sub) -> None:
    add_command(sub, "solvers", __doc__, run)


def run(args) -> int:
    specs = solver_specs()
    rows = [("name", "installed", "version", "warm", "extra", "what")]
    for spec in specs:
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
    _notes("Slow (a call costs a 10 ms sampling gap or more):", [(s.name, s.slow) for s in specs])
    _notes("Installed but unusable here:", [(s.name, s.unusable_reason) for s in specs])
    return 0


def _notes(title: str, notes: list[tuple[str, str]]) -> None:
    """``title``, then one line per solver of ``notes`` with a note."""
    notes = [(name, note) for name, note in notes if note]
    if notes:
        print(title)
        for name, note in notes:
            print(f"  {name}: {note}")
