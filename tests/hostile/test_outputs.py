"""Minor ones of issue 20 in the output paths and the checks: an --out path checked before the
run (simulate, pulses, verify, export), ``verify --preset low`` refused, and
``export --name pandas`` (a test set that cannot import) refused."""

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

import statadj.cli.export as cli_export
import statadj.cli.pulses as cli_pulses
import statadj.cli.simulate as cli_simulate
import statadj.cli.verify as cli_verify
from statadj import InputError
from statadj.cli import EXIT_ERROR, main
from statadj.io.export import write_qpbenchmark

#: Each test here starts processes: the integration tier (tests/tiers.py).
pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]
NOBODY = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]


@pytest.fixture
def no_run(monkeypatch):
    """Every command's run fails the test: a path must be refused before it."""

    def never(*args, **kwargs):
        raise AssertionError("ran before the --out path was checked")

    monkeypatch.setattr(cli_simulate, "run_simulation", never)
    monkeypatch.setattr(cli_pulses, "run_simulation", never)
    monkeypatch.setattr(cli_verify, "verify", never)
    monkeypatch.setattr(cli_export, "qp_sequence", never)


def _one_line(capsys, argv) -> str:
    assert main(argv) == EXIT_ERROR
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    return captured.err.removeprefix("statadj: error: ").removesuffix("\n")


@pytest.mark.parametrize(
    "command, name",
    [("simulate", "t.csv"), ("pulses", "p.csv"), ("verify", "report"), ("export", "set")],
)
def test_minor_an_out_path_under_a_regular_file_is_refused_before_the_run(
    tmp_path, capsys, no_run, command, name
):
    plain = tmp_path / "plain"
    plain.write_text("kept\n")
    out = plain / name
    assert (
        _one_line(capsys, [command, "--out", str(out)]) == f"--out {out}: {plain} is not a folder"
    )
    assert plain.read_text() == "kept\n" and sorted(tmp_path.iterdir()) == [plain]


@pytest.mark.parametrize("command", ["simulate", "pulses"])
def test_minor_an_out_file_that_is_a_folder_or_has_no_folder(tmp_path, capsys, no_run, command):
    message = _one_line(capsys, [command, "--out", str(tmp_path)])
    assert message == f"--out {tmp_path}: is a folder; allowed: a file path"
    out = tmp_path / "missing" / "t.csv"
    message = _one_line(capsys, [command, "--out", str(out)])
    assert message == f"--out {out}: its folder {out.parent} does not exist"
    assert list(tmp_path.iterdir()) == []


def _as_nobody(*argv: str, cwd: str) -> subprocess.CompletedProcess:
    """``python ARGV`` as uid 65534, its home (and compiled-code cache) beside ``cwd``."""
    home = str(Path(cwd) / "home")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HOME": home, "XDG_CACHE_HOME": home}
    return subprocess.run(
        [*NOBODY, sys.executable, *argv], capture_output=True, text=True, env=env, cwd=cwd
    )


@pytest.fixture
def read_only_folder():
    """A folder uid 65534 can enter but not write (outside pytest's root-only tmp_path)."""
    if shutil.which("setpriv") is None:
        pytest.skip("setpriv is not installed: cannot drop root's powers")
    top = tempfile.mkdtemp(prefix="statadj-ro-")
    try:
        os.chmod(top, 0o755)
        folder = Path(top) / "ro"
        folder.mkdir(mode=0o555)
        folder.chmod(0o555)
        home = Path(top) / "home"
        home.mkdir()
        home.chmod(0o777)
        probe = _as_nobody("-c", "import statadj", cwd=top)  # the interpreter must be theirs too
        if probe.returncode != 0:
            pytest.skip(f"uid 65534 cannot run this interpreter: {probe.stderr.strip()[:200]}")
        yield folder
    finally:
        shutil.rmtree(top)


@pytest.mark.parametrize(
    "command, name, extra",
    [
        ("simulate", "t.csv", []),
        ("pulses", "p.csv", []),
        ("verify", "report", ["--n", "1"]),
        ("export", "set", ["--max-steps", "1"]),
    ],
)
def test_minor_an_out_path_in_a_read_only_folder_is_refused(read_only_folder, command, name, extra):
    top = str(read_only_folder.parent)
    out = read_only_folder / name
    done = _as_nobody("-m", "statadj", command, "--out", str(out), *extra, cwd=top)
    # verify and export create their folder: the nearest existing one must be writable
    where = "" if command in ("verify", "export") else "its folder "
    assert (done.returncode, done.stdout) == (EXIT_ERROR, ""), done.stderr
    expected = f"statadj: error: --out {out}: {where}{read_only_folder} is not writable\n"
    assert done.stderr == expected
    assert list(read_only_folder.iterdir()) == []


@pytest.mark.parametrize(
    ("preset", "expected"),
    [
        (
            "low",
            "preset 'low': tol = 0.001 cannot show convergence: it is also the slack of every "
            "check; allowed: a tol <= 1e-06 (presets default, high, mid)",
        ),
        ("1e-3", "unknown preset '1e-3'; allowed: default, high, mid, low"),
    ],
)
def test_minor_verify_refuses_a_preset_that_cannot_mean_convergence(
    tmp_path, capsys, preset, expected
):
    out = tmp_path / "out"
    message = _one_line(capsys, ["verify", "--n", "2", "--preset", preset, "--out", str(out)])
    assert message == expected
    assert not out.exists()


@pytest.mark.parametrize(
    "name, why",
    [
        ("pandas", "names an importable module"),
        ("numpy", "names an importable module"),
        ("qpsolvers", "names an importable module"),
        ("statadj", "names an importable module"),
        ("json", "names an importable module"),
        ("class", "is a Python keyword"),
        ("Pandas", "is not a lowercase identifier"),
    ],
)
def test_minor_export_refuses_a_set_name_that_cannot_import(tmp_path, capsys, no_run, name, why):
    out = tmp_path / "out"
    message = _one_line(capsys, ["export", "--name", name, "--out", str(out)])
    assert message == (
        f"test-set name {name!r} {why}; allowed: a lowercase Python identifier ([a-z][a-z0-9_]*) "
        "that is not a keyword nor the name of an importable module"
    )
    assert not out.exists()


def test_minor_the_library_refuses_it_too_and_rewrites_its_own_set(tmp_path):
    import numpy as np

    from statadj.io.export import QPSequence
    from statadj.qp.problem import BoundQP

    seq = QPSequence("s", [BoundQP(np.eye(2), np.zeros(2), -np.ones(2), np.ones(2))], [0], 0.01)
    with pytest.raises(InputError, match="'pandas' names an importable module"):
        write_qpbenchmark([seq], tmp_path, "pandas")
    assert list(tmp_path.iterdir()) == []
    pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    write_qpbenchmark([seq], tmp_path, "hostile_set")
    sys.path.insert(0, str(tmp_path))  # its own module, now importable, does not block a rewrite
    try:
        write_qpbenchmark([seq], tmp_path, "hostile_set")
    finally:
        sys.path.remove(str(tmp_path))
