import subprocess
import sys

import numpy as np

from statadj.cli import main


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
