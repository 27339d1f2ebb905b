"""Every backend module is registered, has its extra, is documented, and says what it can do."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import numpy as np
import pytest
import tomllib

import statadj
from statadj.solvers import solver_specs
from statadj.solvers.backends import BACKENDS, builtin_modules
from statadj.solvers.backends.base import Backend, NativeSolver, Starts
from tests.solver_registry import with_solvers

from .test_descriptions import readme_solver_rows

ROOT = Path(__file__).resolve().parents[1]
EXTRAS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
MODULES = builtin_modules()


@pytest.mark.parametrize("module", MODULES)
def test_every_module_declares_one_registered_documented_backend(module):
    row = importlib.import_module(module).BACKEND
    assert isinstance(row, Backend) and BACKENDS[row.name] is row
    assert module.rsplit(".", 1)[1] == row.name + "_"  # one module per backend, named after it
    specs = {s.name: s for s in solver_specs()}
    names = [row.name] * row.identity.qpsolvers + ([row.native_name] if row.identity.native else [])
    readme = readme_solver_rows()
    for name in names:
        assert specs[name].extra == row.identity.extra == row.name, name
        assert name in readme, f"{name} has no row in the README's solver table"
    # Its extra, named after it, installs its package, and `backends` includes that extra.
    assert row.identity.package.lower() in " ".join(EXTRAS[row.identity.extra]).lower()
    assert row.identity.extra in " ".join(EXTRAS["backends"])
    assert isinstance(row.starts.native, Starts)
    if row.identity.native is not None:
        assert issubclass(row.identity.native, NativeSolver)
        assert row.starts.native.updates, "a native adapter says what it updates in place"
        for name in names:
            assert specs[name].backend == row.name and specs[name].slow == row.identity.slow


def test_the_new_backends_have_modules():
    assert {"gurobi", "pyqpmad", "kvxopt", "qtqp", "qpax", "jaxopt_osqp"} <= set(BACKENDS)
    assert {"gurobi.native", "pyqpmad.native", "qtqp.native"} <= {
        r.native_name for r in BACKENDS.values()
    }


def test_declare_writes_nothing_onto_the_adapter_class():
    for row in BACKENDS.values():
        if row.identity.native is not None:
            assert not {"row", "backend", "name"} & set(vars(row.identity.native)), row.name


def test_a_native_adapter_is_built_with_its_row():
    row = BACKENDS["quadprog"]
    if "quadprog.native" not in statadj.available_solvers():
        pytest.skip("quadprog is not installed")
    solver = row.identity.native(row, preset="low")
    assert solver.row is row and solver.name == "quadprog.native" and solver.preset == "low"
    assert solver.start == row.starts.native.arms[0]


def test_no_adapter_shares_mutable_defaults():
    for row in BACKENDS.values():
        if row.identity.native is not None:
            with pytest.raises(TypeError):
                # read-only: no instance changes another's
                row.identity.native.defaults["verbose"] = True


@pytest.mark.parametrize("name", ["jaxopt_osqp", "qpax"])
def test_the_jax_backends_run_in_double_precision_and_say_they_are_slow(name):
    row = BACKENDS[name]
    assert (
        row.identity.prepare is not None
        and "JAX" in row.identity.slow
        and "every call" in row.identity.slow
    )
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed")
    statadj.make_solver(name, preset="high")
    import jax

    assert jax.config.jax_enable_x64


def test_a_backend_without_a_licence_is_skipped_with_a_reason(monkeypatch):

    spec = next(s for s in solver_specs() if s.name == "gurobi")
    broken = type(spec)(**{**spec.__dict__, "unusable": lambda: "no licence (test)"})
    with_solvers(monkeypatch, broken)
    if broken.missing:
        pytest.skip("gurobipy is not installed")
    assert "gurobi" not in statadj.available_solvers()
    assert broken.unusable_reason == "no licence (test)"
    with pytest.raises(statadj.SolverNotInstalledError, match="cannot run here: no licence"):
        statadj.make_solver("gurobi")


def test_the_module_docstrings_say_how_the_box_goes_in():
    for module in MODULES:
        doc = importlib.import_module(module).__doc__ or ""
        assert re.search(r"box|bounds", doc), module


def test_a_backend_that_takes_no_box_only_problem_gets_the_box_as_g_and_h(monkeypatch):
    """No backend here needs it with qpsolvers 4.13 (it converts the box itself for kvxopt, qtqp,
    qpax and jaxopt_osqp), but a module may say so: the finite bounds then go in as G x ≤ h and
    the answer and its multipliers are the same."""
    import dataclasses

    from statadj import BoundQP
    from statadj.solvers import backends
    from statadj.solvers.exact import exact_solution
    from statadj.solvers.qpsolvers_ import QpsolversSolver

    if "clarabel" not in statadj.available_solvers():
        pytest.skip("clarabel is not installed")
    clarabel = BACKENDS["clarabel"]
    options = dataclasses.replace(clarabel.options, box_as_inequalities=True)
    row = dataclasses.replace(clarabel, options=options)
    table = dict(BACKENDS, clarabel=row)
    monkeypatch.setattr("statadj.solvers.qpsolvers_.BACKENDS", table)
    monkeypatch.setattr(backends, "BACKENDS", table)
    solver = QpsolversSolver("clarabel", preset="high")
    lower = np.array([-1.0, -np.inf, 0.0, -0.5])
    upper = np.array([1.0, 0.5, 0.0, np.inf])
    qp = BoundQP(np.eye(4), np.array([3.0, -2.0, 1.0, 0.25]), lower, upper)
    result = solver.solve(qp)
    np.testing.assert_allclose(result.x, exact_solution(qp), atol=1e-7)
    assert result.dual_residual < 1e-6
