"""The numbered examples run as a user would run them, and print what they promise."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("[0-9][0-9]_*.py"))
PROMISES = {
    "01_adjust.py": "final error",
    "02_compare_solvers.py": "e47: median solve",
    "03_custom_robot.py": "end effector",
    "04_batch.py": "1000 runs",
    "05_pulses.py": "net pulses per motor",
}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES) == sorted(PROMISES)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(path):
    done = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert PROMISES[path.name] in done.stdout
