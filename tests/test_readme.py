"""The README is the front page: at most about 200 lines, the two commands first. The layout table
(docs/contributing.md, *Layout*) names every module of the tree, and nothing that is not there."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("statadj", "benchmarks", "reproduce")
#: Where the layout table lives: the Contributing page of the docs site.
LAYOUT_PAGE = ROOT / "docs" / "contributing.md"
#: The README's most lines (issue 23: "at most about 200").
README_MAX_LINES = 200


def layout_rows() -> list[tuple[str, str]]:
    """(first cell, second cell) of every row of the Layout table of the Contributing page."""
    text = LAYOUT_PAGE.read_text(encoding="utf-8")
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
    assert not missing, f"the Layout table of docs/contributing.md does not name {missing}"


def test_every_path_in_the_layout_table_exists():
    stale = sorted(p for p in named_paths() if not (ROOT / p).exists())
    assert not stale, f"the Layout table of docs/contributing.md names {stale}, not in the tree"


def test_the_readme_is_a_front_page():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, f"README.md has {len(lines)} lines"


def test_the_readme_gives_make_bench_and_make_test_first():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    first_block = text.split("```sh\n", 1)[1].split("```", 1)[0].splitlines()
    assert [line.split()[:2] for line in first_block[:2]] == [["make", "bench"], ["make", "test"]]
    assert text.index("```sh") < text.index("\n## "), "the two commands come before any section"
