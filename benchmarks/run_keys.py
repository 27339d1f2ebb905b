"""The key of a bench.csv row: (solver, preset, scenario, n_steps, start, repeat), and a run's name.

An older bench.csv has no ``start`` or ``repeat`` column and its keys lack them: such a row, or
key, means the solver's default start (:func:`~benchmarks.bench_entries.default_start`), which is
what it ran, and the first run of its key (repeat 0).
"""

from __future__ import annotations

from benchmarks.bench_entries import default_start

__all__ = ["KEY", "LEGACY", "REPEAT", "START", "Rows", "full_key", "row_key", "run_name"]

#: The columns that identify a row; they may not be blank.
KEY = ("solver", "preset", "scenario", "n_steps", "start", "repeat")
#: Key columns an older bench.csv may lack, each with how a row's value is derived.
LEGACY = {"start": lambda row: default_start(row["solver"]), "repeat": lambda row: 0}
#: Where a key's start and repeat are.
START, REPEAT = KEY.index("start"), KEY.index("repeat")


def row_key(row: dict) -> tuple[str, str, str, int, str, int]:
    start = row.get("start") or default_start(row["solver"])
    repeat = int(row.get("repeat") or 0)
    return (row["solver"], row["preset"], row["scenario"], int(row["n_steps"]), start, repeat)


def full_key(key) -> tuple:
    """``key`` with its start and repeat: a key of an older form (without them) means the
    solver's default start and the first run."""
    key = tuple(key)
    if len(key) == START:
        key = (*key, default_start(key[0]))
    return (*key, 0) if len(key) == REPEAT else key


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
    start arm other than the solver's default, ``…@N@start@r`` for a repeat r > 0."""
    parts = list(full_key(key))
    if parts[REPEAT] == 0:
        parts.pop()
        if parts[START] == default_start(parts[0]):
            parts.pop()
    return "@".join(map(str, parts))
