"""The bench entries (benchmarks.bench_entries): what a row's ``solver`` names, and that no module
of benchmarks/ decides by comparing a solver's name (issue 31)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import statadj
from benchmarks.bench_entries import (
    E47,
    E47_CLOCK,
    E47_ENGINE,
    E47_ENGINE_CLOCK,
    EXACT,
    NO_CALL_CLOCK,
    ClockScope,
    bench_names,
    default_start,
    entry,
    known,
)
from benchmarks.verdict import NOT_RANKED
from statadj.solvers.backends import BACKENDS

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
#: The names entries.py exports for the entries' names (compared, they are a name test too).
NAME_CONSTANTS = {"E47", "E47_ENGINE", "EXACT", "E47_ROWS"}


def test_e47_has_two_rows_one_per_call_one_whole_run():
    call, engine = entry(E47), entry(E47_ENGINE)
    assert call.solver == engine.solver == E47 and engine.pseudo and not call.pseudo
    assert (call.scope, engine.scope) == (ClockScope.CALL, ClockScope.RUN)
    assert call.ranks and not engine.ranks and "compiled engine" in engine.unranked
    assert call.replays and not engine.replays and engine.engine and not call.engine
    assert call.own and engine.own and call.kind == engine.kind == "core"
    assert (call.clock, engine.clock) == (E47_CLOCK, E47_ENGINE_CLOCK)
    assert engine.clock.startswith(NO_CALL_CLOCK) and not call.clock.startswith(NO_CALL_CLOCK)
    assert engine.starts == ("warm",) and call.starts == ("warm", "cold")
    assert call.label and engine.label and call.label != engine.label
    assert f"`{E47_ENGINE}`" in engine.about and f"`{E47}`" in call.about


def test_the_oracle_is_shown_never_ranked_and_registry_solvers_rank():
    exact = entry(EXACT)
    assert not exact.ranks and not exact.own and exact.kind == "core" and exact.clock == ""
    assert NOT_RANKED == {E47_ENGINE: entry(E47_ENGINE).unranked, EXACT: exact.unranked}
    native, route = entry("osqp.native"), entry("osqp")
    assert (native.kind, route.kind) == ("native", "qpsolvers")
    assert native.ranks and route.ranks and not native.own and native.replays
    assert native.scope is ClockScope.CALL and native.solver == "osqp.native"
    assert native.clock == BACKENDS["osqp"].native_own_clock
    spec = {s.name: s for s in statadj.solver_specs()}["osqp.native"]
    assert native.starts == spec.starts and native.default_start == spec.starts[0]


def test_an_unknown_name_is_one_clear_error_unless_read_back_from_bench_csv():
    with pytest.raises(statadj.InputError, match=r"unknown bench entry 'e48'.*: .*e47\.engine"):
        entry("e48")
    plugin = entry("not-registered", maybe_plugin=True)  # a plugin's row, its module not imported
    assert plugin.ranks and plugin.starts == ("cold",) and plugin.clock == "" and not plugin.own
    assert default_start("not-registered") == "cold"


def test_the_pseudo_entry_follows_its_registry_solver():
    assert bench_names(["daqp", E47, EXACT]) == ["daqp", E47, E47_ENGINE, EXACT]
    assert bench_names(["daqp"]) == ["daqp"]
    names = [e.name for e in known()]
    assert names == bench_names(s.name for s in statadj.solver_specs())
    assert names.index(E47_ENGINE) == names.index(E47) + 1


def _name_literal(node: ast.AST, names: set[str]) -> bool:
    """A string literal naming a solver, or one of entries.py's name constants."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value in names
    return (
        isinstance(node, ast.Name | ast.Attribute)
        and (getattr(node, "id", None) or getattr(node, "attr", None)) in NAME_CONSTANTS
    )


def _holds_name(node: ast.AST, names: set[str]) -> bool:
    """``node`` names a solver itself, or is a tuple, list or set literal holding one."""
    if isinstance(node, ast.Tuple | ast.List | ast.Set):
        return any(_name_literal(e, names) for e in node.elts)
    return _name_literal(node, names)


def name_tests(source: str, names: set[str]) -> list[int]:
    """The lines of ``source`` that compare a solver's name: ``==``/``!=``/``is`` against a name,
    ``in`` a name or a collection of names (a name on the left of ``in`` is a lookup of that
    entry's data, not a test), or ``startswith``/``endswith`` a name."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            for op, left, right in zip(node.ops, sides[:-1], sides[1:], strict=True):
                if isinstance(op, ast.In | ast.NotIn):
                    hit = _holds_name(right, names)
                else:
                    hit = _name_literal(left, names) or _name_literal(right, names)
                if hit:
                    lines.append(node.lineno)
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr in ("startswith", "endswith")
            and any(_holds_name(a, names) for a in node.args)
        ):
            lines.append(node.lineno)
    return sorted(set(lines))


def _solver_names() -> set[str]:
    registry = {s.name for s in statadj.solver_specs()}
    return registry | set(BACKENDS) | {E47_ENGINE}


def test_no_module_of_the_benchmark_compares_a_solver_name():
    """bench_entries spells the names and looks them up in its tables; every module asks it."""
    names = _solver_names()
    found = {
        path.name: hits
        for path in sorted(BENCHMARKS.glob("*.py"))
        if (hits := name_tests(path.read_text(encoding="utf-8"), names))
    }
    assert found == {}, f"ask benchmarks.bench_entries.entry(name) instead (module: lines): {found}"


def test_the_name_check_can_fail():
    planted = "\n".join(
        [
            "from benchmarks.bench_entries import E47_ENGINE, E47_ROWS",
            "def f(solver, r, runs, rows):",
            "    a = solver == 'e47'",  # 3
            "    b = r.rival.startswith('daqp')",  # 4
            "    c = solver in ('osqp.native', 'exact')",  # 5
            "    d = solver != E47_ENGINE",  # 6
            "    e = solver in E47_ROWS",  # 7
            "    f = 'e47' in runs and solver == 'paper'",  # a lookup, and no solver's name
            "    return [x for x in rows if x['solver'] == 'e47.engine']",  # 9
        ]
    )
    assert name_tests(planted, _solver_names()) == [3, 4, 5, 6, 7, 9]
