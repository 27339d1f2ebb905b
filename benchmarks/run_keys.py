"""The key of a bench.csv row, :class:`RunKey` (solver, preset, scenario, n_steps, start,
repeat), and a run's name in files and messages."""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

from benchmarks.bench_entries import default_start

__all__ = ["KEY", "RunKey"]


class RunKey(NamedTuple):
    """What identifies one run, and so one row of bench.csv.

    Attributes
    ----------
    solver : str
        The bench row's solver (a registry name, or a pseudo-entry such as the compiled engine).
    preset : str
        The accuracy preset.
    scenario : str
        The scenario's name.
    n_steps : int
        The steps the run covers (a step cap shortens a scenario).
    start : str
        The start arm (:attr:`~benchmarks.bench_entries.BenchEntry.starts`).
    repeat : int
        Which run of the same case (0: the first; :mod:`benchmarks.confirm` adds the others).
    """

    solver: str
    preset: str
    scenario: str
    n_steps: int
    start: str
    repeat: int = 0

    @classmethod
    def of(cls, row: Mapping) -> RunKey:
        """The key of ``row`` (a bench.csv row, or one being built); KeyError names a key
        column it lacks."""
        return cls(
            row["solver"],
            row["preset"],
            row["scenario"],
            int(row["n_steps"]),
            row["start"],
            int(row["repeat"]),
        )

    def first(self) -> RunKey:
        """The key of the first run (repeat 0) of the same case."""
        return self._replace(repeat=0)

    @property
    def name(self) -> str:
        """``solver@preset@scenario@N``, ``…@N@start`` for a start arm other than the solver's
        default, ``…@N@start@r`` for a repeat r > 0."""
        parts: list = [self.solver, self.preset, self.scenario, self.n_steps]
        if self.repeat or self.start != default_start(self.solver):
            parts.append(self.start)
        if self.repeat:
            parts.append(self.repeat)
        return "@".join(map(str, parts))


#: The columns that identify a row, in :class:`RunKey`'s order; they may not be blank.
KEY = RunKey._fields
