"""``pytest -m hostile`` selects exactly the hostile-input suite, tests/hostile/ (issue 20)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _collected(*args: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return {line for line in out.splitlines() if "::" in line}


def test_the_hostile_marker_selects_the_hostile_folder():
    marked = _collected("-m", "hostile", "tests")
    folder = _collected("tests/hostile")
    assert marked and marked == folder
    assert all(t.startswith("tests/hostile/") for t in marked)
