"""The shared machinery of the backend modules: a backend's facts, their check, its adapter.

Every module of [`statadj.solvers.backends`][statadj.solvers.backends] but this one,
[`result`][statadj.solvers.backends.result] (the adapters' result type) and
[`shared`][statadj.solvers.backends.shared] (whose option builders and readers it re-exports), and
every module a third-party distribution names in the ``statadj.backends`` entry-point group,
describes ONE backend: its ``BACKEND`` is a [`Backend`][statadj.solvers.backends.facts.Backend]
holding every fact statadj uses about it, by role: its
[`Identity`][statadj.solvers.backends.facts.Identity] (package, extra, native adapter, a
[`NativeSolver`][statadj.solvers.backends.base.NativeSolver] subclass), its
[`Options`][statadj.solvers.backends.facts.Options] (per preset, time limit, the form of P and the
box), its [`AdapterStarts`][statadj.solvers.backends.facts.AdapterStarts] (what each adapter starts
from and updates in place) and its [`Clocks`][statadj.solvers.backends.facts.Clocks]; it is checked
by [`declare`][statadj.solvers.backends.base.declare], which registers nothing. A backend module
imports this module only (never the package ``statadj.solvers.backends``, which is still being
built while it runs); the records are in [`facts`][statadj.solvers.backends.facts]. See
docs/solvers/index.md.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable, Mapping
from time import perf_counter
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from statadj.qp.presets import check_preset
from statadj.qp.problem import BoundQP, QPResult, Solver, Status
from statadj.solvers.backends.facts import (
    START_ARMS,
    AdapterStarts,
    Backend,
    Clocks,
    Identity,
    Options,
    Starts,
    check_start,
)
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
    "AdapterStarts",
    "Answer",
    "Backend",
    "Clocks",
    "Identity",
    "NativeSolver",
    "Options",
    "START_ARMS",
    "STEP_TIME_LIMIT",
    "Starts",
    "check_start",
    "declare",
    "csc_entries",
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


def declare(backend: Backend) -> Backend:
    """Check ``backend`` (its module calls this once, at import, as ``BACKEND = declare(...)``)
    and return it unchanged.

    The package reads each backend module's ``BACKEND``
    ([`BACKENDS`][statadj.solvers.backends.BACKENDS]); nothing is registered here and nothing is
    written onto the adapter class: a native adapter is handed its row when it is built.

    Raises
    ------
    TypeError
        ``backend`` is no [`Backend`][statadj.solvers.backends.facts.Backend], or its ``native``
        is no [`NativeSolver`][statadj.solvers.backends.base.NativeSolver] subclass.
    """
    if not isinstance(backend, Backend):
        raise TypeError(f"declare takes a Backend, not {type(backend).__name__}")
    native = backend.identity.native
    if native is not None and not (isinstance(native, type) and issubclass(native, NativeSolver)):
        raise TypeError(f"backend {backend.name!r}: native must be a NativeSolver subclass")
    return backend


# --- The native adapters' base class ----------------------------------------------------------


class Answer(NamedTuple):
    """What one backend solve gave: the record a plug-in's ``_solve`` may return.

    statadj's own adapters return the same four fields as a plain tuple, in this order: a
    NamedTuple's constructor is Python code, a measurable share of the per-call overhead over the
    binding that the benchmark measures (``results/bench.md``'s *floor / overhead* column).

    Attributes
    ----------
    x : ndarray, shape (n,), or None
        The solution, or None when the backend reports failure: a float64 array the backend
        does not write into again (an adapter copies a view of the backend's own memory; the
        base class keeps it as the warm start and hands the caller a copy, or x itself where no
        later solve reads it: `NativeSolver._reads_kept_x`).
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
    ``_solve`` (an [`Answer`][statadj.solvers.backends.base.Answer], or its four fields as a plain
    tuple in its order; on a ``fresh`` model with
    ``self._x`` set, the warm arm's point, which it hands the backend if it takes one) and, where
    the backend can change its Hessian in place, ``_update_weight``; it is built with its
    [`Backend`][statadj.solvers.backends.facts.Backend] (``row``: the registry's factory hands it
    over). This class sets up again on
    another ``_structure`` (another problem: nothing carries over) and every step but in the hot
    arm, times the call, keeps the warm start and turns the multipliers into qpsolvers' residuals. A
    new W array (W = M(θ) is one every step) is the same problem: the warm start is kept, and a kept
    model takes it through ``_update_weight`` or, where the backend cannot, is set up again with the
    warm start handed over. W must not be modified in place between steps (a new W is another
    array).

    Parameters
    ----------
    row : Backend
        The facts of the backend it drives (``row.identity.native`` is this class); its ``name`` is
        ``row.native_name``.
    preset : str
        Accuracy preset ([`statadj.qp.presets`][statadj.qp.presets]), mapped to the backend's own
        tolerance options; recorded as ``preset``.
    start : str, optional
        The start arm ([`START_ARMS`][statadj.solvers.backends.facts.START_ARMS], one of
        ``row.starts.native.arms``, recorded as ``start``; default its first): ``cold`` sets
        the model up again every step with no initial point, ``warm`` sets it up again and hands
        it the previous x (and multipliers where it takes them), ``hot`` keeps the model and
        updates it, W too where it can (a backend that keeps no model is not set up again).
    **settings
        Further backend settings; they override the preset's, the per-step time limit
        ([`STEP_TIME_LIMIT`][statadj.solvers.backends.base.STEP_TIME_LIMIT], where the backend
        offers one) and the adapter's defaults.
    """

    #: Settings the adapter starts from (before the time limit, the preset and the caller's);
    #: read-only, so that no instance can change another's.
    defaults: Mapping[str, object] = MappingProxyType({})
    #: Whether a solve reads the kept x again (a warm start); False where the backend keeps its
    #: own and updates W in place: the caller is then handed the kept x, not a copy.
    _reads_kept_x: bool = True

    def __init__(
        self, row: Backend, preset: str = "default", start: str | None = None, **settings
    ) -> None:
        self.row = row
        self.name = row.native_name
        arms = row.starts.native.arms
        self.start = check_start(self.name, start, arms)
        if row.identity.prepare is not None:
            row.identity.prepare()
        self.warm_starts = self.start == "warm" or (self.start == "hot" and row.native_warm)
        # Set up again every step unless the hot arm keeps the model (or there is none to keep).
        self._rebuild = self.start != "hot" and "hot" in arms
        self._cold = self.start == "cold"
        self._keyed = type(self)._structure is not NativeSolver._structure
        # The hot arm's kept model, keyed by n alone: its next QP with the same W is an update.
        self._hot = not (self._rebuild or self._cold or self._keyed)
        # A copy of x for the caller, unless the hot arm never reads the kept x again.
        self._copy_x = not self._hot or self._reads_kept_x
        self.preset = check_preset(preset)
        self.settings = {
            **self.defaults,
            **row.options.time_limit_options(STEP_TIME_LIMIT),
            **row.options.at(preset),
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
    def _solve(self, qp: BoundQP, fresh: bool) -> Answer | tuple:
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
        if x is None:  # the next call goes the general way: an adapter may drop its model
            self._x = self._z_box = self._hot_n = None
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
