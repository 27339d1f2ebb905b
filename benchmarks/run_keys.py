"""The key of a bench.csv row: (solver, preset, scenario, n_steps, start), and a run's name.

An older bench.csv has no ``start`` column and its keys no start: such a row, or key, means the
solver's default start (:func:`~benchmarks.measure.default_start`), which is what it ran.
"""

from __future__ import annotations

from benchmarks.measure import default_start

__all__ = ["KEY", "LEGACY", "Rows", "full_key", "row_key", "run_name"]

#: The columns that identify a row; they may not be blank.
KEY = ("solver", "preset", "scenario", "n_steps", "start")
#: Key columns an older bench.csv may lack, each with how a row's value is derived.
LEGACY = {"start": lambda row: default_start(row["solver"])}


def row_key(row: dict) -> tuple[str, str, str, int, str]:
    start = row.get("start") or default_start(row["solver"])
    return (row["solver"], row["preset"], row["scenario"], int(row["n_steps"]), start)


def full_key(key) -> tuple:
    """``key`` with its start: a key of the older form (no start) means the solver's default."""
    key = tuple(key)
    return (*key, default_start(key[0])) if len(key) == len(KEY) - 1 else key


class Rows(dict):
    """Rows by key; a key without its start (the older form) is read as the default start's."""

    def __getitem__(self, key):
        return super().__getitem__(full_key(key))

    def __setitem__(self, key, value) -> None:
        super().__setitem__(full_key(key), value)

    def __contains__(self, key) -> bool:
        return super().__contains__(full_key(key))

    def get(self, key, default=None):
        return super().get(full_key(key), default)


def run_name(key: tuple) -> str:
    """A run's name in files and messages: ``solver@preset@scenario@N``, ``…@N@start`` for a
    start arm other than the solver's default."""
    parts = list(key)
    if len(parts) == len(KEY) and parts[-1] == default_start(parts[0]):
        parts.pop()
    return "@".join(map(str, parts))
