import ast
import importlib.metadata
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import statadj as statadj_pkg
from statadj import MDPR
from statadj.cli import main
from statadj.model.paper import THETA0, THETA_D

THREE_LINK_URDF = Path(__file__).parent / "data" / "three_link.urdf"


def test_simulate_prints_final_errors(capsys):
    assert main(["simulate", "--solver", "e47", "--lam", "1", "--tau", "10"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.strip()[:1].isdigit()]
    errors = np.array([float(r[1]) for r in rows])
    assert errors.shape == (6,)
    np.testing.assert_allclose(errors[0], 7.40662e-5, rtol=0.03)


def test_simulate_options_and_csv(tmp_path, capsys):
    out = tmp_path / "t.csv"
    args = [
        "simulate",
        "--no-ramp",
        "--tau",
        "1",
        "--theta0",
        "0.5,0.3,0.3,0.3,0.3,0.3",
        "--theta-d",
        "0.4,0.3,0.3,0.3,0.3,0.2",
        "--duration",
        "2",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert data["t"][-1] == 2.0
    assert abs(data["theta_dot_1"][0] + 0.1) < 1e-9  # no ramp: θ̇(0) = −λ(θ0 − θd)


@pytest.mark.integration
def test_console_script_exit_status():
    ok = subprocess.run(
        [sys.executable, "-m", "statadj", "simulate", "--tau", "0.5"],
        capture_output=True,
        text=True,
    )
    assert ok.returncode == 0, ok.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "statadj", "simulate", "--lam", "-2"], capture_output=True, text=True
    )
    assert bad.returncode == 2
    assert bad.stderr.strip() == "statadj: error: lam must be a finite number > 0, got -2.0"


def test_version_prints_the_package_version(capsys):
    import statadj

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"statadj {statadj.__version__}"
    assert statadj.__version__ == importlib.metadata.version("statadj")


@pytest.mark.integration
def test_console_script_starts_without_posix_only_modules():
    """As on Windows: `resource` (and `fcntl`) absent, the CLI still starts and answers."""
    code = (
        "import sys; sys.modules['resource'] = None; sys.modules['fcntl'] = None\n"
        "from statadj.cli import main; sys.exit(main(['simulate', '--tau', '0.1']))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.integration
def test_missing_optional_dependency_is_one_line_and_exit_3(tmp_path):
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "from statadj.cli import main\n"
        f"sys.exit(main(['verify', '--n', '2', '--out', {str(tmp_path)!r}]))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 3
    assert done.stderr.strip() == (
        "statadj: error: statadj verify (for verify.png) needs matplotlib, which is not "
        "installed: pip install 'statadj[report]'"
    )
    assert not list(tmp_path.iterdir())  # refused before the run, nothing written


def test_library_code_does_not_print():
    """Only the CLI prints; the library reports through logging and return values."""
    root = Path(statadj_pkg.__file__).parent
    offenders = []
    for path in root.rglob("*.py"):
        if "cli" in path.relative_to(root).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "print":
                offenders.append(f"{path.name}:{node.lineno}")
    assert offenders == []


@pytest.mark.integration
def test_uninstalled_solver_is_a_missing_dependency_exit_3():
    code = (
        "import sys; sys.modules['qpsolvers'] = None\n"
        "from statadj.cli import main; sys.exit(main(['simulate', '--solver', 'daqp']))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 3
    err = done.stderr.strip()
    assert len(err.splitlines()) == 1 and "pip install 'statadj[daqp]'" in err


def test_robot_and_weight_specs_parse():
    from statadj.cli.args import default_states
    from statadj.runs.options import robot_from_spec, weight_from_spec

    assert isinstance(robot_from_spec("mdpr"), MDPR)
    assert weight_from_spec("identity") is None and weight_from_spec("inertia") == "inertia"
    theta0, theta_d = default_states(MDPR())
    np.testing.assert_array_equal(theta0, THETA0)
    np.testing.assert_array_equal(theta_d, THETA_D)


def test_robot_urdf_path_parses(tmp_path):
    pytest.importorskip("pinocchio")
    from statadj.cli.args import default_states
    from statadj.runs.options import robot_from_spec

    r = robot_from_spec(f"urdf:{THREE_LINK_URDF}")
    assert r.n == 3 and r.name == "three_link"
    theta0, theta_d = default_states(r)
    np.testing.assert_allclose(theta0, r.theta_lo + 0.3 * (r.theta_hi - r.theta_lo))
    np.testing.assert_allclose(theta_d, r.theta_lo + 0.7 * (r.theta_hi - r.theta_lo))


def test_simulate_a_urdf_robot_from_the_command_line(capsys):
    pytest.importorskip("pinocchio")
    path = THREE_LINK_URDF
    assert main(["simulate", "--robot", f"urdf:{path}", "--tau", "2"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.strip()[:1].isdigit()]
    assert len(rows) == 3


@pytest.mark.slow
def test_simulate_with_inertia_weight_uses_the_exact_oracle(capsys):
    argv = ["simulate", "--weight", "inertia", "--solver", "exact", "--tau", "10"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    errors = np.array([float(r.split()[1]) for r in out.splitlines() if r.strip()[:1].isdigit()])
    assert errors.shape == (6,) and errors.max() < 1e-3
    # W = M(θ) moves the joints differently from W = I: not the same final errors
    assert main(["simulate", "--solver", "exact", "--tau", "10"]) == 0
    out = capsys.readouterr().out
    plain = np.array([float(r.split()[1]) for r in out.splitlines() if r.strip()[:1].isdigit()])
    assert not np.allclose(errors, plain, rtol=1e-3)


def test_inertia_weight_on_a_robot_without_a_model_is_refused():
    # a URDF robot has CRBA; the base Robot has none, which only the library can build
    from statadj import InputError, Robot, simulate

    with pytest.raises(InputError, match="no inertia model"):
        simulate([0.5, 0.5], [0.4, 0.6], robot=Robot([0, 0], [1, 1], 1.0), weight="inertia")
