"""Markdown tables and figure files, the two things every report writes.

The bench, paper, verify, sweep, engine and baselines reports all build their tables with
[`md_table`][statadj.io.render.md_table] and save their figures with
[`pyplot`][statadj.io.render.pyplot] and [`save_figure`][statadj.io.render.save_figure], so one
convention holds across ``results/``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

from statadj.atomic import atomic_write

__all__ = ["DPI", "md_table", "pyplot", "save_figure"]

#: Resolution of every figure in ``results/``.
DPI = 110

_RULES = {"l": "---", "r": "---:"}


def md_table(header: Sequence[str], rows: Iterable[Sequence[str]], align: str = "") -> list[str]:
    """The lines of a Markdown table: the header, its rule, then one line per row.

    ``align`` has one letter per column, ``l`` (left) or ``r`` (right); columns it does not
    reach are left-aligned. Cells are written as given: format numbers before.
    """
    if len(align) > len(header) or set(align) - set(_RULES):
        raise ValueError(
            f"align must be at most {len(header)} letters of 'l' or 'r' (one per column), "
            f"got {align!r}"
        )
    rule = [_RULES[a] for a in align.ljust(len(header), "l")]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(rule) + "|"]
    for cells in rows:
        if len(cells) != len(header):
            raise ValueError(f"a row has {len(cells)} cells, the header {len(header)}: {cells!r}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend: reports draw to files, never to a screen."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: str | Path, *, tight: bool = False) -> Path:
    """Write ``fig`` to ``path`` at [`DPI`][statadj.io.render.DPI], cropped to its content if
    ``tight``; close it."""
    path = Path(path)
    crop = {"bbox_inches": "tight"} if tight else {}
    with atomic_write(path, "wb") as f:  # a file object: the format is the name's suffix
        fig.savefig(f, format=path.suffix[1:] or None, dpi=DPI, **crop)
    pyplot().close(fig)
    return path
