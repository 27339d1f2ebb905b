"""Sizes: no module over 450 lines, no function body over 60 lines without a ``# long:`` reason.

A function's body is counted from its first statement after the docstring to its last line (the
signature, decorators and docstring are not counted). A body over the limit passes only with a
comment starting ``# long:`` in it or on the line above its ``def`` (or its first decorator),
saying why the long form is the clearest (``grep -rn "# long:"`` lists them).
``python -m tests.test_sizes`` prints every body over the limit and every module over its limit.
"""

from __future__ import annotations

import ast
import io
import tokenize
from pathlib import Path
from typing import NamedTuple

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("statadj", "benchmarks", "reproduce")
MAX_MODULE_LINES = 450
MAX_BODY_LINES = 60
MARKER = "# long:"


class Long(NamedTuple):
    """A module or function over its limit: where, its name, how many lines, whether marked."""

    path: str
    line: int
    name: str
    lines: int
    marked: bool


def _marker_lines(source: str) -> set[int]:
    """Line numbers of the comments that start with :data:`MARKER`."""
    tokens = tokenize.generate_tokens(io.StringIO(source).readline)
    return {
        t.start[0] for t in tokens if t.type == tokenize.COMMENT and t.string.startswith(MARKER)
    }


def _body(node: ast.FunctionDef | ast.AsyncFunctionDef) -> list[ast.stmt]:
    """The body's statements, without the docstring."""
    first = node.body[0]
    docstring = isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
    return node.body[1:] if docstring and isinstance(first.value.value, str) else node.body


def _shown_path(path: Path) -> str:
    """``path`` relative to the repository where it is in it."""
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def long_functions(path: Path, limit: int = MAX_BODY_LINES) -> list[Long]:
    """Every function or method of ``path`` whose body is over ``limit`` lines."""
    source = path.read_text(encoding="utf-8")
    markers = _marker_lines(source)
    found = []
    for node in ast.walk(ast.parse(source, filename=str(path))):
        if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        body = _body(node)
        if not body:
            continue
        start, end = body[0].lineno, node.end_lineno
        if end - start + 1 <= limit:
            continue
        top = min([node.lineno, *(d.lineno for d in node.decorator_list)])
        marked = any(top - 1 == m or node.lineno <= m <= end for m in markers)
        found.append(Long(_shown_path(path), node.lineno, node.name, end - start + 1, marked))
    return found


def long_module(path: Path, limit: int = MAX_MODULE_LINES) -> Long | None:
    """``path`` if it is over ``limit`` lines (a module has no marker: split it)."""
    lines = len(path.read_text(encoding="utf-8").splitlines())
    return Long(_shown_path(path), 1, path.stem, lines, False) if lines > limit else None


def modules(root: Path = ROOT) -> list[Path]:
    """Every Python module of the packages."""
    return sorted(p for package in PACKAGES for p in (root / package).rglob("*.py"))


def _shown(items: list[Long]) -> str:
    return "\n".join(f"  {i.path}:{i.line} {i.name}: {i.lines} lines" for i in items)


def test_no_module_is_over_the_limit():
    over = [m for p in modules() if (m := long_module(p)) is not None]
    assert not over, f"modules over {MAX_MODULE_LINES} lines (split them):\n{_shown(over)}"


def test_every_long_function_says_why():
    over = [f for p in modules() for f in long_functions(p) if not f.marked]
    assert not over, (
        f"function bodies over {MAX_BODY_LINES} lines without a {MARKER!r} comment saying why "
        f"(split them, or say why the long form is clearest):\n{_shown(over)}"
    )


def test_the_checker_finds_a_long_function_and_honours_the_marker(tmp_path):
    body = "".join(f"    x{i} = {i}\n" for i in range(MAX_BODY_LINES))
    indented = "".join("    " + line for line in body.splitlines(True))
    path = tmp_path / "m.py"
    path.write_text(
        f'def fits():\n    """Doc."""\n{body}\n\n'
        f"def over():\n{body}    return x0\n\n\n"
        f"# long: a table\n@staticmethod\ndef above():\n{body}    return x0\n\n\n"
        f"def inside():\n    # long: a table\n{body}    return x0\n\n\n"
        f"class C:\n    def method(self):\n{indented}        return 1\n",
        encoding="utf-8",
    )
    found = {f.name: f for f in long_functions(path)}
    assert sorted(found) == ["above", "inside", "method", "over"]
    assert found["over"].lines == MAX_BODY_LINES + 1
    assert not found["over"].marked and not found["method"].marked
    assert found["above"].marked and found["inside"].marked


def test_the_checker_finds_a_long_module(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("x = 1\n" * MAX_MODULE_LINES, encoding="utf-8")
    assert long_module(path) is None
    path.write_text("x = 1\n" * (MAX_MODULE_LINES + 1), encoding="utf-8")
    assert long_module(path).lines == MAX_MODULE_LINES + 1


if __name__ == "__main__":
    paths = modules()
    print(_shown([m for p in paths if (m := long_module(p)) is not None]))
    for f in sorted((f for p in paths for f in long_functions(p)), key=lambda f: -f.lines):
        print(f"  {f.path}:{f.line} {f.name}: {f.lines} lines{' (# long:)' if f.marked else ''}")
