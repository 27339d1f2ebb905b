"""What a bench.csv row's ``solver`` names: a registry solver, or a pseudo-entry such as E47 in
the compiled engine, with every fact the harness decides by (:class:`BenchEntry`, :func:`entry`).

The harness asks the entry (its registry solver, its clock scope, whether it ranks, whether its
calls can be replayed, whether it is statadj's own E47, its start arms, its clock text) and never
compares a solver's name: the names that mean something to the harness are spelled here only.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Literal

from statadj.exceptions import InputError
from statadj.solvers import SolverSpec, solver_specs
from statadj.solvers.backends import BACKENDS

__all__ = [
    "E47",
    "E47_CLOCK",
    "E47_ENGINE",
    "E47_ENGINE_CLOCK",
    "E47_ROWS",
    "EXACT",
    "NO_CALL_CLOCK",
    "BenchEntry",
    "ClockScope",
    "Kind",
    "bench_names",
    "default_start",
    "entry",
    "known",
]

#: E47 through ``Solver.solve`` per step, like every other solver (a registry name).
E47 = "e47"
#: The bench row of E47 in the compiled engine (``statadj.simulate``'s default for E47), beside
#: :data:`E47`; not a registry name.
E47_ENGINE = "e47.engine"
#: The exact oracle every answer is measured against (a registry name).
EXACT = "exact"
#: E47's two rows, in the order the report shows them.
E47_ROWS = (E47, E47_ENGINE)

#: What E47's own clock is on its :data:`E47` row: the kernel each of its calls runs.
E47_CLOCK = "own: E47Solver.solve's e47_kernel call, per QP"
#: The mark that starts the clock text of a row with no per-call outside clock: not ranked in
#: the "called from Python" verdict.
NO_CALL_CLOCK = "no per-call clock"
#: What the :data:`E47_ENGINE` row's times are: its step time is no per-call time.
E47_ENGINE_CLOCK = (
    f"{NO_CALL_CLOCK}: step time is the compiled engine's whole-run wall time / steps; own: the"
    " kernel the engine runs for this W (W = I: e47_identity; else e47_kernel or e47_prescaled)"
    " called from Python per QP of the run"
)


#: What kind of row an entry is: E47's rows and the oracle, a persistent adapter, a qpsolvers
#: route (or a plugin's solver).
Kind = Literal["core", "native", "qpsolvers"]


class ClockScope(enum.Enum):
    """What a row's step time is the time of."""

    #: One ``Solver.solve`` call, on the harness's outside clock.
    CALL = "per call"
    #: The whole run's wall time over its steps (the compiled engine has no call per step).
    RUN = "whole run"


@dataclass(frozen=True)
class BenchEntry:
    """One name a bench.csv row's ``solver`` cell may hold, and what the harness does with it.

    Attributes
    ----------
    name : str
        The ``solver`` cell.
    solver : str
        The registry solver behind it (:func:`statadj.solvers.make_solver`'s name).
    kind : str
        ``core`` (E47's rows, the oracle), ``native`` (a persistent adapter) or ``qpsolvers``.
    starts : tuple of str
        The start arms it can run, its default first (docs/guide/benchmark.md).
    clock : str
        The ``clock`` cell: which own clock its rows carry ("" for none).
    engine : bool
        It runs in statadj's compiled engine: no ``Solver.solve`` per step, so its step time is
        its whole run's (:attr:`scope`), it has no call to replay, and it poses the joint-space
        QP only.
    unranked : str
        Why it is no candidate of the verdicts ("" when it is one).
    own : bool
        It is statadj's own numba solver, E47 (its ``solve_time`` is its compiled kernel call;
        its binding floor is that kernel).
    label : str
        How the report names an E47 row ("" for other entries).
    about : str
        What the report says its row times ("" for other entries).
    """

    name: str
    solver: str
    kind: Kind
    starts: tuple[str, ...]
    clock: str
    engine: bool = False
    unranked: str = ""
    own: bool = False
    label: str = ""
    about: str = ""

    @property
    def scope(self) -> ClockScope:
        """What its step time is the time of."""
        return ClockScope.RUN if self.engine else ClockScope.CALL

    @property
    def ranks(self) -> bool:
        """Whether it is a candidate of the verdicts (and a rival in the bars and ratios)."""
        return not self.unranked

    @property
    def replays(self) -> bool:
        """Whether its calls can be replayed and timed against a binding floor."""
        return not self.engine

    @property
    def pseudo(self) -> bool:
        """Whether its name is no registry name (a row of a registry solver run another way)."""
        return self.name != self.solver

    @property
    def default_start(self) -> str:
        """The start it runs unasked."""
        return self.starts[0]


_E47_ENGINE = BenchEntry(
    E47_ENGINE,
    E47,
    "core",
    ("warm",),  # the engine starts each step from the previous x
    E47_ENGINE_CLOCK,
    engine=True,
    unranked="the compiled engine: its step time is its whole run's wall time over its steps, "
    "no per-call time (a reference line)",
    own=True,
    label="in the compiled engine",
    about=f"`{E47_ENGINE}` is the compiled engine (`statadj.simulate`'s default for E47), which"
    " has no clock per step, so its step time is its whole run's wall time over its steps, the"
    " bounds, the checks and the integration included",
)
#: The entries that are no registry name, by name.
_PSEUDO = {e.name: e for e in (_E47_ENGINE,)}
#: The facts of the registry's core solvers beyond their spec.
_CORE = {
    E47: dict(
        clock=E47_CLOCK,
        own=True,
        label="through `Solver.solve`",
        about=f"`{E47}` runs through `Solver.solve` at every step like every other solver,"
        " timed per call",
    ),
    EXACT: dict(clock="", unranked="the oracle every answer is measured against"),
}


def entry(name: str, *, maybe_plugin: bool = False) -> BenchEntry:
    """The bench entry a row's ``solver`` cell ``name`` names.

    Parameters
    ----------
    name : str
        A registry solver's name, or :data:`E47_ENGINE`.
    maybe_plugin : bool
        ``name`` may be a plugin's solver whose module this process has not imported
        (``--plugin``): a row read back from bench.csv, a worker before it imports its plugins.
        Then a name the registry does not know is such a solver's: run per call, ranked, its
        default start taken as ``cold``, no own clock known.

    Raises
    ------
    InputError
        ``name`` is neither a registry name nor a pseudo-entry (unless ``maybe_plugin``); the
        message lists the names there are.
    """
    if name in _PSEUDO:
        return _PSEUDO[name]
    spec = {s.name: s for s in solver_specs()}.get(name)
    if spec is not None:
        return _registered(spec)
    if maybe_plugin:
        return BenchEntry(name, name, "qpsolvers", ("cold",), "")
    raise InputError(
        f"unknown bench entry {name!r}: neither a registered solver nor {E47_ENGINE!r}; "
        f"allowed: {', '.join(bench_names(s.name for s in solver_specs()))}"
    )


def _registered(spec: SolverSpec) -> BenchEntry:
    """The entry of the registry solver ``spec``."""
    if spec.name in _CORE:
        return BenchEntry(spec.name, spec.name, "core", spec.starts, **_CORE[spec.name])
    native = spec.name.endswith(".native")
    row = BACKENDS.get(spec.name.removesuffix(".native"))
    if row is None:  # a plugin's solver
        clock = ""
    elif native:
        clock = row.native_own_clock
    else:
        clock = f"qpsolvers extras: {row.clock}" if row.qpsolvers_clock else ""
    return BenchEntry(spec.name, spec.name, "native" if native else "qpsolvers", spec.starts, clock)


def default_start(name: str) -> str:
    """The start the bench row ``name`` runs unasked (:attr:`BenchEntry.starts`); a name the
    registry does not know is a plugin's (:func:`entry`'s ``maybe_plugin``)."""
    return entry(name, maybe_plugin=True).default_start


def known() -> list[BenchEntry]:
    """Every entry this process knows: each registry solver's, each followed by its pseudo-entries
    (:func:`bench_names`' order)."""
    return [entry(name) for name in bench_names(s.name for s in solver_specs())]


def bench_names(registered) -> list[str]:
    """The rows a run may ask for: each of the registry names ``registered``, followed by the
    pseudo-entries of its solver (:data:`E47_ENGINE` after ``e47``)."""
    out = []
    for name in registered:
        out += [name, *(e.name for e in _PSEUDO.values() if e.solver == name)]
    return out
