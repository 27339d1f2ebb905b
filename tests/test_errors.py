"""Every bad input gives a clear error: from the library an exception, from the CLI one line."""

import numpy as np
import pytest

from statadj import InputError, SolverError, UnknownSolverError, simulate
from statadj.cli import main
from statadj.paper import THETA0, THETA_D
from statadj.qp import QPResult, Solver, Status

BAD_CALLS = {
    "theta0 outside limits": (dict(theta0=THETA0 + [0, 0, 0, 0, 0, 1.0]), "theta0\\[5\\]"),
    "theta_d outside limits": (dict(theta_d=np.r_[5.0, THETA_D[1:]]), "theta_d\\[0\\]"),
    "theta0 wrong length": (dict(theta0=THETA0[:5]), "shape \\(6,\\)"),
    "theta_d wrong length": (dict(theta_d=np.r_[THETA_D, 0.1]), "shape \\(6,\\)"),
    "theta0 NaN": (dict(theta0=np.r_[np.nan, THETA0[1:]]), "finite"),
    "theta_d inf": (dict(theta_d=np.r_[THETA_D[:5], np.inf]), "finite"),
    "theta0 not numbers": (dict(theta0="abc"), "theta0"),
    "lam zero": (dict(lam=0.0), "lam"),
    "lam negative": (dict(lam=-1.0), "lam"),
    "lam NaN": (dict(lam=float("nan")), "lam"),
    "tau zero": (dict(tau=0.0), "tau"),
    "tau negative": (dict(tau=-3.0), "tau"),
    "h zero": (dict(h=0.0), "h must"),
    "h negative": (dict(h=-0.01), "h must"),
    "kappa zero": (dict(kappa=0.0), "kappa"),
    "kappa negative": (dict(kappa=-4.0), "kappa"),
    "kappa h above one": (dict(kappa=200.0), "kappa \\* h"),
    "duration negative": (dict(duration=-1.0), "duration"),
    "duration not a multiple of h": (dict(duration=1.005), "multiple of h"),
    "unknown solver": (dict(solver="nosuch"), "unknown solver 'nosuch'; available: e47"),
    "solver not a name": (dict(solver=42), "solver must be"),
}


@pytest.mark.parametrize("case", sorted(BAD_CALLS))
def test_library_rejects(case):
    kwargs, match = BAD_CALLS[case]
    kwargs = {"theta0": THETA0, "theta_d": THETA_D, **kwargs}
    with pytest.raises(InputError, match=match):
        simulate(kwargs.pop("theta0"), kwargs.pop("theta_d"), **kwargs)


def test_unknown_solver_is_its_own_type():
    with pytest.raises(UnknownSolverError):
        simulate(THETA0, THETA_D, solver="nosuch")


#: Each bad command line, with what its one-line message must say.
CLI_BAD = {
    "theta0 outside limits": (
        ["--theta0", "1.2219,0.3491,0.5062,0.0611,0.0349,2.0"],
        "theta0[5] = 2 rad is outside its limits",
    ),
    "theta_d outside limits": (
        ["--theta-d", "9,0.3491,0.26,0.26,0.26,0.26"],
        "theta_d[0] = 9 rad is outside",
    ),
    "wrong length": (["--theta0", "1,2,3"], "theta0 must have shape (6,)"),
    "NaN": (["--theta0", "nan,0.3491,0.5062,0.0611,0.0349,0.0349"], "theta0[0] must be finite"),
    "inf": (["--theta-d", "0.3491,0.3491,0.26,0.26,0.26,inf"], "theta_d[5] must be finite"),
    "not numbers": (["--theta0", "a,b,c,d,e,f"], "expected comma-separated numbers"),
    "lam": (["--lam", "0"], "lam must be a finite number > 0"),
    "tau": (["--tau", "-1"], "tau must be a finite number > 0"),
    "h": (["--h", "0"], "h must be a finite number > 0"),
    "kappa": (["--kappa", "-4"], "kappa must be a finite number > 0"),
    "kappa h": (["--kappa", "150"], "kappa * h = 1.5 must be <= 1"),
    "lam not a number": (["--lam", "fast"], "argument --lam: invalid float value"),
    "unknown solver": (["--solver", "nosuch"], "unknown solver 'nosuch'; available: e47"),
    "duration": (["--duration", "0"], "duration must be a finite number > 0"),
    "preset": (["--preset", "ultra"], "unknown preset 'ultra'; allowed: default, high"),
}


@pytest.mark.parametrize("case", sorted(CLI_BAD))
def test_cli_rejects_in_one_line(case, capsys):
    args, says = CLI_BAD[case]
    assert main(["simulate", *args]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("statadj: error: "), err
    assert says in lines[0], err


def test_cli_unknown_command(capsys):
    assert main(["nosuch"]) == 2
    assert capsys.readouterr().err.startswith("statadj: error: ")


class _Stuck(Solver):
    name = "stuck"

    def solve(self, qp):
        return QPResult(np.zeros(qp.n), 7, Status.MAX_ITER, 0.0)


def test_solver_failure_is_raised_with_context():
    with pytest.raises(SolverError) as info:
        simulate(THETA0, THETA_D, solver=_Stuck())
    err = info.value
    assert err.solver == "stuck" and err.step == 0 and err.status == "max_iter"
    assert err.qp is not None and err.qp.n == 6
    assert "step 0" in str(err)
