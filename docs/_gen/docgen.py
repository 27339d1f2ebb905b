"""The docs' generated Markdown: every table of a fact the code holds, read from the code.

Each function returns Markdown for one placeholder ``<!-- gen: NAME ARGS -->`` of a page (see
:data:`GENERATORS`) or one generated page (a backend's, the API reference). Nothing here holds a
fact of its own but the column descriptions of ``columns.md`` beside this file, which the build
checks against ``benchmarks.bench_row.COLUMN_TYPES`` (the ``BenchRow`` dataclass's fields)
both ways.
"""

from __future__ import annotations

import argparse
import ast
import re
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]  # the checkout: docs/_gen/ is two folders down


class GenError(Exception):
    """A placeholder or a fact the docs cannot render (the build fails on it)."""


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def table(header: tuple[str, ...], rows: list[tuple]) -> str:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _code(name: str) -> str:
    return f"`{name}`"


# ---- solvers -------------------------------------------------------------------------------


def solvers_table() -> str:
    """Every registered solver, its extra, start arms and description (``statadj solvers``)."""
    from statadj.solvers import solver_specs

    rows = []
    for s in solver_specs():
        page = _solver_page(s.name)
        name = f"[`{s.name}`]({page})" if page else _code(s.name)
        rows.append(
            (name, _code(s.extra) if s.extra else "core", ", ".join(s.starts), s.description)
        )
    return table(("name", "extra", "starts (default first)", "what"), rows)


def _solver_page(name: str) -> str:
    """The solver page (relative to ``solvers/``) a registry name belongs to, or ""."""
    from statadj.solvers.backends import BACKENDS

    backend = name.removesuffix(".native")
    if name in ("e47", "exact"):
        return f"{name}.md"
    return f"{backend}.md" if backend in BACKENDS else ""


def presets_table() -> str:
    """The accuracy presets: ε asked of every solver and ε of the checks."""
    from statadj.qp.presets import PRESETS, acceptance

    rows = [
        (
            _code(name),
            "its own defaults" if eps is None else f"ε = {eps:g}",
            f"{acceptance(name):g}",
        )
        for name, eps in PRESETS.items()
    ]
    return table(("preset", "asks every solver for", "ε of the checks"), rows)


def preset_options_table() -> str:
    """Each backend's own options at each preset but ``default`` (its own defaults)."""
    from statadj.qp.presets import PRESETS
    from statadj.solvers.backends import BACKENDS

    presets = [p for p, eps in PRESETS.items() if eps is not None]
    rows = []
    for b in BACKENDS.values():
        opts = b.options.at(presets[0])
        names = ", ".join(f"`{k}`" for k in opts) or "none (fixed tolerance)"
        limit = _code(b.options.time_limit) if b.options.time_limit else "none"
        rows.append((f"[`{b.name}`]({b.name}.md)", names, limit))
    return table(("backend", "options a preset sets", "per-solve time limit option"), rows)


def clocks_table() -> str:
    """Each backend's own clock, through qpsolvers and in its native adapter (for a top page)."""
    from statadj.solvers.backends import BACKENDS

    rows = []
    for b in BACKENDS.values():
        through = (
            (b.clocks.own if b.clocks.qpsolvers else "none (qpsolvers drops it)")
            if b.clocks.own
            else ""
        )
        native = (b.native_own_clock or "none") if b.identity.native else "no native adapter"
        qpsolvers = (through or "none") if b.identity.qpsolvers else "not through qpsolvers"
        rows.append((f"[`{b.name}`](solvers/{b.name}.md)", qpsolvers, native))
    return table(("backend", "own clock through qpsolvers", "own clock of the native"), rows)


def backend_facts(name: str) -> str:
    """The facts table of one backend, from its module's :class:`Backend`."""
    from benchmarks.policy import treatment
    from statadj.qp.presets import PRESETS
    from statadj.solvers.backends import BACKENDS, STEP_TIME_LIMIT

    b = BACKENDS[name]
    rows = [
        ("package (distribution)", _code(b.identity.package)),
        ("module imported", _code(b.identity.module)),
        ("extra", f"`pip install 'statadj[{b.identity.extra}]'`"),
        ("through qpsolvers", f"yes, as `{b.name}`" if b.identity.qpsolvers else "no"),
        ("native adapter", f"`{b.native_name}`" if b.identity.native else "none"),
        ("P handed over as", "scipy CSC (sparse)" if b.options.sparse else "dense array"),
        ("qpsolvers forwards `initvals`", "yes" if b.starts.qpsolvers.warm_primal else "no"),
        (
            "per-solve time limit",
            f"`{b.options.time_limit}` = {STEP_TIME_LIMIT:g} s" if b.options.time_limit else "none",
        ),
        ("own clock", b.clocks.own or "none"),
    ]
    if b.identity.native:
        rows.append(("native's own clock", b.native_own_clock or "none"))
    rows.append(("slow", b.identity.slow or "no (a call costs less than a sampling gap)"))
    policy = treatment(name)  # the benchmark's decision, not a fact of the module
    rows.append(
        (
            "the benchmark's default matrix (`benchmarks/policy.py`)",
            f"{policy.treatment.value}: {policy.why}" if policy else "runs it whole",
        )
    )
    for preset, eps in PRESETS.items():
        if eps is not None:
            opts = b.options.at(preset)
            shown = ", ".join(f"`{k}` = {v:g}" for k, v in opts.items()) or "none"
            rows.append((f"options at `{preset}`", shown))
    return table(("fact", "value"), rows)


def _starts_rows(label: str, starts) -> tuple:
    return (
        label,
        ", ".join(starts.arms),
        "yes" if starts.warm_primal else "no",
        "yes" if starts.warm_dual else "no",
        starts.hot or "nothing",
        starts.updates or "nothing (rebuilt every step)",
    )


def backend_starts(name: str) -> str:
    """What each adapter of one backend starts from and updates in place (the start arms)."""
    from statadj.solvers.backends import BACKENDS

    b = BACKENDS[name]
    rows = []
    if b.identity.qpsolvers:
        rows.append(_starts_rows(f"`{b.name}` (qpsolvers)", b.starts.qpsolvers))
    if b.identity.native:
        rows.append(_starts_rows(f"`{b.native_name}`", b.starts.native))
    header = ("adapter", "start arms", "previous x", "multipliers", "keeps", "updates in place")
    return table(header, rows)


def backend_page(name: str) -> str:
    """The whole page of one backend: its descriptions, facts, starts and module docstring."""
    import importlib

    from statadj.solvers import solver_specs
    from statadj.solvers.backends import BACKENDS

    b = BACKENDS[name]
    specs = {s.name: s for s in solver_specs()}
    adapters = [n for n in (b.name if b.identity.qpsolvers else "", b.native_name) if n]
    out = [f"# {name}", ""]
    out += [f"- **`{n}`**: {specs[n].description}" for n in adapters if n in specs]
    out += ["", "## Facts", "", "Generated from its module's `Backend`.", "", backend_facts(name)]
    out += ["", "## Starts", "", backend_starts(name), ""]
    doc = importlib.import_module(f"statadj.solvers.backends.{name}_").__doc__ or ""
    out += ["## The adapter", "", f"From `statadj.solvers.backends.{name}_`:", "", _rst(doc), ""]
    notes = HERE / "notes" / f"{name}.md"
    if notes.exists():
        out += ["## Notes", "", notes.read_text(encoding="utf-8")]
    return "\n".join(out)


def _rst(doc: str) -> str:
    """A docstring's reST roles (``:func:`x```) and literals as Markdown code, without its
    pointer to the docs (the page it is shown on)."""
    doc = re.sub(r":\w+:`~?([^`]+)`", r"`\1`", doc)
    doc = re.sub(r"\s*See docs/.*?\.(?=\s|$)", "", doc, flags=re.S)
    return doc.replace("``", "`").strip()


def stale_notes() -> list[str]:
    """The notes of ``notes/`` that name no backend of the table (a backend renamed or gone)."""
    from statadj.solvers.backends import BACKENDS

    return sorted(p.name for p in (HERE / "notes").glob("*.md") if p.stem not in BACKENDS)


# ---- CLI -----------------------------------------------------------------------------------


def _subparser(command: str) -> argparse.ArgumentParser:
    if command == "benchmarks":
        from benchmarks.options import parser

        return parser()
    from statadj.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    if command not in sub.choices:
        raise GenError(f"no statadj subcommand {command!r}; there are {', '.join(sub.choices)}")
    return sub.choices[command]


def cli_commands() -> list[str]:
    """The subcommands of ``statadj``, in ``--help``'s order."""
    from statadj.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return list(sub.choices)


def _argument(action: argparse.Action) -> str:
    if action.nargs == 0:
        return ""
    if action.metavar:
        name = str(action.metavar)
    elif action.choices:
        name = "|".join(map(str, action.choices))
    else:
        name = action.dest.upper()
    return f"{name} ..." if action.nargs in ("+", "*") else name


def cli_table(command: str) -> str:
    """The options of ``statadj COMMAND`` (or ``python -m benchmarks``), from its parser."""
    parser = _subparser(command)
    rows = []
    for a in parser._actions:
        if a.help == argparse.SUPPRESS or "-h" in a.option_strings:
            continue
        names = ", ".join(f"`{o}`" for o in a.option_strings) or f"`{a.dest}` (positional)"
        arg = _argument(a)
        help_text = (a.help or "") % {"default": a.default, "prog": parser.prog}
        rows.append((names, f"`{arg}`" if arg else "", help_text))
    intro = f"`{parser.prog}`: {parser.description}\n\n" if parser.description else ""
    if not rows:
        return intro + "No options."
    return intro + table(("option", "argument", "what"), rows)


def cli_all() -> str:
    """A section per ``statadj`` subcommand: its help line and its options."""
    helps = _command_helps()
    return "\n\n".join(
        f"## statadj {c}\n\n{_sentence(helps.get(c))}\n\n{cli_table(c)}" for c in cli_commands()
    )


def _sentence(text: str | None) -> str:
    return f"{text[:1].upper()}{text[1:]}." if text else ""


def _command_helps() -> dict[str, str]:
    """Subcommand → its ``--help`` line."""
    from statadj.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {a.dest: a.help for a in sub._choices_actions}


def cli_summary() -> str:
    """One line per ``statadj`` subcommand: its help line."""
    helps = _command_helps()
    rows = [(f"[`statadj {c}`](#statadj-{c})", helps.get(c) or "") for c in cli_commands()]
    return table(("command", "what"), rows)


# ---- bench.csv -----------------------------------------------------------------------------


def column_descriptions() -> dict[str, str]:
    """Column → description, from the table of ``columns.md`` beside this file."""
    text = (HERE / "columns.md").read_text(encoding="utf-8")
    found = {}
    for line in text.splitlines():
        m = re.match(r"\| `([a-z0-9_]+)` \| (.*) \|$", line)
        if m:
            found[m.group(1)] = m.group(2).replace("\\|", "|")
    return found


def columns_table() -> str:
    """bench.csv's columns in order, each with the type it is read as and its description."""
    from benchmarks.bench_row import COLUMN_TYPES

    described = column_descriptions()
    missing = [c for c in COLUMN_TYPES if c not in described]
    stale = [c for c in described if c not in COLUMN_TYPES]
    if missing or stale:
        raise GenError(
            f"docs/_gen/columns.md: describe the bench.csv columns {missing} and drop {stale} "
            "(benchmarks.bench_row.BenchRow is the schema)"
        )
    rows = [(_code(c), t.__name__, described[c]) for c, t in COLUMN_TYPES.items()]
    return table(("column", "type", "what"), rows)


# ---- API -----------------------------------------------------------------------------------


def api_page() -> str:
    """The API reference: every name of ``statadj.__all__``, grouped by the module it comes from."""
    import statadj

    source = {}
    tree = ast.parse(Path(statadj.__file__).read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            source.update({alias.asname or alias.name: node.module for alias in node.names})
    groups: dict[str, list[str]] = {}
    for name in statadj.__all__:
        groups.setdefault(source.get(name, "statadj"), []).append(name)
    out = [
        "# API reference",
        "",
        "Every public name of `import statadj` (`statadj.__all__`), generated from the "
        "docstrings, grouped by the module it comes from.",
        "",
    ]
    for module in sorted(groups):
        out += [f"## `{module}`", ""]
        out += [_api_entry(module, name) for name in groups[module]]
    return "\n".join(out)


def _api_entry(module: str, name: str) -> str:
    """The mkdocstrings directive of ``statadj.NAME``, imported from ``module``.

    A name that is also a submodule's (``statadj.baselines.trapezoid``, the module and its
    function) would resolve to the module: it is rendered by its object's own path, under an
    anchor ``statadj.NAME`` as every other entry has.
    """
    import importlib.util

    import statadj

    try:
        submodule = importlib.util.find_spec(f"{module}.{name}") is not None
    except ModuleNotFoundError:  # ``module`` is a module, not a package: no submodules
        submodule = False
    if not submodule:
        return f"::: statadj.{name}\n"
    obj = getattr(statadj, name)
    return f'<a id="statadj.{name}"></a>\n\n::: {obj.__module__}.{obj.__qualname__}\n'


# ---- reports -------------------------------------------------------------------------------


def reports_table() -> str:
    """Every committed report of ``results/``, with its first paragraph: how it was made."""
    rows = []
    for path in sorted((ROOT / "results").glob("*.md")):
        title, _, rest = path.read_text(encoding="utf-8").partition("\n")
        made = rest.strip().split("\n\n", 1)[0]
        rows.append((f"[{title.lstrip('# ')}](results/{path.name})", made))
    return table(("report", "how it was made"), rows)


def value(dotted: str) -> str:
    """A constant of the code, ``module.NAME``, as the code holds it (``%g`` for a float)."""
    import importlib

    module, _, name = dotted.rpartition(".")
    try:
        obj = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise GenError(f"no constant {dotted!r}: {exc}") from exc
    return f"{obj:g}" if isinstance(obj, float) else str(obj)


def figures(pattern: str) -> str:
    """A section per committed figure ``results/PATTERN`` (a glob), in name order."""
    paths = sorted((ROOT / "results").glob(pattern))
    if not paths:
        raise GenError(f"no figure matches results/{pattern}")
    out = []
    for path in paths:
        rel = path.relative_to(ROOT).as_posix()
        out += [f"### {path.stem}", "", f"![{path.stem}]({rel})", ""]
    return "\n".join(out)


#: Placeholder name → the function that renders it, given the placeholder's further words.
GENERATORS = {
    "solvers": solvers_table,
    "presets": presets_table,
    "preset-options": preset_options_table,
    "clocks": clocks_table,
    "cli": cli_table,
    "cli-summary": cli_summary,
    "cli-all": cli_all,
    "columns": columns_table,
    "value": value,
    "reports": reports_table,
    "figures": figures,
}
