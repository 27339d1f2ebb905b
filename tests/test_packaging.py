"""Packaging: extras, declared imports, version, licence, citation, py.typed (issue 13)."""

import ast
import importlib.metadata
import re
import sys
from pathlib import Path

import pytest

import statadj
from statadj.solvers import solver_specs
from statadj.solvers.backends import BACKENDS

tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
EXTRAS = PYPROJECT["project"]["optional-dependencies"]
#: Modules declared under another name: not installed here, or brought by an extra of another
#: distribution (dask[distributed]).
ALIASES = {"pinocchio": "pin", "example_robot_data": "example-robot-data", "distributed": "dask"}


def _names(requirements: list[str]) -> set[str]:
    """Distribution names in requirements, following self-references such as statadj[osqp]."""
    out = set()
    for req in requirements:
        name = re.match(r"[A-Za-z0-9_.-]+", req).group(0).lower()
        if name == "statadj":
            for extra in re.search(r"\[(.*)\]", req).group(1).split(","):
                out |= _names(EXTRAS[extra.strip()])
        else:
            out.add(name)
    return out


def test_every_backend_has_the_extra_qpsolvers_names_and_backends_has_them_all():
    backends = _names(EXTRAS["backends"])
    known = {r.name for r in BACKENDS.values() if r.identity.qpsolvers} | {
        r.native_name for r in BACKENDS.values() if r.identity.native
    }
    specs = [s for s in solver_specs() if s.name in known]  # not those qpsolvers discovers
    assert len(specs) == len(known) >= 29
    for spec in specs:
        assert spec.package.lower() in _names(EXTRAS[spec.extra]), spec.name
        assert {"qpsolvers", "scipy"} <= _names(EXTRAS[spec.extra]), spec.name
        assert spec.package.lower() in backends, spec.name
    assert _names(EXTRAS["all"]) >= backends | _names(EXTRAS["report"]) | {"qpbenchmark"}


def test_lower_bounds_the_adapters_need():
    declared = dict(r.split(">=") for r in EXTRAS["piqp"] + EXTRAS["qpsolvers"] if ">=" in r)
    assert declared["piqp"] == "0.6" and declared["qpsolvers"] == "4.12"
    assert declared["scipy"] == "1.10"


def test_every_package_statadj_imports_is_declared():
    declared = _names(PYPROJECT["project"]["dependencies"])
    for extra in EXTRAS.values():
        declared |= _names(extra)
    dists = importlib.metadata.packages_distributions()
    missing = set()
    for path in (ROOT / "statadj").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                modules = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                modules = [node.module]
            else:
                continue
            for module in modules:
                top = module.split(".")[0]
                if top in sys.stdlib_module_names or top == "statadj":
                    continue
                names = {*dists.get(top, []), ALIASES.get(top, top)}
                if not {d.lower() for d in names} & declared:
                    missing.add(f"{top} ({path.name})")
    assert not missing, sorted(missing)


def test_version_licence_citation_and_py_typed():
    assert PYPROJECT["project"]["dynamic"] == ["version"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"]["attr"] == "statadj.__version__"
    assert PYPROJECT["project"]["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert (ROOT / "statadj" / "py.typed").exists()
    assert "py.typed" in PYPROJECT["tool"]["setuptools"]["package-data"]["statadj"]
    yaml = pytest.importorskip("yaml")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["version"] == statadj.__version__
    assert cff["license"] == "MIT" and cff["authors"]
    paper = cff["preferred-citation"]
    assert paper["type"] == "article" and paper["authors"]
    assert paper["title"] == (
        "State adjustment of redundant robot manipulator based on quadratic programming"
    )


def test_gitignore_agrees_with_what_is_committed():
    """Committed results are not ignored; the benchmark's run-time state is."""
    import subprocess

    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")

    def git(*args):
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)

    assert git("ls-files", "-ci", "--exclude-standard").stdout == ""  # tracked yet ignored: none
    state = ["results/.bench.lock", "results/.bench-run.json", "results/.bench.csv.x1.tmp"]
    assert git("check-ignore", *state).stdout.split() == state
    kept = ["results/bench.csv", "results/failures/osqp@high@situation-2@1000.npz"]
    assert git("check-ignore", *kept).stdout == ""
