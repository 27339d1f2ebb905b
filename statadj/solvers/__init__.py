"""The solver registry: names → factories, and which of them are installed.

``e47`` and ``exact`` are always installed; every qpsolvers backend is registered under its
qpsolvers name (module ``qpsolvers_``, the problem rebuilt on every call) and its native adapter
as ``<backend>.native`` (in that backend's own module of ``backends``, set up once), both from
[`backends.BACKENDS`][statadj.solvers.backends.BACKENDS]; then every further backend qpsolvers
finds on the machine ([`discover_qpsolvers_backends`][statadj.solvers.discover_qpsolvers_backends]).
The registry is read-only, built once, on first use (the discovery with it, the first time it is
listed or asked for a name statadj does not know): the same names whatever was called before.
[`make_solver`][statadj.solvers.make_solver] builds a fresh instance by name at a preset and
start; backends are imported only then, so ``import statadj`` works without the ``backends``
extra. Which solvers the benchmark runs is the benchmark's policy (``benchmarks/policy.py``), not
a fact here. See docs/solvers/index.md.
"""

from __future__ import annotations

import functools
import importlib.metadata
import importlib.util
import logging
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from statadj.exceptions import InputError, SolverNotInstalledError, UnknownSolverError
from statadj.qp.presets import check_preset
from statadj.qp.problem import Solver
from statadj.solvers.e47 import DEFAULT_MAX_ITER, DEFAULT_TOL

log = logging.getLogger(__name__)

__all__ = [
    "SolverSpec",
    "register",
    "make_solver",
    "available_solvers",
    "solver_spec",
    "solver_specs",
    "discover_qpsolvers_backends",
]


@dataclass(frozen=True)
class SolverSpec:
    """How to build one named solver, and the facts about it that do not need it built.

    Attributes
    ----------
    name : str
        Registry name, as passed to ``simulate(..., solver=name)``.
    factory : callable
        ``factory(preset=..., **options) -> Solver`` (and ``start=...`` when a start other than
        its default, ``starts[0]``, is asked); the instance records both (``preset``, ``start``).
    package : str
        Distribution that provides it (for its version and the install hint).
    module : str
        Importable module whose presence means the solver is installed.
    extra : str
        The statadj extra that installs it ("" for the core): a backend's own, named as
        qpsolvers names its extras (``osqp``, ``proxqp``, …), or ``backends`` for all of them.
    warm_starts : bool
        Whether it uses the previous step's solution.
    description : str
        What it is, in one line: the one description of the solver, which ``statadj solvers``
        prints and the docs' solver table repeats (generated from it).
    requires : tuple of str
        Further modules it needs (``("qpsolvers",)`` for the qpsolvers backends).
    unusable : callable or None
        Why it cannot solve here although its modules import (a licence missing); "" or None
        when it can.
    starts : tuple of str
        The start arms it can run (``cold``, ``warm``, ``hot``: docs/guide/benchmark.md), its
        default first; [`make_solver`][statadj.solvers.make_solver]'s ``start`` picks one.
    backend : str
        The backend it drives (a key of [`BACKENDS`][statadj.solvers.backends.BACKENDS], or a
        backend qpsolvers found); "" for a solver that drives none (``e47``, ``exact``, a user's).
    slow : str
        Why one call costs a sampling gap (h = 10 ms) or more: its backend's
        [`Identity.slow`][statadj.solvers.backends.facts.Identity.slow]; "" when it does not.
    discovered : bool
        Found through qpsolvers on this machine, with no backend module in statadj: no options
        per preset (its answers are still validated at the preset's tolerance).
    """

    name: str
    factory: Callable[..., Solver]
    package: str
    module: str
    extra: str = ""
    warm_starts: bool = False
    description: str = ""
    requires: tuple[str, ...] = ()
    unusable: Callable[[], str] | None = None
    starts: tuple[str, ...] = ("cold",)
    backend: str = ""
    slow: str = ""
    discovered: bool = False

    @property
    def missing(self) -> list[str]:
        """The modules among ``module`` and ``requires`` that cannot be imported."""
        return [m for m in (self.module, *self.requires) if not _importable(m)]

    @property
    def installed(self) -> bool:
        """True when every module it needs can be imported and it can solve here."""
        return not self.missing and not self.unusable_reason

    @property
    def unusable_reason(self) -> str:
        """Why it cannot solve here though its modules import ("" when it can, or they don't)."""
        if self.unusable is None or self.missing:
            return ""
        return self.unusable()

    @property
    def install_hint(self) -> str:
        """How to install it: ``pip install 'statadj[extra]'``, or its package."""
        return (
            f"pip install 'statadj[{self.extra}]'" if self.extra else f"pip install {self.package}"
        )

    @property
    def version(self) -> str | None:
        """Installed version of ``package``, or None."""
        try:
            return importlib.metadata.version(self.package)
        except importlib.metadata.PackageNotFoundError:
            return None


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


#: statadj's solvers and every backend's adapters, then those ``register`` added: read-only, built
#: on first use (``_owned``); ``register`` builds it again.
_own: Mapping[str, SolverSpec] | None = None
#: The registry: ``_own`` and the backends qpsolvers finds beyond it, read-only, built once from
#: them on first use (``_specs``).
_all: Mapping[str, SolverSpec] | None = None


def _owned() -> Mapping[str, SolverSpec]:
    global _own
    if _own is None:
        _own = MappingProxyType({s.name: s for s in _builtin_specs()})
    return _own


@functools.cache
def _found() -> tuple[SolverSpec, ...]:
    """The backends qpsolvers finds beyond statadj's modules: discovered once per process (it
    imports qpsolvers and through it every backend, so only a full listing or an unknown name
    asks for it)."""
    from statadj.solvers.backends import BACKENDS

    return tuple(discover_qpsolvers_backends(known=BACKENDS))


def _specs() -> Mapping[str, SolverSpec]:
    """The registry: statadj's solvers and backends, those registered, then qpsolvers' others."""
    global _all
    if _all is None:
        own = _owned()
        _all = MappingProxyType({**own, **{s.name: s for s in _found() if s.name not in own}})
    return _all


def register(spec: SolverSpec) -> SolverSpec:
    """Add (or replace) a solver under ``spec.name``; return the spec.

    The registry is not changed in place: it is built again with ``spec`` (still read-only), so
    a registration is the one way its names change.
    """
    global _own, _all
    _own, _all = MappingProxyType({**_owned(), spec.name: spec}), None
    return spec


def solver_spec(name: str) -> SolverSpec | None:
    """The spec registered as ``name``, or None. A name statadj knows (its own solvers, its
    backends' adapters, those registered) is found without discovery, which imports qpsolvers
    and through it every backend; any other name asks for it."""
    return _owned().get(name) or _specs().get(name)


def solver_specs() -> list[SolverSpec]:
    """Every registered solver, installed or not, in registration order."""
    return list(_specs().values())


def available_solvers() -> list[str]:
    """Names of the registered solvers whose packages are installed."""
    return [s.name for s in _specs().values() if s.installed]


def make_solver(name: str, preset: str = "default", start: str | None = None, **options) -> Solver:
    """A fresh solver instance by registry name, at an accuracy preset and a start arm.

    Parameters
    ----------
    name : str
        Registry name ([`available_solvers`][statadj.solvers.available_solvers]).
    preset : str
        ``default`` (the solver's own defaults), ``high`` (1e-9), ``mid`` (1e-6) or ``low`` (1e-3),
        mapped to the solver's own tolerance options ([`statadj.qp.presets`][statadj.qp.presets]);
        handed to its constructor, which records it as ``preset``; its answers are validated
        against it.
    start : str, optional
        The start arm (``cold``, ``warm`` or ``hot``:
        [`SolverSpec.starts`][statadj.solvers.SolverSpec.starts]); default the solver's own
        (``starts[0]``, what it does unasked), handed to its constructor, which records it as
        ``start``.
    **options
        Solver options (E47's ``tol``, ``max_iter``; a backend's own settings); they override
        the preset's.

    Raises
    ------
    InputError
        ``preset`` is not a preset name; the message lists them. ``start`` is one the solver
        cannot run; the message names those it can. A factory built a solver at another preset
        or start than it was handed (it must record them).
    UnknownSolverError
        ``name`` is not registered; the message lists the available names.
    SolverNotInstalledError
        ``name`` is registered but its package is absent; the message names the extra.
    """
    check_preset(preset)
    spec = solver_spec(name)
    if spec is None:
        raise UnknownSolverError(
            f"unknown solver {name!r}; available: {', '.join(available_solvers())}"
        )
    _check_installed(spec)
    from statadj.solvers.backends import check_start

    start = check_start(name, start, spec.starts)
    if start != spec.starts[0]:  # the default is each factory's own: no argument to take
        options["start"] = start
    try:
        solver = spec.factory(preset=preset, **options)
    except TypeError as exc:  # an option the solver's constructor does not take
        raise InputError(
            f"solver {name!r} does not take the options {sorted(options)}: {exc}"
        ) from None
    # "" is a solver that does not say its start: only its default can be what it runs.
    if solver.preset != preset or solver.start not in (
        start,
        "" if start == spec.starts[0] else start,
    ):
        raise InputError(
            f"solver {name!r} was built at preset {solver.preset!r}, start {solver.start!r}, "
            f"not the {preset!r}, {start!r} asked: its factory must record what it is handed"
        )
    return solver


def _check_installed(spec: SolverSpec) -> None:
    """SolverNotInstalledError unless ``spec`` can be built and solve here."""
    if spec.unusable_reason:
        raise SolverNotInstalledError(
            f"solver {spec.name!r} cannot run here: {spec.unusable_reason}; available: "
            f"{', '.join(available_solvers())}",
            module=spec.module,
            extra=spec.extra,
        )
    if not spec.installed:
        raise SolverNotInstalledError(
            f"solver {spec.name!r} needs the module(s) {', '.join(map(repr, spec.missing))}, not "
            f"installed (install with: {spec.install_hint}); available: "
            f"{', '.join(available_solvers())}",
            module=spec.missing[0],
            extra=spec.extra,
        )


def discover_qpsolvers_backends(known: Collection[str] = ()) -> list[SolverSpec]:
    """The specs of every backend ``qpsolvers.available_solvers`` reports but ``known``.

    The registry calls it once, when it is first listed in full or asked for a name it does not
    know, with the backends it has modules for: this finds any
    other backend qpsolvers finds on the machine (say one statadj has no module for), under its
    qpsolvers name, with no preset options of its own (its answers are still validated at the
    preset's tolerance; ``discovered``). It imports qpsolvers, and through it every backend; it
    registers nothing itself. [] without qpsolvers.
    """
    if not _importable("qpsolvers"):
        return []
    import qpsolvers

    from statadj.solvers.qpsolvers_ import QpsolversSolver

    added = [b for b in qpsolvers.available_solvers if b not in known]
    if added:
        log.info("found further qpsolvers backends: %s", ", ".join(added))
    description = qpsolvers_description(warm=False) + " (no preset table)"
    return [
        SolverSpec(
            backend,
            functools.partial(QpsolversSolver, backend),
            backend,
            "qpsolvers",
            extra="backends",
            description=description,
            backend=backend,
            discovered=True,
        )
        for backend in added
    ]


#: The descriptions of the two solvers statadj implements (the backends' come from their rows).
E47_DESCRIPTION = (
    "the paper's E47 projection iteration, Eqs. (18)–(21), compiled with numba; any SPD W; stops "
    f"when ‖E(x)‖₂ ≤ tol ({DEFAULT_TOL:g}, or the preset's ε), runs on the Jacobi-scaled QP "
    "(the same optimum; for W = I the printed iteration bit for bit) and reports failure after "
    f"{DEFAULT_MAX_ITER:,} iterations (max_iter); warm-starts from the previous step"
)
EXACT_DESCRIPTION = (
    "the exact optimum, the ground-truth oracle: the clip P_Ω(−W⁻¹z) for a diagonal W, a finite "
    "dual active-set method for any other SPD W; exact at every preset"
)


def qpsolvers_description(warm: bool, box_as_inequalities: bool = False) -> str:
    """The description of a backend through qpsolvers; ``warm``: it gets the previous x;
    ``box_as_inequalities``: the box goes in as G x ≤ h (it cannot take a box-only problem)."""
    box = "G, h" if box_as_inequalities else "lb/ub"
    what = (
        f"that backend through qpsolvers.solve_problem (the box as {box}), set up anew every step"
    )
    return what + ("; the previous x as initvals" if warm else "")


def _e47(**options) -> Solver:
    from statadj.solvers.e47 import E47Solver

    return E47Solver(**options)


def _exact(**options) -> Solver:
    from statadj.solvers.exact import ExactSolver

    return ExactSolver(**options)


def _builtin_specs() -> list[SolverSpec]:
    """statadj's two solvers, then every qpsolvers adapter, then the natives: the order of
    ``statadj solvers``."""
    from statadj.solvers.backends import BACKENDS
    from statadj.solvers.qpsolvers_ import QpsolversSolver

    specs = [
        SolverSpec(
            "e47",
            _e47,
            "statadj",
            "numba",
            warm_starts=True,
            description=E47_DESCRIPTION,
            starts=("warm", "cold"),
        ),
        SolverSpec("exact", _exact, "statadj", "numpy", description=EXACT_DESCRIPTION),
    ]
    for row in (row for row in BACKENDS.values() if row.identity.qpsolvers):
        warm = row.starts.qpsolvers.warm_primal
        description = qpsolvers_description(warm, row.options.box_as_inequalities)
        factory = functools.partial(QpsolversSolver, row.name)
        specs.append(
            _backend_spec(
                row,
                row.name,
                factory,
                warm,
                description,
                row.starts.qpsolvers.arms,
                ("qpsolvers",),
            )
        )
    for row in (row for row in BACKENDS.values() if row.identity.native):
        factory = functools.partial(row.identity.native, row)
        specs.append(
            _backend_spec(
                row,
                row.native_name,
                factory,
                row.native_warm,
                row.identity.native_what,
                row.starts.native.arms,
            )
        )
    return specs


def _backend_spec(row, name, factory, warm_starts, description, starts, requires=()) -> SolverSpec:
    """The spec of one adapter of a backend module's row, installed by the extra named after it."""
    identity = row.identity
    return SolverSpec(
        name,
        factory,
        identity.package,
        identity.module,
        extra=identity.extra,  # the per-solver extra, named after the backend
        warm_starts=warm_starts,
        description=description,
        requires=requires,
        unusable=identity.unusable,
        starts=starts,
        backend=row.name,
        slow=identity.slow,
    )
