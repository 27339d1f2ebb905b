"""Defect 6 of issue 20 (replay), and the escape codes of a saved failure: `statadj replay` of a
file that is not what it claims is one line, reads no pickle and allocates nothing it was not
checked for."""

import io
import zipfile

import numpy as np
import pytest

from statadj import BoundQP, InputError, SolverError
from statadj.cli import EXIT_ERROR, main
from statadj.io import replay as replay_module
from statadj.io.replay import load_failure

QP = BoundQP(np.eye(2), np.array([1.0, -1.0]), -np.ones(2), np.ones(2))


def npy(array, allow_pickle=False) -> bytes:
    buf = io.BytesIO()
    np.save(buf, array, allow_pickle=allow_pickle)
    return buf.getvalue()


def npz(path, entries: dict[str, bytes], compress=zipfile.ZIP_STORED):
    with zipfile.ZipFile(path, "w", compress) as zf:
        for name, data in entries.items():
            zf.writestr(name + ".npy", data)
    return path


def good_entries(**changes) -> dict[str, bytes]:
    entries = {
        "P": npy(QP.W),
        "q": npy(QP.z),
        "lb": npy(QP.lower),
        "ub": npy(QP.upper),
        "G": npy(np.array(None), True),
        "statadj_solver": npy(np.array("s")),
        "statadj_step": npy(np.array(3)),
    }
    entries.update(changes)
    return {k: v for k, v in entries.items() if v is not None}


def one_line(capsys, path) -> str:
    assert main(["replay", str(path), "--solver", "exact"]) == EXIT_ERROR
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert captured.err.startswith("statadj: error: ")
    return captured.err.removeprefix("statadj: error: ").rstrip("\n")


def test_defect_6_replay_of_an_empty_file_or_a_renamed_npy(tmp_path, capsys):
    empty = tmp_path / "empty.npz"
    empty.write_bytes(b"")
    renamed = tmp_path / "renamed.npz"
    renamed.write_bytes(npy(np.eye(3)))
    for path in (empty, renamed):
        assert one_line(capsys, path) == (
            f"{path} is not a saved QP (an .npz file in qpsolvers' Problem.save format): "
            "not a zip archive"
        )
    assert one_line(capsys, tmp_path).endswith("Is a directory")


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"P": npy(np.array([["a", "b"], ["c", "d"]]))}, "entry P has dtype '<U1'; allowed: real"),
        ({"q": npy(np.array([1 + 2j, 0j]))}, "entry q has dtype '<c16'; allowed: real numbers"),
        ({"P": npy(np.array([[1, 2]], dtype=object), True)}, "entry P is a pickled object"),
        ({"statadj_solver": npy(np.array(["a", "b"]))}, "entry statadj_solver must be one"),
        ({"statadj_step": npy(np.array("x"))}, "entry statadj_step must be an integer >= -1"),
        ({"statadj_detail_x": npy(np.array("1"))}, "entry statadj_detail_x must be a number"),
        ({"statadj_status": npy(np.array(None), True)}, "must be one string or number, got a pi"),
        ({"P": npy(np.eye(3))}, "a BoundQP needs z, lower, upper of shape (n,) and W of shape"),
        ({"q": None}, "holds no QP: entries ['q'] are missing"),
    ],
)
def test_defect_6_replay_of_bad_entries_is_one_line(tmp_path, capsys, changes, message):
    path = npz(tmp_path / "bad.npz", good_entries(**changes))
    assert message in one_line(capsys, path)


def test_defect_6_a_pickle_is_never_executed(tmp_path, capsys):
    class Boom:
        def __reduce__(self):
            return (exec, ("raise SystemExit('pickle executed')",))

    entry = npy(np.array([Boom()], dtype=object), True)
    path = npz(tmp_path / "pickle.npz", good_entries(statadj_message=entry))
    assert "entry statadj_message is a pickled object, which is never loaded" in one_line(
        capsys, path
    )


def test_defect_6_a_lying_header_is_refused_before_allocating(tmp_path, capsys):
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "<f8", "fortran_order": False, "shape": (100_000, 100_000)}
    )
    path = npz(tmp_path / "lies.npz", good_entries(P=header.getvalue() + b"\0" * 64))
    assert one_line(capsys, path) == (
        f"{path}: entry P declares 80000000000 bytes (<f8 (100000, 100000)) but holds 64"
    )


def test_defect_6_a_decompression_bomb_is_refused_before_reading(tmp_path, capsys, monkeypatch):
    # An honest header and data that compress to almost nothing: 8 MiB of zeros in 8 KiB. The
    # 9.4 GiB of issue 20 is refused the same way against 256 MiB; here the limit is 1 MiB.
    monkeypatch.setattr(replay_module, "MAX_SAVED_BYTES", 2**20)
    big = npy(np.zeros((1024, 1024)))
    path = npz(tmp_path / "bomb.npz", good_entries(P=big), zipfile.ZIP_DEFLATED)
    assert path.stat().st_size < 2**16
    assert one_line(capsys, path) == (
        f"{path} declares 8 MiB of arrays; allowed: at most 1 MiB "
        "(statadj.io.replay.MAX_SAVED_BYTES, or half the memory available)"
    )


def test_defect_6_a_saved_file_still_loads(tmp_path):
    saved = SolverError("m", solver="s", step=2, qp=QP, status="invalid", tolerance=1e-9)
    err = load_failure(saved.save(tmp_path / "f.npz", preset="high"))
    assert (err.solver, err.step, err.status, err.details["preset"]) == ("s", 2, "invalid", "high")
    assert err.details["tolerance"] == 1e-9 and np.array_equal(err.qp.z, QP.z)
    with pytest.raises(InputError, match="no such file"):
        load_failure(tmp_path / "missing.npz")


def test_minor_escape_codes_in_a_saved_failure_are_printed_escaped(tmp_path, capsys):
    qp = BoundQP(np.eye(2), np.array([0.5, -0.2]), -np.ones(2), np.ones(2))
    err = SolverError("\x1b]0;owned\x07\x1b[2J", solver="\x1b[31mred", step=1, qp=qp)
    path = err.save(tmp_path / "f.npz")
    assert main(["replay", str(path), "--solver", "exact"]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out
    assert "saved by '\\x1b[31mred' at step 1" in out and "\\x1b]0;owned\\x07\\x1b[2J" in out
