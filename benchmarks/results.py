"""bench.csv as a typed table: the benchmark's rows and the questions the report asks of them.

After qpbenchmark's ``Results``: a pandas DataFrame whose columns have the types of
:class:`benchmarks.bench_row.BenchRow`'s fields (a blank cell is NaN, <NA> or ""), read and written
through :mod:`benchmarks.bench_csv`'s parsing and formatting, so the two never disagree.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from pathlib import Path

from benchmarks.bench_csv import read_rows, write_rows
from benchmarks.bench_entries import default_start
from benchmarks.bench_row import COLUMN_TYPES, COLUMNS

__all__ = ["Results", "DTYPES"]

#: The pandas dtype of each column type: nullable integers and booleans, since a failed run
#: leaves its measures blank.
DTYPES = {str: object, int: "Int64", float: "float64", bool: "boolean"}


def _blank(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


class Results:
    """The rows of one benchmark (bench.csv, or the part of it a report covers).

    Attributes
    ----------
    df : pandas.DataFrame
        One row per run at its solver's default start, the columns of
        :data:`~benchmarks.measure.COLUMNS` with their types: what every table but the start
        arms' is of.
    arms : list of dict
        The runs at the other starts (:mod:`benchmarks.starts`), as :meth:`records` gives rows.
    repeats : list of dict
        The repeated runs (repeat > 0, :mod:`benchmarks.confirm`), which only the verdict reads.
    """

    def __init__(self, df, arms: list[dict] | None = None, repeats: list[dict] | None = None):
        self.df = df
        self.arms = arms or []
        self.repeats = repeats or []

    @classmethod
    def from_rows(cls, rows: Iterable[dict]) -> Results:
        """From rows of typed values ("" or missing for blank), as :class:`~benchmarks.store.Store`
        keeps them; their order is kept."""
        import pandas as pd

        rows = list(rows)
        repeats = [r for r in rows if r.get("repeat") or 0]
        rows = [r for r in rows if not (r.get("repeat") or 0)]
        defaults = {s: default_start(s) for s in {r["solver"] for r in rows}}
        arms = [r for r in rows if r.get("start", "") not in ("", defaults[r["solver"]])]
        main = [r for r in rows if r.get("start", "") in ("", defaults[r["solver"]])]
        # A column the store does not know yet (a newer bench.csv's, or a test's) is kept as text.
        extra = sorted({c for r in rows for c in r} - set(COLUMNS))
        columns = COLUMNS + extra
        df = pd.DataFrame.from_records(main, columns=columns)
        for column, kind in COLUMN_TYPES.items():
            cells = df[column]
            if kind is str:
                df[column] = cells.where(cells.notna(), "").astype(object)
            else:
                df[column] = cells.where(cells.ne("")).astype(DTYPES[kind])
        blank = [[{c: r.get(c, "") for c in columns} for r in part] for part in (arms, repeats)]
        return cls(df.reset_index(drop=True), *blank)

    @classmethod
    def read(cls, path: str | Path) -> Results:
        """bench.csv at ``path``; :class:`~benchmarks.bench_csv.StoreError` if it is damaged."""
        return cls.from_rows(read_rows(Path(path)).values())

    def save(self, path: str | Path) -> None:
        """Write the rows to ``path`` as bench.csv (atomically, by key, 6 significant digits)."""
        write_rows(Path(path), self.records() + self.arms + self.repeats)

    def records(self) -> list[dict]:
        """The rows (the default starts') as dicts of Python values, "" for blank: what the store
        reads and writes."""
        return [
            {c: "" if _blank(v) else v for c, v in row.items()}
            for row in self.df.to_dict("records")
        ]

    def __len__(self) -> int:
        return len(self.df)

    def _keep(self, mask) -> Results:
        return Results(self.df[mask.fillna(False).astype(bool)].reset_index(drop=True))

    def at(self, preset: str) -> Results:
        """The runs at ``preset``."""
        return self._keep(self.df["preset"] == preset)

    def of_solver(self, solver: str) -> Results:
        """The runs of ``solver``."""
        return self._keep(self.df["solver"] == solver)

    def on(self, scenarios: Iterable[str]) -> Results:
        """The runs of the named scenarios."""
        return self._keep(self.df["scenario"].isin(list(scenarios)))

    def of_family(self, family: str) -> Results:
        """The runs of scenario ``family`` (rows written before families existed: ``paper``)."""
        return self._keep(self.families() == family)

    def full_runs(self) -> Results:
        """The runs that are no labelled slice (``slice`` blank): all that is ranked."""
        if "slice" not in self.df:
            return self
        full = self._keep(self.df["slice"].fillna("").astype(str) == "")
        full.arms, full.repeats = (
            [r for r in part if not r.get("slice")] for part in (self.arms, self.repeats)
        )
        return full

    def solved(self) -> Results:
        """The runs that solved and validated every step."""
        return self._keep(self.df["success"])

    def failed(self) -> Results:
        """The runs that did not."""
        return self._keep(~self.df["success"])

    def families(self):
        """Each row's scenario family (a Series); blank, from before families existed, is paper."""
        family = self.df["family"]
        return family.where(family != "", "paper")

    def by_solver(self) -> Iterator[tuple[str, Results]]:
        """(solver, its runs) in the order the solvers first appear."""
        for solver, rows in self.df.groupby("solver", sort=False):
            yield solver, Results(rows.reset_index(drop=True))

    def by_scenario(self) -> dict[str, dict]:
        """Per solver, its rows by scenario name (the last row where a scenario repeats)."""
        out: dict[str, dict] = {}
        for row in self.records():
            out.setdefault(row["solver"], {})[row["scenario"]] = row
        return out

    def values(self, column: str) -> list:
        """The column's values in row order: Python numbers, NaN for a blank float, ``pd.NA``
        for a blank integer or boolean."""
        return self.df[column].tolist()

    def distinct(self, *columns: str) -> set:
        """The distinct values (tuples for several columns) of ``columns``."""
        if len(columns) == 1:
            return set(self.df[columns[0]])
        return set(self.df[list(columns)].itertuples(index=False, name=None))
