"""SolverError.save, io.replay.load_failure (replayable failures), MissingDependencyError (#13)."""

import pickle

import numpy as np
import pytest

from statadj import BoundQP, InputError, SolverError, simulate
from statadj.exceptions import MissingDependencyError
from statadj.io.replay import load_failure
from statadj.model.paper import THETA0, THETA_D
from statadj.optional import require


def _failure():
    """A real failure: the benchmark's test solver `wrong` answers x = 0 at step 1."""
    import tests.bench_plugin  # noqa: F401 - registers `wrong`

    with pytest.raises(SolverError) as info:
        simulate(THETA0, THETA_D, solver="wrong", duration=0.05)
    return info.value


def test_saved_failure_loads_back_with_its_metadata(tmp_path):
    err = _failure()
    assert err.step == 1 and err.status == "invalid" and err.qp is not None
    path = err.save(tmp_path / "f.npz", preset="high", scenario="situation-2")
    assert path == tmp_path / "f.npz" and path.exists()
    back = load_failure(path)
    assert (back.solver, back.step, back.status, str(back)) == (
        "wrong",
        1,
        "invalid",
        str(err),
    )
    for name in ("W", "z", "lower", "upper"):
        np.testing.assert_array_equal(getattr(back.qp, name), getattr(err.qp, name))
    assert back.details["preset"] == "high" and back.details["scenario"] == "situation-2"
    assert back.details["violation"] == err.details["violation"]


def test_saved_failure_is_a_qpsolvers_problem_file(tmp_path):
    qpsolvers = pytest.importorskip("qpsolvers")
    err = _failure()
    problem = qpsolvers.Problem.load(err.save(tmp_path / "f.npz"))
    assert problem.G is None and problem.h is None and problem.A is None and problem.b is None
    np.testing.assert_array_equal(problem.P, err.qp.W)
    np.testing.assert_array_equal(problem.lb, err.qp.lower)
    # ... and a file qpsolvers saved loads as a failure of an unknown solver.
    problem.save(str(tmp_path / "p.npz"))
    loaded = load_failure(tmp_path / "p.npz")
    assert loaded.solver == "unknown" and loaded.step is None
    np.testing.assert_array_equal(loaded.qp.z, err.qp.z)


def test_solver_error_survives_pickling():  # the benchmark's workers send it to the parent
    err = pickle.loads(pickle.dumps(_failure()))
    assert err.solver == "wrong" and err.step == 1 and isinstance(err.qp, BoundQP)
    missing = pickle.loads(pickle.dumps(MissingDependencyError("m", module="x", extra="report")))
    assert (str(missing), missing.module, missing.extra) == ("m", "x", "report")


def test_save_without_a_qp_and_bad_files_are_input_errors(tmp_path):
    with pytest.raises(InputError, match="carries no QP"):
        SolverError("x", solver="s").save(tmp_path / "x.npz")
    with pytest.raises(InputError, match="no such file"):
        load_failure(tmp_path / "absent.npz")
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(InputError, match="is not a saved QP"):
        load_failure(tmp_path / "text.npz")
    np.savez(tmp_path / "other.npz", a=np.ones(2))
    with pytest.raises(InputError, match="holds no QP"):
        load_failure(tmp_path / "other.npz")
    np.savez(tmp_path / "lin.npz", P=np.eye(2), q=np.ones(2), G=np.eye(2), h=np.ones(2))
    with pytest.raises(InputError, match="linear constraints"):
        load_failure(tmp_path / "lin.npz")


def test_require_names_the_extra():
    with pytest.raises(MissingDependencyError) as info:
        require("statadj_no_such_package.pyplot", "report", "the verify figure")
    assert str(info.value) == (
        "the verify figure needs statadj_no_such_package, which is not installed: "
        "pip install 'statadj[report]'"
    )
    assert info.value.extra == "report" and info.value.module == "statadj_no_such_package"
    assert isinstance(info.value, ImportError)
    assert require("numpy.linalg", "core", "x").__name__ == "numpy.linalg"
