"""The benchmark's policy (benchmarks/policy.py): one table, keyed by registered names, and every
solver either in the default matrix or saying why not; the library states no policy."""

from __future__ import annotations

import pytest

import statadj
from benchmarks.matrix import routes, slices
from benchmarks.options import default_solvers
from benchmarks.policy import DISCOVERED, POLICY, Policy, Treatment, exclusion, reason, treatment
from statadj.solvers import SolverSpec, solver_specs
from statadj.solvers.backends import BACKENDS
from tests.solver_registry import with_solvers


def test_the_policy_names_only_registered_solvers_or_backends():
    names = {s.name for s in solver_specs()} | set(BACKENDS)
    assert set(POLICY) <= names, sorted(set(POLICY) - names)
    assert all(isinstance(p, Policy) and p.why for p in POLICY.values())


def test_every_listed_solver_is_in_the_default_matrix_or_says_why_not():
    matrix = default_solvers()
    for spec in solver_specs():
        why = exclusion(spec.name)
        assert (spec.name in matrix) == (not why), (spec.name, why)
        if why:  # the oracle, one not installed or unusable here, one with no module
            assert spec.name == "exact" or not spec.installed or spec.discovered, spec.name


def test_a_slow_backend_gets_a_decision_of_the_policy():
    """A backend whose calls are slow (a solver fact) is treated by the policy: a newly added
    slow backend cannot reach the whole default matrix unnoticed."""
    slow = {row.name for row in BACKENDS.values() if row.identity.slow}
    assert slow
    for name in slow:
        assert treatment(name) is not None, name
        assert POLICY[name].treatment in (Treatment.SLICE, Treatment.LEFT_OUT), name


def test_the_policy_reaches_both_adapters_of_a_backend_and_the_matrix():
    installed = [s.name for s in solver_specs() if s.installed]
    for backend in ("qpax", "qtqp", "jaxopt_osqp"):
        adapters = {backend, f"{backend}.native"} & set(installed)
        assert adapters <= slices(installed), backend
        assert all(reason(a, Treatment.SLICE) == POLICY[backend].why for a in adapters)
    one = {name for name, p in POLICY.items() if p.treatment is Treatment.ONE_PRESET}
    assert one & set(installed) <= routes(installed)
    assert reason("e47", Treatment.SLICE) == "" and treatment("e47.engine") is None


def test_a_solver_unusable_here_says_why_it_is_left_out(monkeypatch):

    spec = next(s for s in solver_specs() if s.name == "gurobi")
    broken = type(spec)(**{**spec.__dict__, "unusable": lambda: "no licence (test)"})
    with_solvers(monkeypatch, broken)
    if broken.missing:
        pytest.skip("gurobipy is not installed")
    assert exclusion("gurobi") == "installed but unusable here: no licence (test)"


def test_a_discovered_backend_is_left_out_and_an_absent_one_says_how_to_install(monkeypatch):

    found = SolverSpec("foundqp", lambda **o: None, "foundqp", "numpy", discovered=True)
    absent = SolverSpec("absent", lambda **o: None, "absent-pkg", "statadj_no_such", extra="x")
    with_solvers(monkeypatch, found, absent)
    assert exclusion("foundqp") == DISCOVERED.why and "--solvers" in DISCOVERED.why
    assert exclusion("absent") == (
        "not installed here (statadj_no_such missing: pip install 'statadj[x]')"
    )
    with pytest.raises(KeyError, match="'nosuch' is not a registered solver"):
        exclusion("nosuch")


def test_statadj_solvers_states_solver_facts_not_the_benchmarks_policy(capsys):
    from statadj.cli import main

    assert main(["solvers"]) == 0
    out = capsys.readouterr().out
    assert "benchmark" not in out.lower() and "--solvers" not in out
    slow = [s for s in solver_specs() if s.slow]
    assert "Slow (a call costs a 10 ms sampling gap or more):" in out
    assert all(f"  {s.name}: {s.slow}" in out for s in slow)
    assert statadj.available_solvers()  # the table itself: tests/test_registry.py
