"""A test's own solvers in the registry, for that test only."""

from __future__ import annotations

from statadj import solvers
from statadj.solvers import SolverSpec


def with_solvers(monkeypatch, *specs: SolverSpec) -> None:
    """Register ``specs`` (``statadj.solvers.register``); the registry is put back as it was
    after the test (``monkeypatch`` restores both of its parts)."""
    monkeypatch.setattr(solvers, "_own", solvers._owned())
    monkeypatch.setattr(solvers, "_all", None)
    for spec in specs:
        solvers.register(spec)
