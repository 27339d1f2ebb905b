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

__all__ = ["Finding", "HIGH_FAILURES", "FAILURES", "high_failure", "failure_finding"]


@dataclass(frozen=True)
class Finding:
    """Why a backend fails statadj's checks (at ``high``, or where :data:`FAILURES` says).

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
    native : bool
        Whether the backend's native adapter shares it (False: the qpsolvers route only).
    """

    backend: str
    package: str
    version: str
    text: str
    qpsolvers: str = ""
    native: bool = True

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


#: Backend → why its runs fail where they fail, beyond :data:`HIGH_FAILURES` (Failures quotes
#: both).
FAILURES: Mapping[str, Finding] = _table(
    Finding(
        "quadprog",
        "quadprog",
        "0.1.14",
        "every failure is at step 0, where the ramp makes every box [0, 0]: qpsolvers hands"
        " quadprog the box as 2n opposite inequalities G x ≤ h with h = 0, and for a W far from"
        " diagonal (the conditioned family's cond(W) = 1e5, the Panda's M(θ)) quadprog's dual"
        " active-set method raises 'constraints are inconsistent, no solution', which qpsolvers"
        " reports as no solution; for W = I it solves, and so does quadprog.native, which passes"
        " a fixed coordinate as one equality (replayed with `statadj replay --solver quadprog` on"
        " results/failures/quadprog@high@*.npz);",
        qpsolvers="4.13.0",
        native=False,
    ),
)


def _finding(solver: str, table: Mapping[str, Finding]) -> Finding | None:
    """``table``'s finding on ``solver``'s backend, if it holds for that adapter."""
    finding = table.get(solver.removesuffix(".native"))
    if finding is None or (solver.endswith(".native") and not finding.native):
        return None
    return finding


def failure_finding(solver: str) -> str:
    """The findings on ``solver``'s failures (:data:`HIGH_FAILURES`, :data:`FAILURES`), each with
    the version it was measured on (:func:`high_failure`); "" when there is none."""
    return " ".join(_quoted(f) for t in (HIGH_FAILURES, FAILURES) if (f := _finding(solver, t)))


def high_failure(solver: str) -> str:
    """The finding on ``solver``'s backend (its qpsolvers or native adapter) with the version it
    was measured on, and the installed version where that differs; "" when there is none."""
    finding = _finding(solver, HIGH_FAILURES)
    return "" if finding is None else _quoted(finding)


def _quoted(finding: Finding) -> str:
    """``finding``'s text with the version it was measured on, and the installed one where that
    differs."""
    try:
        installed = importlib.metadata.version(finding.package)
    except importlib.metadata.PackageNotFoundError:
        installed = None
    note = f"measured on {finding.measured_on()}"
    if installed is not None and installed != finding.version:
        note += f"; {installed} installed here, not re-measured"
    return f"{finding.text.rstrip(';')} ({note});"
