"""Reading a bench.csv row's cells: a number, a boolean and a text whatever pandas made of a
blank, and the task and the run a row is of (what the verdicts and the noise flag group by)."""

from __future__ import annotations

import math

import numpy as np

from benchmarks.bench_entries import default_start

__all__ = ["finite", "run_of", "task", "text", "true"]


def finite(value) -> float | None:
    """A cell as a float; None when it is blank or not a number."""
    numeric = isinstance(value, (int, float, np.number)) and not isinstance(value, (bool, np.bool_))
    return float(value) if numeric and math.isfinite(value) else None


def true(value) -> bool:
    """A boolean cell that is True (blank, pd.NA: False)."""
    return isinstance(value, (bool, np.bool_)) and bool(value)


def text(value) -> str:
    """A text cell; "" when it is blank or not a string."""
    return value if isinstance(value, str) else ""


def task(row: dict) -> tuple[str, int]:
    """The task a row ran: its scenario and steps (a bench.csv may hold one at several)."""
    return row["scenario"], row.get("n_steps") or 0


def run_of(row: dict) -> tuple:
    """The run a row is a repeat of: its key without the repeat."""
    start = row.get("start") or default_start(row["solver"])
    return (row.get("robot") or "", row["solver"], row["preset"], *task(row), start)
