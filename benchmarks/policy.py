"""The benchmark's policy per solver: which solvers the default matrix leaves out, which run a short
labelled slice, which run at one preset, and why (:data:`POLICY`, one table).

The library states what a solver is (its registry entry, its backend's facts, e.g. that a call is
slow: :attr:`statadj.solvers.SolverSpec.slow`); what the benchmark does about it is decided here,
so that ``make bench`` stays within its budget (issue 29): :func:`exclusion` is why a solver is not
in the default matrix; :func:`benchmarks.matrix.slices`, :func:`benchmarks.matrix.routes` and
bench.md read :func:`reason`.
"""

from __future__ import annotations

from collections.abc import Mapping
from enum import Enum
from types import MappingProxyType
from typing import NamedTuple

from statadj.solvers import SolverSpec, solver_spec

__all__ = ["DISCOVERED", "POLICY", "Policy", "Treatment", "exclusion", "reason", "treatment"]


class Treatment(Enum):
    """What the default matrix does with a solver other than run its whole matrix."""

    #: Not in the default matrix (name it with ``--solvers``).
    LEFT_OUT = "left out"
    #: A short labelled slice (:data:`benchmarks.matrix.SLICE_STEPS` steps of two scenarios).
    SLICE = "slice"
    #: Its qpsolvers route at :data:`benchmarks.matrix.ROUTE_PRESET` on
    #: :data:`benchmarks.matrix.ROUTE_SCENARIOS` only, as every route of a backend with a native
    #: adapter (:func:`benchmarks.matrix.routes`).
    ONE_PRESET = "one preset"


class Policy(NamedTuple):
    """The default matrix's treatment of one solver, or of every adapter of one backend, and why.

    Attributes
    ----------
    treatment : Treatment
        What the default matrix does with it.
    why : str
        Why, in one clause (bench.md and the tests print it).
    """

    treatment: Treatment
    why: str


_BY_HAND = "name it with --solvers"
_SLICE_WHY = "every backend gets a number; its whole matrix would take longer than all the others'"
_TIMED_WHERE_THE_BARS_ARE = "never in contention: it is timed where the bars are"

#: Registry name (``exact``) or backend name (both its adapters) → its policy. A solver not named
#: here runs the whole default matrix if it is installed (:func:`exclusion` says why not else).
POLICY: Mapping[str, Policy] = MappingProxyType(
    {
        "exact": Policy(
            Treatment.LEFT_OUT,
            "the oracle every benchmark run is measured against, not a row of its own",
        ),
        "jaxopt_osqp": Policy(
            Treatment.SLICE,
            "JAX compiles again on every call through qpsolvers (about 1.3 s a step here), so a"
            f" 1000-step paper run would take about 20 min; {_SLICE_WHY}",
        ),
        "qpax": Policy(
            Treatment.SLICE,
            "about 1.5 s a call through qpsolvers here (JAX traces its solve again every call),"
            f" so a paper run would take about 25 min; {_SLICE_WHY}",
        ),
        "qtqp": Policy(
            Treatment.SLICE,
            "7-16 ms a step (the 10 ms sampling gap itself), so its rows would add about half an"
            f" hour to make bench; {_SLICE_WHY}",
        ),
        "cvxopt": Policy(
            Treatment.ONE_PRESET,
            "a fresh dense interior-point solve every step through qpsolvers, the slowest backend"
            f" (about 1 ms a step), {_TIMED_WHERE_THE_BARS_ARE}",
        ),
        "kvxopt": Policy(
            Treatment.ONE_PRESET,
            "a fresh dense interior-point solve every step through qpsolvers, the slowest backend"
            f" (about 1 ms a step), {_TIMED_WHERE_THE_BARS_ARE}",
        ),
        "ecos": Policy(
            Treatment.ONE_PRESET,
            "a fresh second-order cone solve every step through qpsolvers (about 1 ms a step),"
            f" {_TIMED_WHERE_THE_BARS_ARE}",
        ),
    }
)

#: Why a backend qpsolvers finds beyond statadj's modules is left out.
DISCOVERED = Policy(
    Treatment.LEFT_OUT,
    "no backend module in statadj (found through qpsolvers on this machine): no preset options,"
    f" so not benchmarked by default; {_BY_HAND}",
)


def _spec(name: str) -> SolverSpec | None:
    return solver_spec(name)


def treatment(name: str) -> Policy | None:
    """The policy of the solver row ``name`` (by its own name, else its backend's); None when the
    default matrix runs it whole (if installed), as it does a row that is no registry name."""
    spec = _spec(name)
    if spec is not None and spec.discovered:
        return DISCOVERED
    own = POLICY.get(name)
    if own is None and spec is not None and spec.backend:
        own = POLICY.get(spec.backend)
    return own


def reason(name: str, how: Treatment) -> str:
    """Why the policy treats the solver row ``name`` ``how``; "" when it does not."""
    policy = treatment(name)
    return policy.why if policy is not None and policy.treatment is how else ""


def exclusion(name: str) -> str:
    """Why the registered solver ``name`` is not in the benchmark's default matrix ("" if it is).

    The default matrix (``python -m benchmarks`` without ``--solvers``) is every installed solver
    but these: one whose module cannot be imported here (its extra says how to install it), one
    installed but unusable here (a licence missing), and one :data:`POLICY` leaves out (the
    ``exact`` oracle; a backend statadj has no module for). A slice or a one-preset route is in.
    """
    spec = _spec(name)
    if spec is None:
        raise KeyError(f"{name!r} is not a registered solver")
    policy = treatment(name)
    if policy is not None and policy.treatment is Treatment.LEFT_OUT:
        return policy.why
    if spec.unusable_reason:
        return f"installed but unusable here: {spec.unusable_reason}"
    if not spec.installed:
        return f"not installed here ({', '.join(spec.missing)} missing: {spec.install_hint})"
    return ""
