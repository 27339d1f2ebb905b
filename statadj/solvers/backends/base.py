"""The shared machinery of the backend modules: a backend's facts, its registration, its adapter.

Every module of [`statadj.solvers.backends`][statadj.solvers.backends] but this one,
[`result`][statadj.solvers.backends.result] (the adapters' result type) and
[`shared`][statadj.solvers.backends.shared] (whose option builders and readers it re-exports), and
every module a third-party distribution names in the ``statadj.backends`` entry-point group,
describes ONE backend: it builds a [`Backend`][statadj.solvers.backends.base.Backend] with every
fact statadj uses about it (package, qpsolvers name, extra, options per preset, time limit, own
clock, what it can start from and update in place) and its native adapter, a
[`NativeSolver`][statadj.solvers.backends.base.NativeSolver] subclass, and hands it to
[`declare`][statadj.solvers.backends.base.declare], which registers it. A backend module imports
this module only (never the package ``statadj.solvers.backends``, which is still being built while
it runs). See docs/solvers/index.md.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from time import perf_counter
from typing import NamedTuple

import numpy as np

from statadj.qp.presets import PRESETS, check_preset
from statadj.qp.problem import BoundQP, QPResult, Solver, Status
from statadj.solvers.backends.result import AdapterResult, new_result
from statadj.solvers.backends.shared import (
    csc_entries,
    dict_keys,
    eps_abs_rel,
    finite_rows,
    info_attr,
    jax_float64,
    pattern_values,
    with_gap,
)

__all__ = [
    "Answer",
    "Backend",
    "NativeSolver",
    "START_ARMS",
    "STEP_TIME_LIMIT",
    "Starts",
    "check_start",
    "declare",
    "csc_entries",
    "declared",
    "dict_keys",
    "eps_abs_rel",
    "finite_rows",
    "info_attr",
    "pattern_values",
    "jax_float64",
    "with_gap",
]

#: Per-step time limit, s, given to every backend that takes one: 100 sampling gaps, so that a
#: backend that stalls on one QP reports a failure of that step instead of hanging the run, while
#: a merely late step (a deadline miss, counted apart) is left alone.
STEP_TIME_LIMIT = 1.0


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
class Backend:
    """One QP backend and every fact statadj uses about it.

    Attributes
    ----------
    name : str
        Its qpsolvers name; also the registry name of its qpsolvers adapter.
    qpsolvers : bool
        Whether qpsolvers knows it (then its qpsolvers adapter is registered as ``name``); a
        backend qpsolvers does not know has a native adapter only.
    package : str
        Distribution that provides it (for the version and install hint); default ``name``.
    module : str
        The module it imports; default ``package``.
    extra : str
        The statadj extra that installs it; default ``name`` (``pip install 'statadj[name]'``).
    qpsolvers_warm : bool
        Whether qpsolvers (>= 4.12) forwards ``initvals`` to it as a primal warm start.
    sparse : bool
        Whether it takes P as a scipy CSC matrix (else a dense array).
    tolerance : callable
        ε → its own option names for absolute tolerance ε (and zero relative tolerance),
        qpbenchmark's table where it has the backend; ``{}`` when it has none.
    time_limit : str
        Its own option for a per-solve time limit in seconds; "" when it offers none.
    box_as_inequalities : bool
        Its qpsolvers adapter cannot take a box-only problem (lb/ub and nothing else): the finite
        bounds go in as G x ≤ h instead.
    prepare : callable or None
        Run before an adapter of it is built (JAX's float64 switch, say).
    unusable : callable or None
        Why it cannot solve here although its module imports (a licence or platform missing);
        "" when it can. The registry then counts it as not installed and says why.
    native : type or None
        Its native adapter (a [`NativeSolver`][statadj.solvers.backends.base.NativeSolver]
        subclass), registered as ``<name>.native``.
    native_what : str
        What the native adapter does: its registry description (``statadj solvers``, the docs).
    native_starts : Starts
        What the native adapter starts from and updates in place; ``native_warm`` is its
        ``warm_primal``.
    clock : str
        The backend's own clock, as read (bench.md quotes it); "" when it keeps none.
    native_clock : str or None
        The native adapter's own clock where it is not ``clock`` ("" for none); None: ``clock``.
    qpsolvers_clock : callable or None
        Reads that clock, s, from qpsolvers' ``Solution.extras``; None when qpsolvers drops it.
    qpsolvers_iterations : callable or None
        Reads the backend's iteration count from qpsolvers' ``Solution.extras``; None when
        qpsolvers keeps none (the qpsolvers adapter then reports 0: a blank count).
    qpsolvers_options : mapping
        Options the qpsolvers adapter always passes (to switch on the clock, to stop warnings).
    qpsolvers_times : bool
        Whether qpsolvers' adapter records its ``build_time`` and ``solve_time`` (qpsolvers
        4.13.0's pyqpmad adapter does not).
    bench : str
        "" when its adapters belong in the benchmark's default matrix; else why not.
    one_preset : str
        Why the default matrix runs its qpsolvers adapter at one preset (``high``) on Situations
        1–3 only, as it does every qpsolvers route of a backend with a native adapter; "" for
        every preset and scenario.
    """

    name: str
    qpsolvers_warm: bool
    sparse: bool
    tolerance: Callable[[float], dict]
    package: str = ""
    module: str = ""
    extra: str = ""
    time_limit: str = ""
    box_as_inequalities: bool = False
    prepare: Callable[[], None] | None = None
    unusable: Callable[[], str] | None = None
    native: type | None = None
    native_what: str = ""
    native_starts: Starts = Starts()
    clock: str = ""
    native_clock: str | None = None
    qpsolvers_clock: Callable[[dict], float] | None = None
    qpsolvers_iterations: Callable[[dict], float] | None = None
    qpsolvers_options: Mapping[str, object] = field(default_factory=dict)
    bench: str = ""
    one_preset: str = ""
    qpsolvers: bool = True
    qpsolvers_times: bool = True

    def __post_init__(self) -> None:
        for attr, default in (("package", self.name), ("extra", self.name)):
            if not getattr(self, attr):
                object.__setattr__(self, attr, default)
        if not self.module:
            object.__setattr__(self, "module", self.package)

    @property
    def native_warm(self) -> bool:
        """Whether the native adapter starts each solve from what the previous one left."""
        return self.native_starts.warm_primal or bool(self.native_starts.hot)

    @property
    def qpsolvers_starts(self) -> Starts:
        """What the qpsolvers adapter starts from: at most the previous x, nothing kept."""
        return Starts(warm_primal=self.qpsolvers_warm)

    def time_limit_options(self, seconds: float) -> dict:
        """Its own options for a per-solve time limit of ``seconds`` ({} when it has none)."""
        return {self.time_limit: seconds} if self.time_limit else {}

    def options(self, preset: str) -> dict:
        """Its own options for ``preset`` ({} at ``default``: its own defaults)."""
        eps = PRESETS[check_preset(preset)]
        return {} if eps is None else self.tolerance(eps)

    @property
    def native_own_clock(self) -> str:
        """The native adapter's own clock ("" for none)."""
        return self.clock if self.native_clock is None else self.native_clock

    @property
    def native_name(self) -> str:
        """Registry name of the native adapter, or ""."""
        return f"{self.name}.native" if self.native else ""


_DECLARED: dict[str, Backend] = {}


def declare(backend: Backend) -> Backend:
    """Register ``backend`` (its module calls this once, at import) and return it."""
    if backend.native is not None:
        backend.native.backend = backend.name
        backend.native.row = backend
        backend.native.name = backend.native_name
    _DECLARED[backend.name] = backend
    return backend


def declared() -> dict[str, Backend]:
    """Every backend declared so far, by name (the package's registry reads it)."""
    return _DECLARED


# --- The native adapters' base class ----------------------------------------------------------


class Answer(NamedTuple):
    """What one backend solve gave.

    Attributes
    ----------
    x : ndarray, shape (n,), or None
        The solution, or None when the backend reports failure: a float64 array the backend
        does not write into again (an adapter copies a view of the backend's own memory; the
        base class keeps it as the warm start and hands the caller a copy).
    iterations : int
        Iterations it reports (0 when none).
    backend_time : float
        Its own clock for this call (setup or update, and solve), s; NaN when it keeps none.
    z_box : ndarray, shape (n,), or None
        Its box multipliers in qpsolvers' convention (W x + z + z_box = 0 at the optimum,
        z_box > 0 on an active upper bound, < 0 on a lower one), an array the backend does not
        write into again, or a function of no argument that returns it (called only when the
        residuals are read: [`AdapterResult`][statadj.solvers.backends.result.AdapterResult]); None
        when it returns none.
    """

    x: np.ndarray | None
    iterations: int
    backend_time: float
    z_box: np.ndarray | Callable[[], np.ndarray] | None = None


class NativeSolver(Solver):
    """A backend driven through its own API: one model, set up once and updated every step.

    A subclass fills in ``_import``, ``_setup``, ``_update`` (z and the bounds),
    ``_solve`` (an [`Answer`][statadj.solvers.backends.base.Answer]; on a ``fresh`` model with
    ``self._x`` set, the warm arm's point, which it hands the backend if it takes one) and, where
    the backend can change its Hessian in place, ``_update_weight``;
    [`declare`][statadj.solvers.backends.base.declare] ties it to its
    [`Backend`][statadj.solvers.backends.base.Backend] (``row``). This class sets up again on
    another ``_structure`` (another problem: nothing carries over) and every step but in the hot
    arm, times the call, keeps the warm start and turns the multipliers into qpsolvers' residuals. A
    new W array (W = M(θ) is one every step) is the same problem: the warm start is kept, and a kept
    model takes it through ``_update_weight`` or, where the backend cannot, is set up again with the
    warm start handed over. W must not be modified in place between steps (a new W is another
    array).

    Parameters
    ----------
    preset : str
        Accuracy preset ([`statadj.qp.presets`][statadj.qp.presets]), mapped to the backend's own
        tolerance options.
    start : str, optional
        The start arm ([`START_ARMS`][statadj.solvers.backends.base.START_ARMS], one of
        ``row.native_starts.arms``; default its first): ``cold`` sets the model up again every step
        with no initial point, ``warm`` sets it up again and hands it the previous x (and
        multipliers where it takes them), ``hot`` keeps the model and updates it, W too where it can
        (a backend that keeps no model is not set up again).
    **settings
        Further backend settings; they override the preset's, the per-step time limit
        ([`STEP_TIME_LIMIT`][statadj.solvers.backends.base.STEP_TIME_LIMIT], where the backend
        offers one) and the adapter's defaults.
    """

    #: The backend this adapter drives (set by [`declare`][statadj.solvers.backends.base.declare]).
    backend: str
    row: Backend
    #: Settings the adapter starts from (before the time limit, the preset and the caller's).
    defaults: dict = {}
    #: Whether a solve reads the kept x again (a warm start); False where the backend keeps its
    #: own and updates W in place: the caller is then handed the kept x, not a copy.
    _reads_kept_x: bool = True

    def __init__(self, preset: str = "default", start: str | None = None, **settings) -> None:
        row = self.row
        arms = row.native_starts.arms
        self.start = check_start(self.name, start, arms)
        if row.prepare is not None:
            row.prepare()
        self.warm_starts = self.start == "warm" or (self.start == "hot" and row.native_warm)
        # Set up again every step unless the hot arm keeps the model (or there is none to keep).
        self._rebuild = self.start != "hot" and "hot" in arms
        self._cold = self.start == "cold"
        self._keyed = type(self)._structure is not NativeSolver._structure
        # The hot arm's kept model, keyed by n alone: its next QP with the same W is an update.
        self._hot = not (self._rebuild or self._cold or self._keyed)
        # A copy of x for the caller, unless the hot arm never reads the kept x again.
        self._copy_x = not self._hot or self._reads_kept_x
        self.preset = preset
        self.settings = {
            **self.defaults,
            **row.time_limit_options(STEP_TIME_LIMIT),
            **row.options(preset),
            **settings,
        }
        self._import()
        self.reset()

    def reset(self) -> None:
        self._model = None
        self._hot_n: int | None = None  # n of the kept model the hot arm updates (None: none)
        self._W: np.ndarray | None = None
        self._key = None
        self._x: np.ndarray | None = None  # previous solution: the warm start
        self._z_box: np.ndarray | None = None  # its box multipliers (qpsolvers' convention)

    @abstractmethod
    def _import(self) -> None:
        """Import the backend (on construction, so a missing one fails early)."""

    def _structure(self, qp: BoundQP) -> object:
        """What, besides W, fixes the model's shape; a change means a new setup."""
        return qp.z.shape[0]

    @abstractmethod
    def _setup(self, qp: BoundQP) -> object:
        """Build and return the backend's model for ``qp``."""

    @abstractmethod
    def _update(self, qp: BoundQP) -> None:
        """Hand the model ``qp``'s z and bounds (the structure is unchanged)."""

    def _update_weight(self, qp: BoundQP) -> bool:
        """Hand the kept model ``qp``'s new W in place; False (the default) when it cannot, and
        then it is set up again. Called before ``_update``; it leaves the model as it was
        when it returns False."""
        return False

    @abstractmethod
    def _solve(self, qp: BoundQP, fresh: bool) -> Answer:
        """Solve the model as set up or updated for ``qp``; ``fresh`` after a setup."""

    def solve(self, qp: BoundQP) -> QPResult:
        # Lean (issue 29): no re-validation, no copy it need not, no own residuals (computed
        # when read: AdapterResult); the hot arm's kept model and W take one test.
        t0 = perf_counter()
        if qp.W is self._W and qp.z.shape[0] == self._hot_n:
            self._update(qp)
            fresh = False
        else:
            fresh = self._prepare(qp)
        x, iterations, own, z_box = self._solve(qp, fresh)
        if x is None:
            self._x = self._z_box = None
            result = new_result(np.full(qp.n, np.nan), iterations, Status.FAILED, own)
        else:
            if type(x) is not np.ndarray or x.dtype is not _FLOAT64 or x.ndim != 1:
                x = np.array(x, dtype=np.float64).reshape(qp.n)  # a plug-in's list, say
            # x is kept (the warm start), the caller handed a copy unless ``_reads_kept_x``.
            self._x, self._z_box = x, z_box
            # new_result's work inline: this is the path every step takes.
            result = _new(AdapterResult)
            fields = result.__dict__
            fields["x"] = x.copy() if self._copy_x else x
            fields["iterations"] = iterations
            fields["status"] = _SOLVED
            fields["backend_time"] = own
            if z_box is not None:
                fields["_residuals_of"] = (qp, x, z_box)
        result.__dict__["solve_time"] = perf_counter() - t0
        return result

    def _prepare(self, qp: BoundQP) -> bool:
        """Set the model up for ``qp`` or update it (all but the hot path); True: set up."""
        if self._cold:
            self._x = self._z_box = None
        # The default structure (n) without a method call: most adapters keep it.
        key = self._structure(qp) if self._keyed else qp.z.shape[0]
        if self._model is None or key != self._key:  # another problem: nothing carries over
            self._x = self._z_box = None
            fresh = True
        else:  # the same problem, W perhaps another array: the warm start is kept
            fresh = self._rebuild or (qp.W is not self._W and not self._update_weight(qp))
        if fresh:
            self._model, self._key = self._setup(qp), key
        else:
            self._update(qp)
        self._W = qp.W
        self._hot_n = key if self._hot else None
        return fresh


_FLOAT64 = np.dtype(np.float64)
_SOLVED = Status.SOLVED
_new = object.__new__
