"""The layers hold: nothing in the library imports the CLI, no import cycle, no upward import.

Every module of ``statadj/`` is parsed with :mod:`ast`: its imports at the top and inside
functions, and its ``importlib.import_module("literal")`` calls; imports under
``if TYPE_CHECKING:`` are never run and are left out of the layer rules. Relative imports are
resolved;
``from P import n`` is an import of module ``P.n`` when there is one, else of ``P``. The cycle
check counts the ``TYPE_CHECKING`` imports too: a cycle a type checker has to break is a cycle
of the design all the same. Importing
``P.Q.R`` runs ``P/Q/__init__`` first, so for the cycles it also imports ``P.Q`` unless the
importer is inside it (``statadj.qp.presets`` importing ``statadj.solvers.backends`` imported
``statadj.solvers``, whose ``__init__`` imports ``statadj.qp.presets``: a cycle); the top
package's ``__init__`` runs before any of its modules, whoever imports them.
"""

from __future__ import annotations

import ast
import re
import shutil
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: The layer order (docs/contributing.md, *Layout*, states it): a module may import its own layer
#: and the ones before it, never one after it. A top-level module of the package is its own entry
#: (``exceptions``, ``optional``, ``atomic``, ``command``, ``compiled``, ``signals``: the base;
#: ``validation`` checks a robot argument, so it sits on the model); ``statadj`` is the package's
#: ``__init__`` (the public names); ``io`` is files in and out of the runs (export, replay) that
#: the reports also draw with.
LAYERS = (
    ("exceptions", "optional", "atomic", "command", "compiled", "signals"),
    ("model",),
    ("validation",),
    ("qp",),
    ("scheme",),
    ("solvers",),
    ("engine",),
    ("runs",),
    ("plant", "baselines", "io"),
    ("verify", "sweep"),
    ("statadj",),
    ("cli",),
)


def modules(root: Path, package: str) -> dict[str, Path]:
    """Every module of the package folder ``root`` (named ``package``), by dotted name."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        parts = [package, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def _resolve(name: str, known: dict[str, Path]) -> str | None:
    """``name`` if it is a module of the package, else its longest known prefix, else None."""
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def imports(
    name: str, path: Path, known: dict[str, Path], *, typing: bool = False
) -> dict[str, int]:
    """The modules of the package that module ``name`` imports, with the line of the first;
    with ``typing``, those under ``if TYPE_CHECKING:`` too."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    is_package = path.name == "__init__.py"
    found: dict[str, int] = {}

    def add(target: str | None, line: int) -> None:
        target = _resolve(target, known) if target else None
        if target is not None and target != name:
            found.setdefault(target, line)

    skipped = {
        id(inner)
        for node in ast.walk(tree)
        if not typing and isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
        for stmt in node.body
        for inner in ast.walk(stmt)
    }
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name, node.lineno)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                here = name.split(".") if is_package else name.split(".")[:-1]
                here = here[: len(here) - (node.level - 1)]
                base = ".".join([*here, base] if base else here)
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                add(sub if sub in known else base, node.lineno)
        elif (
            isinstance(node, ast.Call)
            and "import_module"
            in (getattr(node.func, "attr", None), getattr(node.func, "id", None))
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            add(node.args[0].value, node.lineno)
    return found


def graph(root: Path, package: str, *, typing: bool = False) -> dict[str, dict[str, int]]:
    """Module → {imported module of the same package: line} (``typing``: as :func:`imports`)."""
    known = modules(root, package)
    return {name: imports(name, path, known, typing=typing) for name, path in known.items()}


def runs(edges: dict[str, dict[str, int]]) -> dict[str, dict[str, int]]:
    """``edges`` and, for each imported module, the subpackage ``__init__`` files importing it
    runs: those the importer is not inside itself (the top package's runs first for everyone)."""
    out = {}
    for name, targets in edges.items():
        mine = dict(targets)
        for target, line in targets.items():
            parts = target.split(".")
            for i in range(2, len(parts)):
                enclosing = ".".join(parts[:i])
                if enclosing != name and not name.startswith(enclosing + "."):
                    mine.setdefault(enclosing, line)
        out[name] = mine
    return out


def cycles(edges: dict[str, dict[str, int]]) -> list[list[str]]:
    """One cycle per strongly connected component of more than one module (Tarjan's)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(set(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return [_cycle_in(c, edges) for c in components]


def _cycle_in(component: set[str], edges: dict[str, dict[str, int]]) -> list[str]:
    """A path a → … → a through ``component`` (breadth first, so a short one)."""
    start = min(component)
    paths = {start: [start]}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(edges[v]):
                if w == start:
                    return [*paths[v], start]
                if w in component and w not in paths:
                    paths[w] = [*paths[v], w]
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"{component} is not strongly connected")  # pragma: no cover


#: The harness's layers, lowest first (docs/contributing.md, *Layout*, names each module under
#: its layer): inputs (what runs: arguments, scenarios, families), measuring (one run and its
#: clocks), storing (bench.csv and a run's files), statistics (what the stored rows say; they
#: start no process), running (processes over the matrix: the confirmation pass asks the
#: statistics which candidates to run again), reporting (bench.md and its figures), commands
#: (the entry points and their options). ``benchmarks`` is the package's ``__init__``, which
#: every module's import runs first.
BENCHMARK_LAYERS = (
    (
        "inputs",
        (
            "benchmarks",
            "bench_entries",
            "policy",
            "arguments",
            "scenarios",
            "task_family",
            "recorded",
            "families",
            "machine",
        ),
    ),
    ("measuring", ("bench_row", "clocks", "floors", "measure", "sequence_replay", "peers")),
    ("storing", ("bench_csv", "run_keys", "store", "results")),
    (
        "statistics",
        (
            "cells",
            "intervals",
            "noise",
            "verdict",
            "realtime",
            "profiles",
            "summary",
            "findings",
            "starts",
        ),
    ),
    ("running", ("matrix", "runner", "cluster", "confirm")),
    ("reporting", ("verdict_report", "starts_report", "report_tables", "report", "plots")),
    (
        "commands",
        (
            "__main__",
            "options",
            "one_robot",
            "one_sequence",
            "comparison",
            "compare_report",
            "compare",
            "engine_speed",
            "sweep_scaling",
            "peers_report",
        ),
    ),
)

#: The reproduction's layers, lowest first: the runs the paper reports (and the baselines'
#: comparison, the stopping floor), the tables' numbers, their Markdown and the figures, the two
#: reports, the two commands.
REPRODUCE_LAYERS = (
    ("runs", ("reproduce", "runs", "floor", "baselines_run")),
    ("numbers", ("tables",)),
    ("writing", ("sections", "figures")),
    ("reports", ("report", "baselines_report")),
    ("commands", ("__main__", "baselines")),
)


def layer_of(module: str) -> str:
    """The layer of a module: its subpackage or, for a top-level module, its own name; the
    package's own name for its ``__init__``."""
    parts = module.split(".")
    return parts[0] if len(parts) == 1 else parts[1]


def problems(
    root: Path,
    package: str,
    layers=LAYERS,
    cli: str = "cli",
    titles: tuple[str, ...] = (),
    declared_in: str = "LAYERS",
) -> list[str]:
    """Every broken rule in the package at ``root``: an import of the CLI from outside it (the
    ``__main__`` entry point may), an import cycle, an import of a later layer, a module of no
    layer. ``titles`` names the layers in the messages (else a module's own entry does);
    ``declared_in``, the constant a module of no layer is to be placed in."""
    known = modules(root, package)
    edges = graph(root, package)
    rank = {name: i for i, names in enumerate(layers) for name in names}
    title = dict(enumerate(titles))
    found = []
    for module, targets in sorted(edges.items()):
        mine = layer_of(module)
        for target, line in sorted(targets.items()):
            theirs = layer_of(target)
            where = f"{known[module].relative_to(root.parent)}:{line}"
            if theirs == cli and mine not in (cli, "__main__"):
                found.append(f"{where}: {module} imports the CLI ({target})")
            elif mine in rank and theirs in rank and rank[theirs] > rank[mine]:
                ours, above = (title.get(rank[n], n) for n in (mine, theirs))
                found.append(f"{where}: {module} ({ours}) imports {target} ({above}), above it")
    unplaced = {layer_of(m) for m in known} - set(rank) - {"__main__"}
    found += [f"{name!r} is in no layer: place it in {declared_in}" for name in sorted(unplaced)]
    found += cycle_problems(root, package)
    return found


def named_layers(layers, declared_in: str = "LAYERS") -> dict:
    """``problems``' keywords for a package whose layers are named, (title, modules) pairs,
    declared in the constant ``declared_in``."""
    return {
        "layers": tuple(names for _, names in layers),
        "titles": tuple(t for t, _ in layers),
        "declared_in": f"{declared_in} (tests/test_layers.py) and docs/contributing.md's layout",
    }


def cycle_problems(root: Path, package: str) -> list[str]:
    """Every import cycle among the modules of the package folder ``root``, typing included."""
    return [
        "import cycle: " + " -> ".join(cycle)
        for cycle in cycles(runs(graph(root, package, typing=True)))
    ]


def test_the_library_keeps_its_layers():
    assert problems(ROOT / "statadj", "statadj") == []


@pytest.mark.parametrize(
    ("top", "layers", "declared"),
    [
        ("benchmarks", BENCHMARK_LAYERS, "BENCHMARK_LAYERS"),
        ("reproduce", REPRODUCE_LAYERS, "REPRODUCE_LAYERS"),
    ],
)
def test_the_benchmark_and_the_reproduction_keep_their_layers(top, layers, declared):
    """Each module imports its own layer or lower ones, sits in a layer, and no cycle."""
    assert problems(ROOT / top, top, **named_layers(layers, declared)) == []


def test_every_declared_harness_module_exists():
    """A module removed or renamed leaves no stale entry in the layers."""
    for top, layers in (("benchmarks", BENCHMARK_LAYERS), ("reproduce", REPRODUCE_LAYERS)):
        known = {layer_of(m) for m in modules(ROOT / top, top)} | {"__main__"}
        declared = [name for _, names in layers for name in names]
        assert sorted(set(declared) - known) == [], top
        assert len(declared) == len(set(declared)), f"{top}: a module in two layers"


def test_the_layout_names_each_harness_module_under_its_layer():
    """docs/contributing.md's row of the package names each module in its layer's part."""
    text = (ROOT / "docs" / "contributing.md").read_text(encoding="utf-8")
    for top, layers in (("benchmarks", BENCHMARK_LAYERS), ("reproduce", REPRODUCE_LAYERS)):
        row = next(line for line in text.splitlines() if line.startswith(f"| `{top}/` |"))
        titles = [title.capitalize() for title, _ in layers]
        heads = [re.search(rf" {t}(?: \([^)]*\))?: ", row) for t in titles]
        assert all(heads), f"{top}: a layer's part (e.g. 'Inputs: ...') missing from its row"
        starts = [head.start() for head in heads]
        assert starts == sorted(starts), f"{top}: the layers in another order than the test's"
        for (_, names), begin, end in zip(layers, starts, [*starts[1:], len(row)], strict=True):
            part = row[begin:end]
            shown = [n for n in names if n not in (top, "__main__")]
            missing = [n for n in shown if f"`{n}`" not in part and f"`{n}/`" not in part]
            assert missing == [], f"{top}: {part[:40]}"


def test_the_benchmark_and_the_reproduction_use_the_library_not_its_cli():
    known = modules(ROOT / "statadj", "statadj")
    found = []
    for top in ("benchmarks", "reproduce"):
        for name, path in modules(ROOT / top, top).items():
            cli = [t for t in imports(name, path, known) if layer_of(t) == "cli"]
            found += [f"{name} imports {t}" for t in cli]
    assert found == []


def test_the_readme_states_the_same_layer_order():
    readme = (ROOT / "docs" / "contributing.md").read_text(encoding="utf-8")
    order = " < ".join(", ".join(names) for names in LAYERS)
    assert f"`{order}`" in readme


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")


def test_the_checks_can_fail(tmp_path):
    """A cycle through a local import, one through a package's ``__init__``, one through a
    ``TYPE_CHECKING`` import, an upward import,
    an ``import_module`` of the CLI, a relative import of it and a module in no layer: each is
    reported."""
    root = tmp_path / "pkg"
    _write(
        root,
        {
            "__init__.py": "",
            "__main__.py": "from pkg.cli import main\n",
            "base.py": "",
            "stray.py": "",
            "low/__init__.py": "",
            "low/a.py": "def f():\n    from pkg.low import b\n",
            "low/b.py": "from . import a\n",
            "low/c.py": "from ..high.d import x\n",
            "low/q.py": "def f():\n    from pkg.side.r import g\n",
            "low/t.py": "import typing\nif typing.TYPE_CHECKING:\n    from pkg.low.u import U\n",
            "low/u.py": "from pkg.low.t import T\n",
            "side/__init__.py": "from pkg.low.q import f\n",
            "side/r.py": "g = 1\n",
            "high/__init__.py": "",
            "high/d.py": "import importlib\nimportlib.import_module('pkg.cli')\nx = 1\n",
            "high/e.py": "from ..cli import main\n",
            "high/f.py": "from importlib import import_module\nimport_module('pkg.cli')\n",
            "cli/__init__.py": "from pkg.high import d\nmain = 1\n",
        },
    )
    layers = (("base",), ("low", "side"), ("high",), ("pkg",), ("cli",))
    found = problems(root, "pkg", layers)
    assert sorted(found) == [
        "'stray' is in no layer: place it in LAYERS",
        "import cycle: pkg.cli -> pkg.high.d -> pkg.cli",
        "import cycle: pkg.low.a -> pkg.low.b -> pkg.low.a",
        "import cycle: pkg.low.q -> pkg.side -> pkg.low.q",
        "import cycle: pkg.low.t -> pkg.low.u -> pkg.low.t",
        "pkg/high/d.py:2: pkg.high.d imports the CLI (pkg.cli)",
        "pkg/high/e.py:1: pkg.high.e imports the CLI (pkg.cli)",
        "pkg/high/f.py:2: pkg.high.f imports the CLI (pkg.cli)",
        "pkg/low/c.py:1: pkg.low.c (low) imports pkg.high.d (high), above it",
    ]


def test_the_named_layers_can_fail(tmp_path):
    """An upward import inside a function and a module left out of the layers are each reported,
    by their layers' names."""
    root = tmp_path / "bench"
    _write(
        root,
        {
            "__init__.py": "",
            "inputs.py": "def f():\n    from bench.stats import g\n",
            "stats.py": "from bench import inputs\ng = 1\n",
            "new.py": "",
        },
    )
    layers = (("inputs", ("bench", "inputs")), ("statistics", ("stats",)))
    assert problems(root, "bench", **named_layers(layers)) == [
        "bench/inputs.py:2: bench.inputs (inputs) imports bench.stats (statistics), above it",
        "'new' is in no layer: place it in LAYERS (tests/test_layers.py) and"
        " docs/contributing.md's layout",
        "import cycle: bench.inputs -> bench.stats -> bench.inputs",
    ]


def test_the_harness_check_finds_a_planted_upward_import(tmp_path):
    """The real benchmarks/ with one planted line, an input module importing a command, fails
    the check: the rule reads the tree, not a list of known answers."""
    copy = tmp_path / "benchmarks"
    shutil.copytree(ROOT / "benchmarks", copy, ignore=shutil.ignore_patterns("__pycache__"))
    planted = copy / "arguments.py"
    text = planted.read_text(encoding="utf-8")
    planted.write_text(text + "\n\ndef _planted():\n    import benchmarks.sweep_scaling\n")
    found = problems(copy, "benchmarks", **named_layers(BENCHMARK_LAYERS))
    assert len(found) == 1 and found[0].startswith("benchmarks/arguments.py:")
    assert found[0].endswith(
        "benchmarks.arguments (inputs) imports benchmarks.sweep_scaling (commands), above it"
    )


#: The page that lists the library's internal names the harness may import (and says why).
HARNESS_INTERNALS = ROOT / "docs" / "api" / "harness.md"


def module_all(module: str, root: Path = ROOT) -> set[str] | None:
    """The ``__all__`` of the library module ``module`` (read, not imported), None without one."""
    base = root.joinpath(*module.split("."))
    path = base.with_suffix(".py") if base.with_suffix(".py").exists() else base / "__init__.py"
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        targets = node.targets if isinstance(node, ast.Assign) else []
        if any(getattr(t, "id", None) == "__all__" for t in targets):
            return set(ast.literal_eval(node.value))
    return None


def documented_internals(page: Path) -> dict[str, set[str]]:
    """Module → the names the page's table lists for it (``| `module` | names | why |``)."""
    found: dict[str, set[str]] = {}
    for line in page.read_text(encoding="utf-8").splitlines():
        row = re.match(r"\| `(statadj[\w.]*)` \| ([^|]*) \|", line)
        if row:
            found.setdefault(row[1], set()).update(re.findall(r"\[`(\w+)`\]", row[2]))
    return found


def library_names(root: Path) -> list[tuple[str, str, str]]:
    """(file:line, module, name) of every library name a module under ``root`` imports: each
    ``from statadj[.m] import name`` and each ``statadj.name`` read after ``import statadj``; a
    module name after ``import statadj.m`` (which hides what it reads) as name ``*``."""
    found = []
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        where = path.relative_to(root.parent)
        whole = False
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and not node.level and node.module:
                if node.module.partition(".")[0] == "statadj":
                    found += [(f"{where}:{node.lineno}", node.module, a.name) for a in node.names]
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    whole |= alias.name == "statadj" and alias.asname is None
                    if alias.name.startswith("statadj."):
                        found.append((f"{where}:{node.lineno}", alias.name, "*"))
        if whole:
            found += [
                (f"{where}:{node.lineno}", "statadj", node.attr)
                for node in ast.walk(tree)
                if isinstance(node, ast.Attribute)
                and isinstance(node.value, ast.Name)
                and node.value.id == "statadj"
            ]
    return found


def name_problems(root: Path, page: Path, library: Path = ROOT) -> list[str]:
    """Every library name the code under ``root`` imports that is neither public (in
    ``statadj.__all__``) nor a documented internal (in its module's ``__all__`` and listed on
    ``page``), and every name ``page`` lists that the code no longer imports."""
    public = module_all("statadj", library) or set()
    listed = documented_internals(page)
    used: set[tuple[str, str]] = set()
    found = []
    for where, module, name in library_names(root):
        used.add((module, name))
        if name == "*":
            found.append(f"{where}: import {module}: import the names it uses from it instead")
        elif module == "statadj":
            if name not in public:
                found.append(f"{where}: statadj.{name} is not public (statadj.__all__)")
        elif name not in (module_all(module, library) or set()):
            found.append(f"{where}: {module}.{name} is not in its module's __all__")
        elif name not in public and name not in listed.get(module, set()):
            found.append(f"{where}: {module}.{name} is neither public nor listed in {page.name}")
    found += [
        f"{page.name} lists {module}.{name}, which nothing under {root.name}/ imports"
        for module, names in sorted(listed.items())
        for name in sorted(names)
        if (module, name) not in used
    ]
    return found


def test_the_harness_uses_public_or_documented_names():
    assert name_problems(ROOT / "benchmarks", HARNESS_INTERNALS) == []


def test_the_name_check_can_fail(tmp_path):
    """A private name, a public name read through ``import statadj`` that is not public, a name
    outside its module's ``__all__``, a whole submodule imported, an internal the page does not
    list, and a row of the page nothing imports: each is reported; a public name imported from
    its own module and a listed internal pass."""
    root = tmp_path / "bench"
    _write(
        root,
        {
            "a.py": """\
                import statadj
                import statadj.sweep.chunks
                from statadj import simulate
                from statadj.qp.problem import BoundQP
                from statadj.io.render import md_table, _RULES
                from statadj.model.paper import H
                statadj.simulate, statadj.not_there
            """,
        },
    )
    page = tmp_path / "harness.md"
    page.write_text(
        "| `statadj.io.render` | [`md_table`][statadj.io.render.md_table] | tables |\n"
        "| `statadj.atomic` | [`child`][statadj.atomic.child] | paths |\n",
        encoding="utf-8",
    )
    assert name_problems(root, page) == [
        "bench/a.py:2: import statadj.sweep.chunks: import the names it uses from it instead",
        "bench/a.py:5: statadj.io.render._RULES is not in its module's __all__",
        "bench/a.py:6: statadj.model.paper.H is neither public nor listed in harness.md",
        "bench/a.py:7: statadj.not_there is not public (statadj.__all__)",
        "harness.md lists statadj.atomic.child, which nothing under bench/ imports",
    ]
