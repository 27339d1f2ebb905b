"""Every bad input gives a clear error: from the library an exception, from the CLI one line."""

from pathlib import Path

import numpy as np
import pytest

from statadj import InputError, SolverError, UnknownSolverError, simulate
from statadj.cli import main
from statadj.model.paper import THETA0, THETA_D
from statadj.qp.problem import BoundQP, QPResult, Solver, Status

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


THREE_LINK_URDF = Path(__file__).parent / "data" / "three_link.urdf"
THETA0_TEXT = "1.2219,0.3491,0.5062,0.0611,0.0349"
VERIFY = ["verify", "--n", "2", "--out", "{tmp}"]
SWEEP = ["sweep", "--n", "2", "--out", "{tmp}/sweep"]
EXPORT = ["export", "--out", "{tmp}"]
REPLAY = ["replay", "{saved}"]

#: Each bad command line of every subcommand, with what its one-line message must say (and the
#: module it needs, if any). ``{tmp}`` is a fresh folder, ``{saved}`` a failure QP saved in it.
CLI_BAD = {
    "theta0 outside limits": (
        ["simulate", "--theta0", THETA0_TEXT + ",2.0"],
        "theta0[5] = 2 rad is outside its limits",
    ),
    "theta_d outside limits": (
        ["simulate", "--theta-d", "9,0.3491,0.26,0.26,0.26,0.26"],
        "theta_d[0] = 9 rad is outside",
    ),
    "wrong length": (["simulate", "--theta0", "1,2,3"], "theta0 must have shape (6,)"),
    "NaN": (["simulate", "--theta0", "nan,0.3491,0.5062,0.0611,0.0349,0.0349"], "theta0[0] must"),
    "inf": (["simulate", "--theta-d", "0.3491,0.3491,0.26,0.26,0.26,inf"], "theta_d[5] must be"),
    "not numbers": (["simulate", "--theta0", "a,b,c,d,e,f"], "expected comma-separated numbers"),
    "lam": (["simulate", "--lam", "0"], "lam must be a finite number > 0"),
    "tau": (["simulate", "--tau", "-1"], "tau must be a finite number > 0"),
    "h": (["simulate", "--h", "0"], "h must be a finite number > 0"),
    "kappa": (["simulate", "--kappa", "-4"], "kappa must be a finite number > 0"),
    "kappa h": (["simulate", "--kappa", "150"], "kappa * h = 1.5 must be <= 1"),
    "lam not a number": (["simulate", "--lam", "fast"], "argument --lam: invalid float value"),
    "unknown solver": (["simulate", "--solver", "nosuch"], "unknown solver 'nosuch'; available"),
    "duration": (["simulate", "--duration", "0"], "duration must be a finite number > 0"),
    "preset": (["simulate", "--preset", "ultra"], "unknown preset 'ultra'; allowed: default, high"),
    "unknown robot": (
        ["simulate", "--robot", "puma"],
        "argument --robot: --robot must be mdpr, panda, ur5 or urdf:PATH, got 'puma'",
    ),
    "unknown weight": (["simulate", "--weight", "mass"], "--weight must be identity or inertia"),
    "urdf without a path": (["simulate", "--robot", "urdf:"], "needs a path after 'urdf:'"),
    "urdf file missing": (["simulate", "--robot", "urdf:{tmp}/none.urdf"], "no URDF file at"),
    "urdf theta0 length": (
        ["simulate", "--robot", "urdf:{urdf}", "--theta0", "0,0,0,0,0,0"],
        "theta0 must have shape (3,)",
        "pinocchio",
    ),
    "pulses on a urdf": (
        ["pulses", "--robot", "urdf:{urdf}", "--out", "{tmp}/p.csv"],
        "pulses works for the MDPR only (its servo and stepping motors, Eqs. 23-24); got --robot "
        "three_link",
        "pinocchio",
    ),
    "verify n": ([*VERIFY, "--n", "0"], "n must be an integer >= 1, got 0"),
    "verify seed": ([*VERIFY, "--seed", "-1"], "seed must be an integer >= 0, got -1"),
    "verify lam": ([*VERIFY, "--lam", "1", "0"], "lam must be a finite number > 0, got 0.0"),
    "verify tau": ([*VERIFY, "--tau", "0.333"], "must be a positive whole multiple of h"),
    "verify n not a number": ([*VERIFY, "--n", "many"], "argument --n: invalid int value"),
    "verify weight": ([*VERIFY, "--weight", "mass"], "--weight must be identity or inertia"),
    "sweep lam": ([*SWEEP, "--lam", "0"], "lam must be a finite number > 0, got 0.0"),
    "sweep tau": ([*SWEEP, "--tau", "0.333"], "tau = 0.333 s must be a positive whole multiple"),
    "sweep kappa twice": ([*SWEEP, "--kappa", "1", "1"], "kappa lists 1.0 twice"),
    "sweep lam not a number": ([*SWEEP, "--lam", "x"], "argument --lam: invalid float value: 'x'"),
    "sweep cluster and scheduler": (
        [*SWEEP, "--cluster", "local:2", "--scheduler", "tcp://127.0.0.1:1"],
        "not allowed with",
    ),
    "sweep cluster": ([*SWEEP, "--cluster", "tcp://1.2.3.4:1"], "--cluster must be local or"),
    "sweep threads": ([*SWEEP, "--threads", "many"], "expected an integer or auto, got 'many'"),
    "export scenario": ([*EXPORT, "--scenarios", "situation-9"], "unknown scenario 'situation-9'"),
    "export no scenario": ([*EXPORT, "--scenarios", ","], "--scenarios is empty"),
    "export scenarios and task": (
        [*EXPORT, "--scenarios", "situation-2", "--lam", "2"],
        "cannot be combined with the task options (--lam)",
    ),
    "export stride": ([*EXPORT, "--stride", "0"], "stride must be >= 1"),
    "export name": ([*EXPORT, "--name", "Bad-Name"], "lowercase Python identifier"),
    "export format": ([*EXPORT, "--format", "mps"], "invalid choice: 'mps'"),
    "replay solver": ([*REPLAY, "--solver", "nosuch"], "unknown solver 'nosuch'"),
    "replay preset": ([*REPLAY, "--solver", "e47", "--preset", "ultra"], "unknown preset 'ultra'"),
    "replay no solver": (["replay", "{saved}"], "the following arguments are required: --solver"),
    "replay missing file": (["replay", "{tmp}/none.npz", "--solver", "e47"], "no such file"),
}


@pytest.mark.parametrize("case", sorted(CLI_BAD))
def test_cli_rejects_in_one_line(case, tmp_path, capsys):
    argv, says, *needs = CLI_BAD[case]
    for module in needs:
        pytest.importorskip(module)
    qp = BoundQP(np.eye(2), np.array([0.5, -0.2]), -np.ones(2), np.ones(2))
    saved = SolverError("invalid answer", solver="wrong", qp=qp).save(tmp_path / "saved.npz")
    where = {"tmp": tmp_path, "saved": saved, "urdf": THREE_LINK_URDF}
    before = sorted(tmp_path.rglob("*"))
    assert main([a.format(**where) for a in argv]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("statadj: error: "), err
    assert says in lines[0], err
    assert sorted(tmp_path.rglob("*")) == before  # refused before writing anything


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
