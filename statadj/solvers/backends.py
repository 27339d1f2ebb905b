"""The backend table: every QP backend statadj knows, declared once.

One :class:`Backend` row per package: its qpsolvers name, whether qpsolvers forwards a warm start,
whether P goes in sparse, its own tolerance options per preset, its per-step time limit, its native
adapter (``<name>.native``) and its own clock. The registry, the presets, the adapters and the
tests all read it, so a backend's facts live here and nowhere else. See README, *Solvers*.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from statadj.qp.presets import PRESETS, check_preset

__all__ = [
    "Backend",
    "BACKENDS",
    "STEP_TIME_LIMIT",
    "backend_options",
    "high_failure",
    "qpsolvers_clock",
    "native_class",
]

#: Per-step time limit, s, given to every backend that takes one: 100 sampling gaps, so that a
#: backend that stalls on one QP reports a failure of that step instead of hanging the run, while
#: a merely late step (a deadline miss, counted apart) is left alone.
STEP_TIME_LIMIT = 1.0


def _eps_abs_rel(eps: float) -> dict:
    return {"eps_abs": eps, "eps_rel": 0.0}


def _with_gap(eps: float) -> dict:
    # The gap tolerances take effect only with check_duality_gap on (qpbenchmark sets it too).
    return {
        **_eps_abs_rel(eps),
        "eps_duality_gap_abs": eps,
        "eps_duality_gap_rel": 0.0,
        "check_duality_gap": True,
    }


#: ECOS's own defaults for abstol and reltol: the preset may tighten them, never loosen them.
ECOS_DEFAULT_GAP = 1e-8


def _ecos(eps: float) -> dict:
    gap = min(eps, ECOS_DEFAULT_GAP)
    return {"feastol": eps, "abstol": gap, "reltol": gap}


def _info_attr(*names: str, scale: float = 1.0) -> Callable[[dict], float]:
    """A reader of ``extras["info"].<name> + …`` (times in units of ``scale`` s)."""

    def read(extras: dict) -> float:
        info = extras.get("info") if isinstance(extras, dict) else None
        if info is None:
            return math.nan
        return scale * sum(float(getattr(info, n)) for n in names)

    return read


def _dict_keys(*names: str, scale: float = 1.0) -> Callable[[dict], float]:
    def read(extras: dict) -> float:
        if not isinstance(extras, dict) or not all(n in extras for n in names):
            return math.nan
        return scale * sum(float(extras[n]) for n in names)

    return read


def _ecos_clock(extras: dict) -> float:
    timing = extras.get("timing") if isinstance(extras, dict) else None
    return math.nan if timing is None else float(timing["runtime"])


@dataclass(frozen=True)
class Backend:
    """One QP backend and every fact statadj uses about it.

    Attributes
    ----------
    name : str
        Its qpsolvers name; also the registry name of its qpsolvers adapter.
    package : str
        Distribution that provides it (for the version and install hint), and the module it
        imports (:attr:`module`); default: ``name``.
    qpsolvers_warm : bool
        Whether qpsolvers (>= 4.12) forwards ``initvals`` to it as a primal warm start.
    sparse : bool
        Whether it takes P as a scipy CSC matrix (else a dense array).
    tolerance : callable
        ε → its own option names for absolute tolerance ε and zero relative tolerance
        (qpbenchmark's table); ``{}`` when it has none.
    time_limit : str
        Its own option for a per-solve time limit in seconds; "" when it offers none.
    native : str
        ``"module:Class"`` of its native adapter under :mod:`statadj.solvers.native`, or "".
    native_what : str
        What the native adapter does: its registry description (``statadj solvers``, README).
    native_warm : bool
        Whether the native adapter starts each solve from what the previous one left.
    clock : str
        The backend's own clock, as read (bench.md quotes it); "" when it keeps none.
    native_clock : str or None
        The native adapter's own clock where it is not ``clock`` ("" for none); None: ``clock``.
    qpsolvers_clock : callable or None
        Reads that clock, s, from qpsolvers' ``Solution.extras``; None when qpsolvers drops it.
    high_failure : str
        Why it fails statadj's checks at the ``high`` preset, as measured while building its
        adapters (tests/test_backends.py asserts the outcomes; bench.md quotes it); "" if it
        does not.
    """

    name: str
    qpsolvers_warm: bool
    sparse: bool
    tolerance: Callable[[float], dict]
    package: str = ""
    time_limit: str = ""
    native: str = ""
    native_what: str = ""
    native_warm: bool = False
    clock: str = ""
    native_clock: str | None = None
    qpsolvers_clock: Callable[[dict], float] | None = None
    #: Options the qpsolvers adapter always passes (to switch on the clock, to stop warnings).
    qpsolvers_options: Mapping[str, object] = field(default_factory=dict)
    high_failure: str = ""

    def __post_init__(self) -> None:
        if not self.package:
            object.__setattr__(self, "package", self.name)

    @property
    def module(self) -> str:
        """The module it imports: its distribution's name, for every backend so far."""
        return self.package

    def time_limit_options(self, seconds: float) -> dict:
        """Its own options for a per-solve time limit of ``seconds`` ({} when it has none)."""
        return {self.time_limit: seconds} if self.time_limit else {}

    @property
    def native_own_clock(self) -> str:
        """The native adapter's own clock ("" for none)."""
        return self.clock if self.native_clock is None else self.native_clock

    @property
    def native_name(self) -> str:
        """Registry name of the native adapter, or ""."""
        return f"{self.name}.native" if self.native else ""


def _table(*rows: Backend) -> Mapping[str, Backend]:
    return MappingProxyType({b.name: b for b in rows})


#: qpsolvers name → :class:`Backend`, in registration order.
BACKENDS: Mapping[str, Backend] = _table(
    Backend(
        "clarabel",
        qpsolvers_warm=False,
        sparse=True,
        tolerance=lambda eps: {"tol_feas": eps, "tol_gap_abs": eps, "tol_gap_rel": 0.0},
        time_limit="time_limit",
        native="clarabel_:ClarabelNative",
        native_what="clarabel.DefaultSolver built once, update(q, b), presolve off",
        clock="DefaultSolution.solve_time (setup and solve of a fresh solver)",
        # For a solver kept across solves, Clarabel's solve_time is a running total: the setup,
        # the latest solve and every post-process so far (that timer grew by about 0.2 µs a
        # solve with clarabel 0.11.1): no per-solve clock for the native adapter.
        native_clock="",
        qpsolvers_clock=_dict_keys("solve_time"),
    ),
    Backend(
        "cvxopt",
        qpsolvers_warm=True,
        sparse=False,
        # cvxopt stops on an absolute *or* a relative gap: both must be asked for ε.
        tolerance=lambda eps: {"feastol": eps, "abstol": eps, "reltol": 0.0},
    ),
    Backend(
        "daqp",
        qpsolvers_warm=True,
        sparse=False,
        tolerance=lambda eps: {"primal_tol": eps, "dual_tol": eps},
        time_limit="time_limit",
        native="daqp_:DAQPNative",
        native_what="daqp.Model set up once (the box as simple bounds), update(f, bupper, blower), "
        "hot-started from the previous active set",
        native_warm=True,
        clock="info setup_time + solve_time",
    ),
    Backend(
        "ecos",
        qpsolvers_warm=False,
        sparse=False,
        tolerance=_ecos,
        clock="info timing runtime (setup + solve)",
        qpsolvers_clock=_ecos_clock,
        high_failure="qpsolvers hands ECOS the QP as a second-order cone program, and ECOS stops"
        " at a gap of 1e-8 to 1e-6 near the degenerate steps (the presets only tighten ECOS:"
        " feastol = ε, abstol and reltol = min(ε, 1e-8), its defaults);",
    ),
    Backend(
        "highs",
        package="highspy",
        qpsolvers_warm=False,
        sparse=True,
        tolerance=lambda eps: {
            "primal_feasibility_tolerance": eps,
            "dual_feasibility_tolerance": eps,
        },
        time_limit="time_limit",
        native="highs_:HiGHSNative",
        native_what="one highspy.Highs model, changeColsCost/changeColsBounds, run() again "
        "(this saves the model building, not iterations: HiGHS's QP solver does not hot-start)",
        # Not warm: HiGHS's QP solver takes as many iterations on the kept model as on a fresh
        # one (measured with highspy 1.16 on a drifting 30-variable sequence).
        clock="Highs.getRunTime() around run()",
        high_failure="its QP solver regularizes the Hessian by qp_regularization_value = 1e-7"
        " (about 5e-8 off at `high`); without it, it leaves coordinates whose gradient is below"
        " about 1e-4 at zero;",
    ),
    Backend(
        "osqp",
        qpsolvers_warm=True,
        sparse=True,
        tolerance=_eps_abs_rel,
        time_limit="time_limit",
        native="osqp_:OSQPNative",
        native_what="osqp.OSQP set up once, update(q, l, u) each step, warm-started",
        native_warm=True,
        clock="info.run_time (setup or update, solve and polish)",
        qpsolvers_clock=_info_attr("run_time"),
        # osqp >= 1.0 warns on every call unless told how to report a failure.
        qpsolvers_options={"raise_error": False},
    ),
    Backend(
        "piqp",
        qpsolvers_warm=False,
        sparse=False,
        tolerance=_with_gap,
        native="piqp_:PIQPNative",
        native_what="piqp.DenseSolver set up once, update(c, x_l, x_u)",
        clock="result.info.run_time (setup or update, and solve; compute_timings on)",
        qpsolvers_clock=_info_attr("run_time"),
        qpsolvers_options={"compute_timings": True},
        high_failure="at the first step the ramp makes every box [0, 0], and PIQP answers 1.5e-9"
        " outside it at eps_abs = 1e-9 (its own residuals are scaled);",
    ),
    Backend(
        "proxqp",
        package="proxsuite",
        qpsolvers_warm=True,
        sparse=False,
        tolerance=_with_gap,
        native="proxqp_:ProxQPNative",
        native_what="proxsuite.proxqp.dense.QP with native box constraints, init once, update, "
        "warm-started from the previous x (re-solved cold if that answer fails the checks)",
        native_warm=True,
        clock="results.info.run_time (setup or update, and solve; compute_timings on; µs)",
        qpsolvers_clock=_info_attr("run_time", scale=1e-6),
        qpsolvers_options={"compute_timings": True},
    ),
    Backend(
        "qpalm",
        # qpsolvers 4.13 turns initvals into a setting "x", which qpalm.Settings does not have
        # and which it drops silently: no warm start reaches QPALM that way.
        qpsolvers_warm=False,
        sparse=True,
        tolerance=_eps_abs_rel,
        time_limit="time_limit",
        native="qpalm_:QPALMNative",
        native_what="qpalm.Solver set up once, update_q/update_bounds, warm-started from the "
        "previous x and y",
        native_warm=True,
        clock="info.run_time (setup or update, plus solve)",
        qpsolvers_clock=_info_attr("run_time"),
    ),
    Backend(
        "quadprog",
        qpsolvers_warm=False,
        sparse=False,
        tolerance=lambda eps: {},  # no tolerance to set: an exact active-set method
        native="quadprog_:QuadprogNative",
        native_what="quadprog.solve_qp called directly on the finite bounds (a fixed coordinate as "
        "one equality), no qpsolvers layer",
    ),
    Backend(
        "scs",
        qpsolvers_warm=True,
        sparse=True,
        tolerance=_eps_abs_rel,
        time_limit="time_limit_secs",
        native="scs_:SCSNative",
        native_what="scs.SCS set up once, update(b, c), warm-started from the previous x, y and s",
        native_warm=True,
        clock="info setup_time + solve_time (ms)",
        qpsolvers_clock=_dict_keys("setup_time", "solve_time", scale=1e-3),
    ),
)


def backend_options(backend: str, preset: str) -> dict[str, float]:
    """The options that apply ``preset`` to ``backend`` (a qpsolvers name); {} at ``default``.

    The option names are the backend's own, from its row's :attr:`Backend.tolerance`
    (qpbenchmark's table: absolute tolerance ε, zero relative tolerance; ProxQP and PIQP also get
    ``check_duality_gap``, without which their gap tolerances have no effect; ECOS's abstol/reltol
    are only ever tightened from its 1e-8 defaults). A backend statadj has no row for gets {} at
    every preset; its answers are still validated against the preset's tolerance.
    """
    eps = PRESETS[check_preset(preset)]
    if eps is None or backend not in BACKENDS:
        return {}
    return BACKENDS[backend].tolerance(eps)


def qpsolvers_clock(backend: str, extras: dict) -> float:
    """The backend's own time, s, from qpsolvers' ``Solution.extras``; NaN when not there."""
    row = BACKENDS.get(backend)
    if row is None or row.qpsolvers_clock is None:
        return math.nan
    try:
        return row.qpsolvers_clock(extras)
    except (AttributeError, KeyError, TypeError, ValueError):
        return math.nan


def high_failure(solver: str) -> str:
    """:attr:`Backend.high_failure` of a solver's backend (its qpsolvers or native adapter)."""
    row = BACKENDS.get(solver.removesuffix(".native"))
    return row.high_failure if row else ""


def native_class(backend: str) -> type:
    """The native adapter class of ``backend`` (imports its module, not the backend)."""
    import importlib

    module, cls = BACKENDS[backend].native.split(":")
    return getattr(importlib.import_module(f"statadj.solvers.native.{module}"), cls)
