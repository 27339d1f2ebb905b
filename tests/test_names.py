"""No two modules of the repository share a name with different meanings.

A name that several modules or packages of ``statadj/``, ``benchmarks/`` and ``reproduce/`` carry
must be a role with one stated meaning (:data:`ROLES`), or the face of one library module in the
CLI or the paper's reproduction (:data:`FACES`); a new clash fails until it is renamed or its
one meaning is written here.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOPS = ("statadj", "benchmarks", "reproduce")

#: Names that mean the same in every package that has one.
ROLES = {
    "__init__": "the package: its one job in its docstring, its public names",
    "__main__": "the package's ``python -m`` entry point",
    "report": "writes that package's Markdown report (and its figures)",
    "run": "that package's entry function and what it returns (verify(), sweep())",
    "options": "the command-line options of the command that package runs, declared once",
    "store": "that package's results on disk, written atomically, read back checked",
}

#: Names of one library module or package and of its faces: ``statadj/cli/NAME`` is the
#: ``statadj NAME`` subcommand, which runs it; ``reproduce/NAME`` computes the paper's with it.
FACES = {
    "export": ("statadj/io/export.py", "statadj/cli/export.py"),
    "pulses": ("statadj/plant/pulses.py", "statadj/cli/pulses.py"),
    "replay": ("statadj/io/replay.py", "statadj/cli/replay.py"),
    "simulate": ("statadj/runs/simulate.py", "statadj/cli/simulate.py"),
    "solvers": ("statadj/solvers", "statadj/cli/solvers.py"),
    "sweep": ("statadj/sweep", "statadj/cli/sweep.py"),
    "verify": ("statadj/verify", "statadj/cli/verify.py"),
    "runs": ("statadj/runs", "reproduce/runs.py"),
    "baselines": ("statadj/baselines", "reproduce/baselines.py"),
}


def holders(root: Path = ROOT) -> dict[str, list[str]]:
    """Every module and package name under :data:`TOPS`, with the paths that carry it, sorted."""
    found = defaultdict(list)
    for top in TOPS:
        for path in sorted((root / top).rglob("*.py")):
            found[path.stem].append(path.relative_to(root).as_posix())
        for init in sorted((root / top).rglob("*/__init__.py")):
            found[init.parent.name].append(init.parent.relative_to(root).as_posix())
    return {name: sorted(paths) for name, paths in found.items()}


def clashes(root: Path = ROOT) -> dict[str, list[str]]:
    """The names carried more than once that are neither a role nor exactly a listed face."""
    return {
        name: paths
        for name, paths in holders(root).items()
        if len(paths) > 1 and name not in ROLES and paths != sorted(FACES.get(name, ()))
    }


def test_no_two_modules_share_a_name_with_different_meanings():
    assert clashes() == {}


def test_every_listed_name_is_still_shared():
    """An entry whose clash has gone is removed, so the lists stay the ones in use."""
    found = holders()
    assert [n for n in (*ROLES, *FACES) if len(found[n]) < 2] == []


def test_a_new_clash_fails(tmp_path):
    for rel in ("statadj/__init__.py", "statadj/io/__init__.py", "statadj/io/render.py"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("")
    (tmp_path / "benchmarks").mkdir()
    (tmp_path / "benchmarks/render.py").write_text("")
    (tmp_path / "reproduce").mkdir()
    (tmp_path / "reproduce/io.py").write_text("")
    assert clashes(tmp_path) == {
        "render": ["benchmarks/render.py", "statadj/io/render.py"],
        "io": ["reproduce/io.py", "statadj/io"],
    }
