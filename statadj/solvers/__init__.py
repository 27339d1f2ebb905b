"""The solver registry: names → factories, and which of them are installed.

``e47`` and ``exact`` are always installed; every qpsolvers backend is registered under its
qpsolvers name (module ``qpsolvers_``, the problem rebuilt on every call) and its native adapter
as ``<backend>.native`` (in that backend's own module of ``backends``, set up once), both from
[`backends.BACKENDS`][statadj.solvers.backends.BACKENDS].
[`make_solver`][statadj.solvers.make_solver] builds a fresh instance by name at a preset; backends
are imported only then, so ``import statadj`` works without the ``backends`` extra. See
docs/solvers/index.md.
"""

from __future__ import annotations

import functools
import importlib.metadata
import importlib.util
import logging
from collections.abc import Callable
from dataclasses import dataclass

from statadj.exceptions import InputError, SolverNotInstalledError, UnknownSolverError
from statadj.qp.presets import PRESETS, check_preset
from statadj.qp.problem import Solver
from statadj.solvers.e47 import DEFAULT_MAX_ITER, DEFAULT_TOL

log = logging.getLogger(__name__)

__all__ = [
    "SolverSpec",
    "register",
    "make_solver",
    "available_solvers",
    "solver_specs",
    "discover_qpsolvers_backends",
    "bench_exclusion",
    "DISCOVERED_BENCH",
]


@dataclass(frozen=True)
class SolverSpec:
    """How to build one named solver.

    Attributes
    ----------
    name : str
        Registry name, as passed to ``simulate(..., solver=name)``.
    factory : callable
        ``factory(preset=..., **options) -> Solver``.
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
    bench : str
        Why it is left out of the benchmark's default matrix even when installed ("" when it is
        in; see [`bench_exclusion`][statadj.solvers.bench_exclusion]).
    starts : tuple of str
        The start arms it can run (``cold``, ``warm``, ``hot``: docs/guide/benchmark.md), its
        default first; [`make_solver`][statadj.solvers.make_solver]'s ``start`` picks one.
    """

    name: str
    factory: Callable[..., Solver]
    package: str
    module: str
    extra: str = ""
    warm_starts: bool = False
    description: str = ""
    requires: tuple[str, ...] = ()
    bench: str = ""
    unusable: Callable[[], str] | None = None
    starts: tuple[str, ...] = ("cold",)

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


_REGISTRY: dict[str, SolverSpec] = {}


def register(spec: SolverSpec) -> SolverSpec:
    """Add (or replace) a solver under ``spec.name``; return the spec."""
    _REGISTRY[spec.name] = spec
    return spec


def solver_specs() -> list[SolverSpec]:
    """Every registered solver, installed or not, in registration order."""
    return list(_REGISTRY.values())


def available_solvers() -> list[str]:
    """Names of the registered solvers whose packages are installed."""
    return [s.name for s in _REGISTRY.values() if s.installed]


def make_solver(name: str, preset: str = "default", start: str | None = None, **options) -> Solver:
    """A fresh solver instance by registry name, at an accuracy preset.

    Parameters
    ----------
    name : str
        Registry name ([`available_solvers`][statadj.solvers.available_solvers]).
    preset : str
        ``default`` (the solver's own defaults), ``high`` (1e-9), ``mid`` (1e-6) or ``low`` (1e-3),
        mapped to the solver's own tolerance options ([`statadj.qp.presets`][statadj.qp.presets]);
        the instance's ``preset`` attribute records it, and its answers are validated against it.
    start : str, optional
        The start arm (``cold``, ``warm`` or ``hot``:
        [`SolverSpec.starts`][statadj.solvers.SolverSpec.starts]); default the solver's own
        (``starts[0]``, what it does unasked). The instance's ``start`` records it.
    **options
        Solver options (E47's ``tol``, ``max_iter``; a backend's own settings); they override
        the preset's.

    Raises
    ------
    InputError
        ``preset`` is not a preset name; the message lists them. ``start`` is one the solver
        cannot run; the message names those it can.
    UnknownSolverError
        ``name`` is not registered; the message lists the available names.
    SolverNotInstalledError
        ``name`` is registered but its package is absent; the message names the extra.
    """
    check_preset(preset)
    spec = _REGISTRY.get(name)
    if spec is None and discover_qpsolvers_backends():
        spec = _REGISTRY.get(name)
    if spec is None:
        raise UnknownSolverError(
            f"unknown solver {name!r}; available: {', '.join(available_solvers())}"
        )
    if spec.unusable_reason:
        raise SolverNotInstalledError(
            f"solver {name!r} cannot run here: {spec.unusable_reason}; available: "
            f"{', '.join(available_solvers())}",
            module=spec.module,
            extra=spec.extra,
        )
    if not spec.installed:
        hint = (
            f"pip install 'statadj[{spec.extra}]'" if spec.extra else f"pip install {spec.package}"
        )
        raise SolverNotInstalledError(
            f"solver {name!r} needs the module(s) {', '.join(map(repr, spec.missing))}, not "
            f"installed (install with: {hint}); available: {', '.join(available_solvers())}",
            module=spec.missing[0],
            extra=spec.extra,
        )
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
    solver.preset = preset
    solver.start = start
    return solver


def discover_qpsolvers_backends() -> list[str]:
    """Register every backend ``qpsolvers.available_solvers`` reports that has no entry yet.

    The backends statadj knows are registered at import; this adds any other one qpsolvers finds on
    the machine (say ``gurobi``), under its qpsolvers name, with no preset options of its own (its
    answers are still validated at the preset's tolerance). It imports qpsolvers and through it
    every backend, so it runs only when asked: by ``statadj solvers`` and by
    [`make_solver`][statadj.solvers.make_solver] for a name it does not know. Returns the names
    added.
    """
    if not _importable("qpsolvers"):
        return []
    import qpsolvers

    from statadj.solvers.qpsolvers_ import QpsolversSolver

    added = [b for b in qpsolvers.available_solvers if b not in _REGISTRY]
    if added:
        log.info("registered further qpsolvers backends: %s", ", ".join(added))
    for backend in added:
        register(
            SolverSpec(
                backend,
                functools.partial(QpsolversSolver, backend),
                backend,
                "qpsolvers",
                extra="backends",
                description=qpsolvers_description(warm=False) + " (no preset table)",
                bench=DISCOVERED_BENCH,
            )
        )
    return added


#: Why a backend qpsolvers finds beyond statadj's modules is not in the benchmark's default matrix.
DISCOVERED_BENCH = (
    "no backend module in statadj (found through qpsolvers on this machine): no preset options, "
    "so not benchmarked by default; name it with --solvers"
)
#: Why the exact oracle is not in the benchmark's default matrix.
EXACT_BENCH = "the oracle every benchmark run is measured against, not a row of its own"


def bench_exclusion(name: str) -> str:
    """Why the registered solver ``name`` is not in the benchmark's default matrix ("" if it is).

    The default matrix (``python -m benchmarks`` without ``--solvers``) is every installed
    solver but these: the ``exact`` oracle, a solver whose module cannot be imported here (its
    extra says how to install it), a backend statadj has no module for, and a backend whose
    module gives a reason ([`SolverSpec.bench`][statadj.solvers.SolverSpec.bench]).
    """
    spec = _REGISTRY[name]
    if name == "exact":
        return EXACT_BENCH
    if spec.unusable_reason:
        return f"installed but unusable here: {spec.unusable_reason}"
    if not spec.installed:
        how = (
            f"pip install 'statadj[{spec.extra}]'" if spec.extra else f"pip install {spec.package}"
        )
        return f"not installed here ({', '.join(spec.missing)} missing: {how})"
    return spec.bench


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


def _e47(preset: str = "default", start: str = "warm", **options) -> Solver:
    from statadj.solvers.e47 import E47Solver

    if start == "cold":  # x = 0 every step
        options["warm_start"] = False
    eps = PRESETS[preset]
    options.setdefault("tol", DEFAULT_TOL if eps is None else eps)
    return E47Solver(**options)


def _exact(preset: str = "default") -> Solver:
    from statadj.solvers.exact import ExactSolver

    return ExactSolver()  # exact at every preset


def _register_all() -> None:
    register(
        SolverSpec(
            "e47",
            _e47,
            "statadj",
            "numba",
            warm_starts=True,
            description=E47_DESCRIPTION,
            starts=("warm", "cold"),
        )
    )
    register(
        SolverSpec(
            "exact",
            _exact,
            "statadj",
            "numpy",
            description=EXACT_DESCRIPTION,
        )
    )
    from statadj.solvers.backends import BACKENDS
    from statadj.solvers.qpsolvers_ import QpsolversSolver

    # Every qpsolvers adapter first, then the natives: the order of `statadj solvers`.
    for row in (row for row in BACKENDS.values() if row.qpsolvers):
        description = qpsolvers_description(row.qpsolvers_warm, row.box_as_inequalities)
        factory = functools.partial(QpsolversSolver, row.name)
        _register_backend(
            row, row.name, factory, row.qpsolvers_warm, description, row.qpsolvers_starts.arms,
            ("qpsolvers",),
        )  # fmt: skip
    for row in (row for row in BACKENDS.values() if row.native):
        _register_backend(
            row, row.native_name, row.native, row.native_warm, row.native_what,
            row.native_starts.arms,
        )  # fmt: skip


def _register_backend(row, name, factory, warm_starts, description, starts, requires=()) -> None:
    """Register one adapter of a backend module's row, installed by the extra named after it."""
    register(
        SolverSpec(
            name,
            factory,
            row.package,
            row.module,
            extra=row.extra,  # the per-solver extra, named after the backend
            warm_starts=warm_starts,
            description=description,
            requires=requires,
            bench=row.bench,
            unusable=row.unusable,
            starts=starts,
        )
    )


_register_all()
