"""What the benchmark found about a backend, with the package version it was measured on.

A finding is a measured fact (why a backend fails statadj's checks at a preset), not a property
of the backend: it holds for the version it was seen on and may change with the next one, so it
lives here, with the benchmark's report (bench.md quotes it next to each failure), not in the
backend's module. :func:`high_failure` says when the installed version is not the measured one.
tests/test_backends.py asserts the outcomes on the versions installed when it runs.
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

__all__ = ["Finding", "HIGH_FAILURES", "high_failure"]


@dataclass(frozen=True)
class Finding:
    """Why a backend fails statadj's checks at ``high``, as measured.

    Attributes
    ----------
    backend : str
        The backend (its qpsolvers and native adapters share the finding).
    package : str
        The distribution whose behaviour it is.
    version : str
        The version of ``package`` it was measured on.
    qpsolvers : str
        The qpsolvers version it was measured with, where qpsolvers' conversion is part of it
        ("" when it is not).
    text : str
        What was found.
    """

    backend: str
    package: str
    version: str
    text: str
    qpsolvers: str = ""

    def measured_on(self) -> str:
        """ "<package> <version>" (and qpsolvers' version where it matters)."""
        on = f"{self.package} {self.version}"
        return on + (f", qpsolvers {self.qpsolvers}" if self.qpsolvers else "")


def _table(*findings: Finding) -> Mapping[str, Finding]:
    return MappingProxyType({f.backend: f for f in findings})


#: Backend → why it fails at ``high`` (its adapters' first failures are under Failures).
HIGH_FAILURES: Mapping[str, Finding] = _table(
    Finding(
        "ecos",
        "ecos",
        "2.0.14",
        "qpsolvers hands ECOS the QP as a second-order cone program, and ECOS stops at a gap of"
        " 1e-8 to 1e-6 near the degenerate steps (the presets only tighten ECOS: feastol = ε,"
        " abstol and reltol = min(ε, 1e-8), its defaults);",
        qpsolvers="4.13.0",
    ),
    Finding(
        "gurobi",
        "gurobipy",
        "14.0.0",
        "its barrier (the method it picks for these QPs) stops at FeasibilityTol = OptimalityTol ="
        " 1e-9 (qpbenchmark's two options) with a complementarity gap of 1.0e-8 to 1.1e-7, just"
        " above the checks' slack 10ε·max(1, ‖z‖∞), in 8 of the 27 scenarios (conditioned,"
        " inertia and urdf families; the same steps through qpsolvers and natively); BarConvTol,"
        " its own gap tolerance, stays at its 1e-8 default;",
    ),
    Finding(
        "highs",
        "highspy",
        "1.16.0",
        "its QP solver regularizes the Hessian by qp_regularization_value = 1e-7 (about 5e-8 off"
        " at `high`); without it, it leaves coordinates whose gradient is below about 1e-4 at"
        " zero;",
    ),
    Finding(
        "qpax",
        "qpax",
        "0.1.4",
        "at the first step the ramp makes every box [0, 0]; qpsolvers hands each fixed"
        " coordinate to qpax's interior point as two opposite inequalities, and it reports no"
        " convergence at solver_tol = 1e-9 (JAX in float64);",
        qpsolvers="4.13.0",
    ),
    Finding(
        "piqp",
        "piqp",
        "0.7.0",
        "at the first step the ramp makes every box [0, 0], and PIQP answers 1.5e-9 outside it"
        " at eps_abs = 1e-9 (its own residuals are scaled);",
    ),
)


def high_failure(solver: str) -> str:
    """The finding on ``solver``'s backend (its qpsolvers or native adapter) with the version it
    was measured on, and the installed version where that differs; "" when there is none."""
    finding = HIGH_FAILURES.get(solver.removesuffix(".native"))
    if finding is None:
        return ""
    try:
        installed = importlib.metadata.version(finding.package)
    except importlib.metadata.PackageNotFoundError:
        installed = None
    note = f"measured on {finding.measured_on()}"
    if installed is not None and installed != finding.version:
        note += f"; {installed} installed here, not re-measured"
    return f"{finding.text.rstrip(';')} ({note});"
