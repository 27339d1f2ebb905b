"""What :func:`statadj.engine.resources.available_memory` reads: MemAvailable, RLIMIT_AS less
VmSize, the cgroup v2 or v1 limit less usage, each ancestor cgroup's too; the least wins."""

from pathlib import Path

import pytest

from statadj.engine import resources
from statadj.engine.resources import available_memory

GIB = 2**30


def _files(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


@pytest.fixture(autouse=True)
def no_rlimit(monkeypatch):
    monkeypatch.setattr(resources, "_rlimit_as", lambda: None)


MEMINFO = {"proc/meminfo": "MemTotal: 33554432 kB\nMemAvailable: 8388608 kB\n"}  # 8 GiB


def test_nothing_known_is_none(tmp_path):
    assert available_memory(tmp_path) is None


def test_mem_available(tmp_path):
    assert available_memory(_files(tmp_path, MEMINFO)) == 8 * GIB


def test_rlimit_as_less_the_address_space_in_use(tmp_path, monkeypatch):
    monkeypatch.setattr(resources, "_rlimit_as", lambda: 3 * GIB)
    root = _files(tmp_path, {**MEMINFO, "proc/self/status": "Name: python\nVmSize: 1048576 kB\n"})
    assert available_memory(root) == 2 * GIB


def test_an_address_space_over_the_limit_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(resources, "_rlimit_as", lambda: GIB)
    root = _files(tmp_path, {**MEMINFO, "proc/self/status": "VmSize: 2097152 kB\n"})
    assert available_memory(root) == 0


def test_cgroup_v2_limit_less_usage_and_its_ancestors(tmp_path):
    cg = "sys/fs/cgroup/"
    files = {
        **MEMINFO,
        "proc/self/cgroup": "0::/box/job\n",
        cg + "box/job/memory.max": f"{4 * GIB}\n",
        cg + "box/job/memory.current": f"{GIB}\n",
        cg + "box/memory.max": "max\n",  # no limit here
        cg + "box/memory.current": f"{5 * GIB}\n",
    }
    assert available_memory(_files(tmp_path, files)) == 3 * GIB
    (tmp_path / cg / "memory.max").write_text(f"{6 * GIB}\n")  # the root's limit, tighter
    (tmp_path / cg / "memory.current").write_text(f"{5 * GIB}\n")
    assert available_memory(tmp_path) == GIB


def test_cgroup_v2_in_a_namespace(tmp_path):
    files = {
        **MEMINFO,
        "proc/self/cgroup": "0::/\n",
        "sys/fs/cgroup/memory.max": f"{2 * GIB}\n",
        "sys/fs/cgroup/memory.current": f"{GIB // 2}\n",
    }
    assert available_memory(_files(tmp_path, files)) == 3 * GIB // 2


def test_cgroup_v1_memory_controller(tmp_path):
    v1 = "sys/fs/cgroup/memory/"
    files = {
        **MEMINFO,
        "proc/self/cgroup": "5:cpu,cpuacct:/x\n4:memory:/docker/abc\n0::/\n",
        v1 + "docker/abc/memory.limit_in_bytes": f"{2 * GIB}\n",
        v1 + "docker/abc/memory.usage_in_bytes": f"{GIB}\n",
        v1 + "memory.limit_in_bytes": "9223372036854771712\n",  # v1's "unlimited"
        v1 + "memory.usage_in_bytes": f"{7 * GIB}\n",
    }
    assert available_memory(_files(tmp_path, files)) == GIB


def test_garbled_files_are_ignored(tmp_path):
    files = {
        **MEMINFO,
        "proc/self/cgroup": "0::/\n",
        "sys/fs/cgroup/memory.max": "lots\n",
        "sys/fs/cgroup/memory.current": "\x00\x01",
    }
    assert available_memory(_files(tmp_path, files)) == 8 * GIB


def test_this_machine_gives_a_number():
    avail = available_memory()
    assert avail is None or avail >= 0
