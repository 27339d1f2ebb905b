"""Issue 30, defects 1, 2, 5 and 6 and the URDF findings (``--robot``'s folder and its arm): a
URDF's stem cannot lead out of ``OUT/robots/``, no link planted under ``--out`` is followed, two
arms of one stem (or the MDPR and a URDF named mdpr) get folders of their own, limits of ±1e308
are one line, a URDF over 16 MiB is refused before it is read, and a joint whose name has a comma
can be locked.

Each run stops where its folder is known: ``_run`` (the matrix and the report) is replaced by one
that records the store's folder, so nothing is solved."""

import numpy as np
import pytest

import benchmarks.__main__ as bench
from benchmarks import one_robot
from benchmarks.__main__ import main
from benchmarks.options import parser
from tests.planar_urdf import planar_chain_urdf

pytest.importorskip("pinocchio")

LIMITS = ([-1.0, -1.5, -2.0], [1.0, 1.5, 2.0])


def _urdf(path, lower=LIMITS[0], upper=LIMITS[1], masses=(1.0, 1.0, 1.0)):
    path.parent.mkdir(parents=True, exist_ok=True)
    text = planar_chain_urdf(
        [0.3, 0.3, 0.2], masses, [0.04] * 3, 0.02, lower, upper, [1.0, 1.0, 1.0]
    )
    path.write_text(text)
    return f"urdf:{path}"


@pytest.fixture
def folders(monkeypatch):
    """The folder of every run of ``main`` (its store's), in order; nothing is run."""
    found = []

    def record(store, matrix, args, full):
        found.append(store.out_dir)
        return 0

    monkeypatch.setattr(bench, "_run", record)
    return found


def _main(*argv):
    return main(["--solvers", "e47", "--presets", "high", "--pairs", "1", *argv])


def _one_line(capsys, info) -> str:
    err = capsys.readouterr().err.strip()
    assert info.value.code == 2 and len(err.splitlines()) == 1, err
    assert err.startswith("benchmarks: error: ") and "Traceback" not in err
    return err


@pytest.mark.parametrize("name", ["...urdf", "..urdf"])  # the stems `..` and `.`
def test_defect_1_a_stem_of_dots_stays_in_its_own_robot_folder(tmp_path, folders, name):
    # was: the stem `..` put the arm's bench.csv and bench.md over OUT/bench.*; `.` into robots/
    out = tmp_path / "out"
    spec = _urdf(tmp_path / "arms" / name)
    assert _main("--robot", spec, "--out", str(out)) == 0
    (folder,) = folders
    assert folder.parent == out / "robots" and folder.name not in (".", "..")
    assert (
        folder.name == f"_-identity-{one_robot.arm_digest(parser().parse_args(['--robot', spec]))}"
    )
    assert sorted(p.name for p in out.iterdir()) == ["robots"]  # OUT/bench.* untouched


@pytest.mark.parametrize("planted", ["robots", "robots/mdpr-identity"])
def test_defect_2_a_link_planted_under_out_is_refused_not_followed(
    tmp_path, folders, planted, capsys
):
    # was: .bench.lock, bench.csv, bench.md and the figures written into the link's target
    out, target = tmp_path / "out", tmp_path / "elsewhere"
    target.mkdir()
    link = out / planted
    link.parent.mkdir(parents=True)
    link.symlink_to(target, target_is_directory=True)
    with pytest.raises(SystemExit) as info:
        _main("--robot", "mdpr", "--out", str(out))
    err = _one_line(capsys, info)
    assert err == (
        "benchmarks: error: argument --out: cannot create "
        f"{str(out / 'robots' / 'mdpr-identity')!r}: "
        f"{link} is a symbolic link (statadj never writes or reads through one)"
    )
    assert list(target.iterdir()) == [] and folders == []


def test_defect_5_two_arms_of_one_stem_get_two_folders(tmp_path, folders):
    # was: b/arm.urdf (other limits, 10x the masses) "already in ...: skipped", its report a's
    out = str(tmp_path / "out")
    a = _urdf(tmp_path / "a" / "arm.urdf")
    b = _urdf(tmp_path / "b" / "arm.urdf", [-0.5] * 3, [0.5] * 3, masses=(10.0, 10.0, 10.0))
    mdpr = _urdf(tmp_path / "c" / "mdpr.urdf")
    for spec in (a, b, a, "mdpr", mdpr):
        assert _main("--robot", spec, "--out", out) == 0
    first, second, again, named, mdpr_file = (f.name for f in folders)
    assert first != second and first.startswith("arm-") and second.startswith("arm-")
    assert again == first  # the same file: the same folder, resumed
    assert named == "mdpr-identity" and mdpr_file.startswith("mdpr-") and mdpr_file != named


def test_defect_5_the_folder_follows_the_file_and_the_options_that_change_the_qps(tmp_path):
    path = tmp_path / "arm.urdf"
    spec = _urdf(path)

    def folder(*argv):
        return one_robot.robot_folder(parser().parse_args(["--robot", spec, *argv]))

    plain, locked, inertia = folder(), folder("--lock", "joint3"), folder("--weight", "inertia")
    assert len({plain, locked, inertia}) == 3 and locked.startswith("arm-lock-joint3-")
    _urdf(path, masses=(2.0, 1.0, 1.0))  # the file edited: another arm
    assert folder() != plain


def test_defect_6_limits_whose_range_overflows_are_one_line(tmp_path, folders, capsys):
    # was: OverflowError: Range exceeds valid bounds (a traceback from pair_scenarios)
    spec = _urdf(tmp_path / "huge.urdf", [-1e308] * 3, [1e308] * 3)
    with pytest.raises(SystemExit) as info:
        _main("--robot", spec, "--out", str(tmp_path / "out"))
    assert _one_line(capsys, info) == (
        "benchmarks: error: huge.urdf: joint 'joint1' has position limits [-1e+308, 1e+308]; "
        "statadj needs finite limits with lower < upper and a finite range upper - lower"
    )
    assert folders == []


def test_minor_a_urdf_over_16_mib_is_refused_before_it_is_read(tmp_path, folders, capsys):
    # was: a 400 MB file took 932 MB resident in pinocchio's parser
    path = tmp_path / "big.urdf"
    _urdf(path)
    with path.open("a") as f:
        f.write("<!--" + "x" * (17 * 2**20) + "-->\n")
    with pytest.raises(SystemExit) as info:
        _main("--robot", f"urdf:{path}", "--out", str(tmp_path / "out"))
    assert _one_line(capsys, info) == (
        "benchmarks: error: big.urdf is 17 MiB, more than the 16 MiB a URDF may be "
        "(statadj.model.urdf.MAX_URDF_BYTES): keep meshes in their own files"
    )


def test_minor_a_joint_whose_name_has_a_comma_can_be_locked(tmp_path):
    # was: --lock split the name at its comma: "no joint named 'wrist\\'"
    path = tmp_path / "comma.urdf"
    _urdf(path)
    path.write_text(path.read_text().replace('"joint2"', '"wrist,2"'))
    args = parser().parse_args(["--robot", f"urdf:{path}", "--lock", r"wrist\,2,joint3"])
    assert args.lock == ["wrist,2", "joint3"]
    (scenario,) = one_robot.robot_scenarios(args)[:1]
    arm = scenario.make_robot()
    assert arm.joint_names == ("joint1",) and scenario.lock == ("wrist,2", "joint3")
    assert np.isfinite(arm.theta_hi).all()
