"""Every description of a solver is its registry entry's: ``statadj solvers`` prints it and the
README's solver table repeats it, word for word."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from statadj.cli import main
from statadj.solvers import solver_specs
from statadj.solvers.backends import BACKENDS

ROOT = Path(__file__).resolve().parents[1]


def readme_solver_rows() -> dict[str, str]:
    """Solver name → the "what" cell of its row in the README's solver table (code marks off)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    table = text.split("\n| name | what |\n|---|---|\n", 1)[1].split("\n\n", 1)[0]
    rows = {}
    for line in table.splitlines():
        names, what = line.strip("| ").split(" | ")
        for name in re.findall(r"`([^`]+)`", names):
            assert name not in rows, f"{name} has two rows"
            rows[name] = what.replace("`", "")
    return rows


def test_the_readme_table_is_the_registry():
    specs = {s.name: s.description for s in solver_specs() if s.name in _known()}
    assert readme_solver_rows() == specs


def _known() -> set[str]:
    """The solvers statadj registers at import (not the ones discovered on this machine)."""
    qpsolvers = (r.name for r in BACKENDS.values() if r.qpsolvers)
    return {"e47", "exact", *qpsolvers, *(r.native_name for r in BACKENDS.values() if r.native)}


def test_statadj_solvers_prints_the_registry(capsys):
    assert main(["solvers"]) == 0
    lines = capsys.readouterr().out.splitlines()[1:]
    printed = {line.split()[0]: line for line in lines}
    for spec in solver_specs():
        assert printed[spec.name].endswith("  " + spec.description), spec.name


def test_every_solver_is_described():
    assert all(s.description for s in solver_specs())


@pytest.mark.parametrize("name", ["e47", "exact"])
def test_both_of_statadj_s_solvers_take_any_spd_w(name):
    (spec,) = [s for s in solver_specs() if s.name == name]
    assert re.search(r"any (other )?SPD W", spec.description)
    assert "only" not in spec.description


def test_no_description_anywhere_limits_exact_to_a_diagonal_w():
    """The words the CLI once printed for ``exact`` are gone from the code and the README."""
    texts = [
        ROOT / "README.md",
        *(ROOT / "statadj").rglob("*.py"),
        *(ROOT / "benchmarks").rglob("*.py"),
    ]
    stale = [p.name for p in texts if "diagonal W only" in p.read_text(encoding="utf-8")]
    assert stale == []
