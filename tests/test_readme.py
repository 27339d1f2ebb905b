"""The README: its Layout table names every module of the tree, and nothing that is not there."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("statadj", "benchmarks", "reproduce")


def layout_rows() -> list[tuple[str, str]]:
    """(first cell, second cell) of every row of the README's Layout table."""
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Layout\n", 1)[1].split("\n## ", 1)[0]
    rows = [line.split(" | ") for line in section.splitlines() if line.startswith("| `")]
    return [(cells[0].lstrip("| "), cells[1].rstrip(" |")) for cells in rows]


def named_paths() -> set[str]:
    """Every module the table names: a path in a first cell, or ``dir/`` and its lowercase stems."""
    names = set()
    for first, second in layout_rows():
        for path in re.findall(r"`([^`]+)`", first):
            if path.endswith("/"):
                names |= {
                    path + stem + ".py" for stem in re.findall(r"`([a-z_][a-z0-9_]*)`", second)
                }
            names.add(path)
    return names


def modules() -> set[str]:
    """Every module of the packages, but their ``__init__`` and ``__main__``."""
    found = set()
    for package in PACKAGES:
        for p in (ROOT / package).rglob("*.py"):
            if p.name not in ("__init__.py", "__main__.py"):
                found.add(p.relative_to(ROOT).as_posix())
    return found


def test_the_layout_table_names_every_module():
    missing = sorted(modules() - named_paths())
    assert not missing, f"README's Layout table does not name {missing}"


def test_every_path_in_the_layout_table_exists():
    stale = sorted(p for p in named_paths() if not (ROOT / p).exists())
    assert not stale, f"README's Layout table names {stale}, which are not in the tree"
