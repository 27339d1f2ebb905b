"""The solver registry: names → factories, and which of them are installed.

Each solver family lives in a module of its own (``e47``, ``exact``, …) and is registered here
under its public name. :func:`make_solver` builds a fresh instance by name.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
from collections.abc import Callable
from dataclasses import dataclass

from statadj.exceptions import SolverNotInstalledError, UnknownSolverError
from statadj.qp import Solver

__all__ = ["SolverSpec", "register", "make_solver", "available_solvers", "solver_specs"]


@dataclass(frozen=True)
class SolverSpec:
    """How to build one named solver.

    Attributes
    ----------
    name : str
        Registry name, as passed to ``simulate(..., solver=name)``.
    factory : callable
        ``factory(**options) -> Solver``.
    package : str
        Distribution that provides it (for its version and the install hint).
    module : str
        Importable module whose presence means the solver is installed.
    extra : str
        The statadj extra that installs it ("" for the core).
    warm_starts : bool
        Whether it uses the previous step's solution.
    description : str
        One line for ``statadj solvers``.
    """

    name: str
    factory: Callable[..., Solver]
    package: str
    module: str
    extra: str = ""
    warm_starts: bool = False
    description: str = ""

    @property
    def installed(self) -> bool:
        """True when the backing module can be imported."""
        try:
            return importlib.util.find_spec(self.module) is not None
        except (ImportError, ValueError):
            return False

    @property
    def version(self) -> str | None:
        """Installed version of ``package``, or None."""
        try:
            return importlib.metadata.version(self.package)
        except importlib.metadata.PackageNotFoundError:
            return None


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


def make_solver(name: str, **options) -> Solver:
    """A fresh solver instance by registry name.

    Raises
    ------
    UnknownSolverError
        ``name`` is not registered; the message lists the available names.
    SolverNotInstalledError
        ``name`` is registered but its package is absent; the message names the extra.
    """
    spec = _REGISTRY.get(name)
    if spec is None:
        raise UnknownSolverError(
            f"unknown solver {name!r}; available: {', '.join(available_solvers())}"
        )
    if not spec.installed:
        hint = (
            f"pip install 'statadj[{spec.extra}]'" if spec.extra else f"pip install {spec.package}"
        )
        raise SolverNotInstalledError(
            f"solver {name!r} needs the package {spec.package!r}, which is not installed "
            f"(install it with: {hint}); available: {', '.join(available_solvers())}"
        )
    return spec.factory(**options)


def _register_core() -> None:
    from statadj.solvers.e47 import E47Solver
    from statadj.solvers.exact import ExactSolver

    register(
        SolverSpec(
            "e47",
            E47Solver,
            "statadj",
            "numba",
            warm_starts=True,
            description="native E47 projection iteration, Eqs. (18)-(21), numba kernel",
        )
    )
    register(
        SolverSpec(
            "exact",
            ExactSolver,
            "statadj",
            "numpy",
            description="closed-form projection oracle (diagonal W only)",
        )
    )


_register_core()
