"""Defect 1 of issue 20 (file writers): no write of statadj's follows a symbolic link planted in
a folder, reuses a name it did not create, or lands outside the folder it began in; a file written
in place or read back must be a regular file."""

import errno
import os
import secrets

import pytest

from statadj.atomic import atomic_write, atomic_write_text, child, open_regular, read_regular


@pytest.fixture
def victim(tmp_path):
    """A file outside the folder the writers are given, which none of them may touch."""
    path = tmp_path / "victim.txt"
    path.write_text("precious\n")
    return path


@pytest.fixture
def folder(tmp_path):
    path = tmp_path / "out"
    path.mkdir()
    return path


def test_defect_1_a_link_at_the_target_is_replaced_not_followed(folder, victim):
    (folder / "bench.md").symlink_to(victim)
    atomic_write_text(folder / "bench.md", "mine\n")
    assert victim.read_text() == "precious\n"
    assert not (folder / "bench.md").is_symlink() and (folder / "bench.md").read_text() == "mine\n"


def test_defect_1_a_link_at_a_temporary_name_is_never_opened(folder, victim, monkeypatch):
    # The writer's first draw of a temporary name is one an attacker planted a link at.
    draws = iter(["0badf00d", "600dcafe"])
    monkeypatch.setattr(secrets, "token_hex", lambda n: next(draws))
    planted = folder / ".bench.csv.0badf00d.tmp"
    planted.symlink_to(victim)
    atomic_write_text(folder / "bench.csv", "mine\n")
    assert (
        victim.read_text() == "precious\n" and planted.is_symlink()
    )  # neither followed nor reused
    assert (folder / "bench.csv").read_text() == "mine\n"
    assert sorted(p.name for p in folder.iterdir()) == [planted.name, "bench.csv"]


def test_defect_1_a_write_stays_in_the_folder_it_began_in(tmp_path, folder):
    # The folder's path is swapped for a link to another folder while the file is written.
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    moved = tmp_path / "moved"
    with atomic_write(folder / "bench.csv") as f:
        f.write("mine\n")
        folder.rename(moved)
        folder.symlink_to(elsewhere)
    assert list(elsewhere.iterdir()) == []
    assert [p.name for p in moved.iterdir()] == ["bench.csv"]
    assert (moved / "bench.csv").read_text() == "mine\n"


def test_defect_1_a_folder_at_the_target_is_refused_before_writing(folder):
    (folder / "bench.md").mkdir()
    with pytest.raises(IsADirectoryError, match="is a folder, not a file"):
        with atomic_write(folder / "bench.md") as f:
            f.write("never written")  # pragma: no cover - refused at the open
    assert [p.name for p in folder.iterdir()] == ["bench.md"]


def test_defect_1_a_file_written_in_place_refuses_links_folders_fifos_and_hard_links(
    folder, victim
):
    flags = os.O_RDWR | os.O_CREAT
    (folder / "link").symlink_to(victim)
    (folder / "dir").mkdir()
    os.mkfifo(folder / "fifo")
    os.link(victim, folder / "hard")
    for name, code, says in [
        ("link", errno.ELOOP, "is a symbolic link"),
        ("dir", errno.EISDIR, "is a folder, not a file"),
        ("fifo", errno.EINVAL, "is a FIFO, socket or device, not a regular file"),
        ("hard", errno.EMLINK, "has other hard links"),
    ]:
        with pytest.raises(OSError) as info:
            open_regular(folder / name, flags)
        assert info.value.errno == code and info.value.strerror.startswith(says), name
        assert info.value.filename == str(folder / name)
    assert victim.read_text() == "precious\n"
    fd = open_regular(folder / "lock", flags)  # a new file is made
    os.close(fd)
    assert (folder / "lock").is_file()


def test_defect_1_a_file_read_back_must_be_a_regular_file(folder, victim):
    (folder / "link").symlink_to(victim)
    os.mkfifo(folder / "fifo")
    for name in ("link", "fifo"):  # a FIFO would block the read for ever
        with pytest.raises(OSError):
            read_regular(folder / name)
    assert read_regular(victim) == b"precious\n"


@pytest.mark.parametrize("name", ["../victim.txt", "a/b.npz", "..", ".", "", "a\0b"])
def test_defect_1_a_name_cannot_leave_its_folder(folder, name):
    with pytest.raises(ValueError, match="is not a plain file name"):
        child(folder, name)
    assert child(folder, "e47@high.npz") == folder / "e47@high.npz"
