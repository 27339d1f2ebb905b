"""A backend's facts, by role: the records a backend module builds its ``BACKEND`` from.

[`Backend`][statadj.solvers.backends.facts.Backend] holds one backend's
[`Identity`][statadj.solvers.backends.facts.Identity],
[`Options`][statadj.solvers.backends.facts.Options],
[`AdapterStarts`][statadj.solvers.backends.facts.AdapterStarts] (each adapter's
[`Starts`][statadj.solvers.backends.facts.Starts]) and
[`Clocks`][statadj.solvers.backends.facts.Clocks]: facts about the solver only (what the benchmark
does with it is the benchmark's policy, ``benchmarks/policy.py``). Every record is frozen and
holds nothing mutable. [`base`][statadj.solvers.backends.base] re-exports them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

from statadj.qp.presets import PRESETS, check_preset

__all__ = [
    "START_ARMS",
    "AdapterStarts",
    "Backend",
    "Clocks",
    "Identity",
    "Options",
    "Starts",
    "check_start",
]

#: The start arms (docs/guide/benchmark.md): ``cold`` from scratch every step, ``warm`` the previous
#: x (and multipliers) handed to a fresh solve, ``hot`` the model kept and updated in place.
START_ARMS = ("cold", "warm", "hot")


def check_start(name: str, start: str | None, starts: tuple[str, ...]) -> str:
    """``start`` (None: ``starts[0]``, the default) if ``name`` can run it; else InputError."""
    if start is None:
        return starts[0]
    if start not in starts:
        from statadj.exceptions import InputError

        raise InputError(
            f"solver {name!r} cannot start {start!r}; it can start: {', '.join(starts)} "
            f"(the start arms are {', '.join(START_ARMS)})"
        )
    return start


@dataclass(frozen=True)
class Starts:
    """What one adapter of a backend can start a solve from (read by the cold/warm/hot arms).

    Attributes
    ----------
    warm_primal : bool
        It takes the previous step's x as a starting point.
    warm_dual : bool
        It takes the previous step's multipliers too.
    hot : str
        What it keeps from the previous solve beyond a point ("active set", "factorisation", …);
        "" when nothing.
    updates : str
        What it updates in place between steps ("" when it rebuilds the problem every step).
    persistent : bool
        It keeps one model across steps, updated in place, though ``hot`` names nothing (an
        interior-point model whose set-up is kept): it can run the ``hot`` arm.
    updates_weight : bool
        Its kept model takes a new W in place (its adapter's ``_update_weight``); False: a new W
        sets the model up again, still handed the warm start.
    """

    warm_primal: bool = False
    warm_dual: bool = False
    hot: str = ""
    updates: str = ""
    persistent: bool = False
    updates_weight: bool = False

    @property
    def arms(self) -> tuple[str, ...]:
        """The start arms it can run, its default (what it does unasked) first: ``hot`` where it
        keeps its model, else ``warm`` where it takes the previous x, else ``cold``."""
        can = {"cold": True, "warm": self.warm_primal, "hot": bool(self.hot) or self.persistent}
        default = "hot" if can["hot"] else "warm" if can["warm"] else "cold"
        return (default, *(a for a in START_ARMS if a != default and can[a]))


@dataclass(frozen=True)
class Identity:
    """What a backend is, how it is installed and how statadj reaches it.

    Attributes
    ----------
    package : str
        Distribution that provides it (for the version and install hint); default its name.
    module : str
        The module it imports; default ``package``.
    extra : str
        The statadj extra that installs it; default its name (``pip install 'statadj[name]'``).
    qpsolvers : bool
        Whether qpsolvers knows it (then its qpsolvers adapter is registered under its name); a
        backend qpsolvers does not know has a native adapter only.
    native : type or None
        Its native adapter (a [`NativeSolver`][statadj.solvers.backends.base.NativeSolver]
        subclass), registered as ``<name>.native``.
    native_what : str
        What the native adapter does: its registry description (``statadj solvers``, the docs).
    prepare : callable or None
        Run before an adapter of it is built (JAX's float64 switch, say).
    unusable : callable or None
        Why it cannot solve here although its module imports (a licence or platform missing);
        "" when it can. The registry then counts it as not installed and says why.
    slow : str
        Why one call of its adapters costs a sampling gap (h = 10 ms) or more, as a fact of the
        solver (JAX compiling again, an interior point in numpy); "" when it does not.
    """

    package: str = ""
    module: str = ""
    extra: str = ""
    qpsolvers: bool = True
    native: type | None = None
    native_what: str = ""
    prepare: Callable[[], None] | None = None
    unusable: Callable[[], str] | None = None
    slow: str = ""


@dataclass(frozen=True)
class Options:
    """What the adapters hand a backend: its options per preset, and the form of P and the box.

    Attributes
    ----------
    tolerance : callable
        ε → its own option names for absolute tolerance ε (and zero relative tolerance),
        qpbenchmark's table where it has the backend; ``{}`` when it has none.
    time_limit : str
        Its own option for a per-solve time limit in seconds; "" when it offers none.
    qpsolvers : mapping
        Options the qpsolvers adapter always passes (to switch on the clock, to stop warnings).
    sparse : bool
        Whether it takes P as a scipy CSC matrix (else a dense array).
    box_as_inequalities : bool
        Its qpsolvers adapter cannot take a box-only problem (lb/ub and nothing else): the finite
        bounds go in as G x ≤ h instead.
    """

    tolerance: Callable[[float], dict]
    time_limit: str = ""
    qpsolvers: Mapping[str, object] = field(default_factory=lambda: MappingProxyType({}))
    sparse: bool = False
    box_as_inequalities: bool = False

    def __post_init__(self) -> None:  # read-only, as the record is
        object.__setattr__(self, "qpsolvers", MappingProxyType(dict(self.qpsolvers)))

    def at(self, preset: str) -> dict:
        """Its own options for ``preset`` ({} at ``default``: its own defaults)."""
        eps = PRESETS[check_preset(preset)]
        return {} if eps is None else self.tolerance(eps)

    def time_limit_options(self, seconds: float) -> dict:
        """Its own options for a per-solve time limit of ``seconds`` ({} when it has none)."""
        return {self.time_limit: seconds} if self.time_limit else {}


@dataclass(frozen=True)
class AdapterStarts:
    """What each adapter of a backend starts from (read by the cold/warm/hot arms).

    Attributes
    ----------
    qpsolvers : Starts
        The qpsolvers adapter's: at most the previous x (``warm_primal``: qpsolvers >= 4.12
        forwards ``initvals`` to it as a primal warm start), nothing kept.
    native : Starts
        The native adapter's: what it starts from and updates in place.
    """

    qpsolvers: Starts = Starts()
    native: Starts = Starts()


@dataclass(frozen=True)
class Clocks:
    """The backend's own clock and counts, and where statadj reads them.

    Attributes
    ----------
    own : str
        The backend's own clock, as read (bench.md quotes it); "" when it keeps none.
    native : str or None
        The native adapter's own clock where it is not ``own`` ("" for none); None: ``own``.
    qpsolvers : callable or None
        Reads that clock, s, from qpsolvers' ``Solution.extras``; None when qpsolvers drops it.
    iterations : callable or None
        Reads the backend's iteration count from qpsolvers' ``Solution.extras``; None when
        qpsolvers keeps none (the qpsolvers adapter then reports 0: a blank count).
    qpsolvers_times : bool
        Whether qpsolvers' adapter records its ``build_time`` and ``solve_time`` (qpsolvers
        4.13.0's pyqpmad adapter does not).
    """

    own: str = ""
    native: str | None = None
    qpsolvers: Callable[[dict], float] | None = None
    iterations: Callable[[dict], float] | None = None
    qpsolvers_times: bool = True


@dataclass(frozen=True)
class Backend:
    """One QP backend and every fact statadj uses about it, by role.

    Attributes
    ----------
    name : str
        Its qpsolvers name; also the registry name of its qpsolvers adapter.
    identity : Identity
        What it is, how it is installed and reached, its native adapter (package, module and
        extra default to ``name``, filled in here).
    options : Options
        Its options per preset, its time limit, and the form of P and the box.
    starts : AdapterStarts
        What each adapter starts from and updates in place.
    clocks : Clocks
        Its own clock and counts, and their readers.
    """

    name: str
    identity: Identity
    options: Options
    starts: AdapterStarts = AdapterStarts()
    clocks: Clocks = Clocks()

    def __post_init__(self) -> None:
        package = self.identity.package or self.name
        filled = replace(
            self.identity,
            package=package,
            module=self.identity.module or package,
            extra=self.identity.extra or self.name,
        )
        object.__setattr__(self, "identity", filled)

    @property
    def native_warm(self) -> bool:
        """Whether the native adapter starts each solve from what the previous one left."""
        return self.starts.native.warm_primal or bool(self.starts.native.hot)

    @property
    def native_own_clock(self) -> str:
        """The native adapter's own clock ("" for none)."""
        return self.clocks.own if self.clocks.native is None else self.clocks.native

    @property
    def native_name(self) -> str:
        """Registry name of the native adapter, or ""."""
        return f"{self.name}.native" if self.identity.native else ""
