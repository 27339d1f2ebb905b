"""The QP backends statadj knows: one module each, found by scanning, plus any plug-in.

Each module of this package but [`MACHINERY`][statadj.solvers.backends.MACHINERY] describes one
backend (its facts, its options per preset and its native adapter) as its ``BACKEND``, checked by
[`statadj.solvers.backends.base.declare`][statadj.solvers.backends.base.declare]; the shared
machinery is [`base`][statadj.solvers.backends.base],
[`facts`][statadj.solvers.backends.facts], [`result`][statadj.solvers.backends.result] and
[`shared`][statadj.solvers.backends.shared]. A
distribution outside statadj adds a backend with a module of the same form named in the entry-point
group
[`ENTRY_POINT_GROUP`][statadj.solvers.backends.ENTRY_POINT_GROUP] (``statadj.backends``, ``name =
"package.module"``): no other file changes. [`BACKENDS`][statadj.solvers.backends.BACKENDS] is the
read-only table of those facts, built once at import, that the solver registry, the presets, the
adapters, the benchmark, the tests and the docs read.
See docs/solvers/index.md.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import logging
import math
import pkgutil
from collections.abc import Mapping
from types import MappingProxyType

from statadj.qp.presets import check_preset
from statadj.solvers.backends.base import STEP_TIME_LIMIT, Backend, check_start

__all__ = [
    "BACKENDS",
    "ENTRY_POINT_GROUP",
    "MACHINERY",
    "Backend",
    "STEP_TIME_LIMIT",
    "backend_options",
    "builtin_modules",
    "check_start",
    "native_class",
    "plugin_modules",
    "qpsolvers_clock",
    "qpsolvers_iterations",
]

log = logging.getLogger(__name__)

#: The entry-point group a third-party backend module is named in.
ENTRY_POINT_GROUP = "statadj.backends"


#: The modules of this package that describe no backend: the shared machinery.
MACHINERY = ("base", "facts", "result", "shared")


def builtin_modules() -> list[str]:
    """The dotted names of statadj's own backend modules (every module here but MACHINERY)."""
    return [
        f"{__name__}.{m.name}"
        for m in pkgutil.iter_modules(__path__)
        if m.name not in MACHINERY and not m.ispkg
    ]


def plugin_modules() -> list[str]:
    """The modules the ``statadj.backends`` entry points name (installed or on the path)."""
    return [ep.value for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)]


def _backend_of(module: str) -> Backend:
    """The ``BACKEND`` a backend module defines (importing it)."""
    backend = getattr(importlib.import_module(module), "BACKEND", None)
    if not isinstance(backend, Backend):
        raise TypeError(f"backend module {module} defines no BACKEND = declare(Backend(...))")
    return backend


def _load() -> Mapping[str, Backend]:
    """Every backend module's ``BACKEND``, statadj's own first; read once, at import."""
    found = {(b := _backend_of(module)).name: b for module in builtin_modules()}
    for module in plugin_modules():
        try:
            backend = _backend_of(module)
        except Exception as exc:  # a broken plug-in must not break statadj
            log.warning("backend module %s (entry point) failed to load: %s", module, exc)
            continue
        if backend.name in found:  # a plug-in does not replace a backend statadj describes
            log.warning("backend module %s (entry point) repeats %r: ignored", module, backend.name)
            continue
        found[backend.name] = backend
    # Sorted by name, so the order of `statadj solvers` does not depend on which came from where.
    return MappingProxyType(dict(sorted(found.items())))


#: Backend name → [`Backend`][statadj.solvers.backends.facts.Backend], sorted by name: every module
#: found (read-only).
BACKENDS: Mapping[str, Backend] = _load()


def backend_options(backend: str, preset: str) -> dict[str, float]:
    """The options that apply ``preset`` to ``backend`` (a qpsolvers name); {} at ``default``.

    The option names are the backend's own, from its module's ``Backend.options.tolerance``
    (qpbenchmark's table: absolute tolerance ε, zero relative tolerance; ProxQP and PIQP also get
    ``check_duality_gap``, without which their gap tolerances have no effect; ECOS's abstol/reltol
    are only ever tightened from its 1e-8 defaults). A backend statadj has no module for gets {}
    at every preset; its answers are still validated against the preset's tolerance.
    """
    check_preset(preset)
    row = BACKENDS.get(backend)
    return {} if row is None else row.options.at(preset)


def qpsolvers_clock(backend: str, extras: dict) -> float:
    """The backend's own time, s, from qpsolvers' ``Solution.extras``; NaN when not there."""
    row = BACKENDS.get(backend)
    if row is None or row.clocks.qpsolvers is None:
        return math.nan
    try:
        return row.clocks.qpsolvers(extras)
    except (AttributeError, KeyError, TypeError, ValueError):
        return math.nan


def qpsolvers_iterations(backend: str, extras: dict) -> int:
    """The backend's iteration count from qpsolvers' ``Solution.extras``; 0 when not there."""
    row = BACKENDS.get(backend)
    if row is None or row.clocks.iterations is None:
        return 0
    try:
        count = row.clocks.iterations(extras)
    except (AttributeError, KeyError, TypeError, ValueError):
        return 0
    return int(count) if math.isfinite(count) else 0


def native_class(backend: str) -> type:
    """The native adapter class of ``backend`` (its module is imported; the backend is not)."""
    native = BACKENDS[backend].identity.native
    if native is None:
        raise KeyError(f"backend {backend!r} has no native adapter")
    return native
