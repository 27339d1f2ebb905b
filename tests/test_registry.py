"""The registry: one naming scheme, installed or not, and the errors for a missing solver."""

import pytest

import statadj
from statadj import SolverNotInstalledError, UnknownSolverError
from statadj.cli import main
from statadj.model.paper import THETA0, THETA_D
from statadj.solvers import SolverSpec, register, solver_specs
from statadj.solvers.backends import BACKENDS
from tests.solver_registry import with_solvers

#: Every backend module's adapters, in the registry's order: the qpsolvers ones sorted by name,
#: then the natives sorted by name (the order of `statadj solvers`).
QPSOLVERS_NAMES = [b.name for b in BACKENDS.values() if b.identity.qpsolvers]
NATIVE_NAMES = [b.native_name for b in BACKENDS.values() if b.identity.native]
ALL_NAMES = ["e47", "exact", *QPSOLVERS_NAMES, *NATIVE_NAMES]


def test_every_solver_is_registered_under_its_name():
    specs = {s.name: s for s in solver_specs()}
    assert list(specs)[: len(ALL_NAMES)] == ALL_NAMES
    assert QPSOLVERS_NAMES == sorted(QPSOLVERS_NAMES) and NATIVE_NAMES == sorted(NATIVE_NAMES)
    assert {"gurobi", "pyqpmad", "kvxopt", "qtqp", "qpax", "jaxopt_osqp"} <= set(QPSOLVERS_NAMES)
    for name in QPSOLVERS_NAMES + NATIVE_NAMES:
        assert specs[name].extra == name.split(".")[0]  # the per-solver extra: statadj[osqp]
    assert specs["e47"].installed and specs["exact"].installed


@pytest.mark.parametrize("name", statadj.available_solvers())
def test_built_solver_reports_its_name_preset_and_warm_start(name):
    spec = {s.name: s for s in solver_specs()}[name]
    solver = statadj.make_solver(name, preset="mid")
    assert solver.name == name and solver.preset == "mid"
    assert solver.warm_starts == spec.warm_starts
    assert spec.version is not None


@pytest.fixture
def absent_solver(monkeypatch):

    spec = SolverSpec(
        "absent", lambda **o: None, "absent-pkg", "statadj_no_such_module", extra="backends"
    )
    with_solvers(monkeypatch, spec)
    return spec


def test_not_installed_solver_names_the_extra_and_what_is_available(absent_solver):
    assert "absent" not in statadj.available_solvers()
    with pytest.raises(SolverNotInstalledError) as info:
        statadj.simulate(THETA0, THETA_D, solver="absent")
    msg = str(info.value)
    assert "'statadj_no_such_module'" in msg and "pip install 'statadj[backends]'" in msg
    assert "available: e47, exact" in msg


def test_unknown_name_lists_what_is_available():
    with pytest.raises(UnknownSolverError, match="available: e47, exact, "):
        statadj.make_solver("nosuch.native")


def test_register_replaces_by_name(absent_solver):
    replacement = SolverSpec("absent", lambda **o: None, "statadj", "numpy")
    assert register(replacement) is replacement and replacement.installed
    assert {s.name: s for s in solver_specs()}["absent"] is replacement


def test_the_registry_is_read_only_and_register_builds_it_again(monkeypatch):
    from statadj import solvers

    with_solvers(monkeypatch)  # put back after the test
    before = solvers._specs()
    spec = SolverSpec("absent", lambda **o: None, "statadj", "numpy")
    with pytest.raises(TypeError):
        before["absent"] = spec  # a mappingproxy takes no assignment
    register(spec)
    assert solvers._specs() is not before and "absent" not in before
    assert solvers._specs()["absent"] is spec


class _Forgetful(statadj.Solver):
    """Takes a preset and a start but records neither: a factory that drops what it is handed."""

    name = "forgetful"

    def __init__(self, preset="default", start=None):
        pass

    def solve(self, qp):
        raise AssertionError("never solved")


def test_a_factory_that_drops_the_preset_is_one_clear_error(monkeypatch):

    spec = SolverSpec("forgetful", _Forgetful, "statadj", "numpy", starts=("cold", "warm"))
    with_solvers(monkeypatch, spec)
    assert statadj.make_solver("forgetful").preset == "default"  # what it does unasked
    with pytest.raises(statadj.InputError, match="built at preset 'default'.*'high'"):
        statadj.make_solver("forgetful", preset="high")
    with pytest.raises(statadj.InputError, match="start ''.*'warm' asked"):
        statadj.make_solver("forgetful", start="warm")


@pytest.mark.parametrize("name", ["e47", "exact", *statadj.available_solvers()[2:4]])
def test_the_constructor_records_the_preset_and_start_it_is_handed(name):
    spec = {s.name: s for s in solver_specs()}[name]
    for start in spec.starts:
        solver = statadj.make_solver(name, preset="low", start=start)
        assert (solver.preset, solver.start) == ("low", start)


def test_cli_lists_every_solver(capsys, absent_solver):
    assert main(["solvers"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines()[1:]}
    for name in ALL_NAMES:
        assert name in rows
    assert rows["absent"][1:3] == ["no", "-"]
    assert rows["e47"][1] == "yes" and rows["e47"][3] == "yes"
    assert rows["exact"][3] == "no"


@pytest.fixture
def fakeqp(monkeypatch):
    """qpsolvers reporting one backend more, ``fakeqp`` (quadprog under another name), and a
    registry not yet built (as in a fresh process)."""
    qpsolvers = pytest.importorskip("qpsolvers")
    if "quadprog" not in qpsolvers.available_solvers:
        pytest.skip("quadprog is not installed")
    from statadj import solvers

    monkeypatch.setattr(qpsolvers, "available_solvers", [*qpsolvers.available_solvers, "fakeqp"])
    functions = qpsolvers.solvers.solve_function
    monkeypatch.setitem(functions, "fakeqp", functions["quadprog"])
    _fresh(monkeypatch)
    yield
    solvers._found.cache_clear()  # the next test's discovery sees the real qpsolvers


def _fresh(monkeypatch) -> None:
    """The registry as in a fresh process: nothing built, nothing discovered yet."""
    from statadj import solvers

    monkeypatch.setattr(solvers, "_own", None)
    monkeypatch.setattr(solvers, "_all", None)
    solvers._found.cache_clear()


def test_a_backend_qpsolvers_reports_beyond_the_known_ones_is_registered(fakeqp):
    assert "fakeqp" in statadj.available_solvers()  # before any make_solver call
    spec = {s.name: s for s in solver_specs()}["fakeqp"]
    assert spec.discovered and spec.backend == "fakeqp" and "no preset table" in spec.description
    traj = statadj.simulate(THETA0, THETA_D, solver="fakeqp", preset="high", duration=1.0)
    assert traj.params["solver"] == "fakeqp"


def test_available_solvers_does_not_depend_on_what_was_called_before(fakeqp, monkeypatch):
    from statadj import solvers

    first = statadj.available_solvers()
    _fresh(monkeypatch)  # another fresh process
    statadj.make_solver("e47")  # a name statadj knows: no discovery needed
    assert solvers._found.cache_info().currsize == 0
    with pytest.raises(UnknownSolverError):
        statadj.make_solver("nosuch")  # was: a miss discovered (and registered) more names
    statadj.make_solver("fakeqp", preset="high")
    assert statadj.available_solvers() == first
    _fresh(monkeypatch)
    assert statadj.available_solvers() == first  # and without those calls


@pytest.mark.integration
def test_statadj_works_without_the_backends_extra():
    """With every backend unimportable, the core still runs and the backends say how to install."""
    import subprocess
    import sys

    blocked = ["qpsolvers", *(b.identity.module for b in BACKENDS.values()), "scipy.sparse"]
    code = f"""
import sys
for m in {blocked!r}:
    sys.modules[m] = None
import statadj
from statadj.model.paper import THETA0, THETA_D
assert statadj.available_solvers() == ["e47", "exact"], statadj.available_solvers()
statadj.simulate(THETA0, THETA_D, duration=0.5, preset="high")
for name, extra in [("daqp", "daqp"), ("osqp.native", "osqp")]:
    try:
        statadj.make_solver(name)
    except statadj.SolverNotInstalledError as err:
        assert f"statadj[{{extra}}]" in str(err), err
    else:
        raise AssertionError(name)
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
