"""The binding floors: each native backend's own Python API in a bare loop over a QP sequence.

A native adapter (``<backend>.native``) wraps a backend's binding; its **binding floor** is what
a user's own loop over the same QPs pays: the binding's update, solve and read-back calls for one
QP (and the data the binding needs in its own layout, such as Clarabel's stacked ``b``), nothing
else, timed like the outside clock (``perf_counter`` immediately before and after, per QP). The
adapter's overhead is its outside-clock time minus the floor. For ``e47`` the floor is its
compiled kernel called from Python in a bare loop (the kernel :class:`~statadj.E47Solver` runs).

The floor runs with the adapter's own settings at the preset and warm-started as the adapter's
default start arm is: the model is the adapter's own ``_setup`` (the setup of the first QP, timed
with it, as the adapter's first call is), then each QP goes through the binding alone. One job:
the floors; :func:`paired` alternates one with its adapter's calls, QP by QP, in one process.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from time import perf_counter

import numpy as np

from benchmarks.bench_entries import E47, entry
from statadj import BoundQP
from statadj.exceptions import InputError
from statadj.solvers import make_solver, solver_spec
from statadj.solvers.backends import BACKENDS
from statadj.solvers.e47 import e47_kernel, e47_scratch

__all__ = [
    "BindingLoop",
    "E47_WHAT",
    "Floor",
    "Paired",
    "floor",
    "floor_names",
    "has_floor",
    "paired",
]


@dataclass(frozen=True)
class Floor:
    """One solver's bare binding loop over a QP sequence.

    Attributes
    ----------
    solver : str
        The registry name of the adapter it is the floor of (``daqp.native``, ``e47``).
    times : ndarray, shape (k,)
        Per QP, s: ``perf_counter`` around the binding's update, solve and read-back for one QP.
    what : str
        One line: which binding calls the loop makes.
    x : ndarray, shape (k, n)
        The x the binding read back for each QP (NaN where it reported a failure).
    """

    solver: str
    times: np.ndarray
    what: str
    x: np.ndarray


# --- One backend's step: the binding's calls for one QP on the adapter's model -----------------
# Each takes the adapter (for its model's layout: masks, patterns, settings, never its code
# path), the model, the QP and whether W is a new array, and returns the x read back (None on a
# failure); ``_ = …  # read back`` reads what the adapter reads besides x (multipliers, counts,
# own clock). The warm start is the model's own (hot) unless the backend keeps none.


def _daqp(a, m, qp, new_w):
    if new_w:
        m.update(H=qp.W)
    m.update(f=qp.z, bupper=qp.upper, blower=qp.lower)
    x, _, exitflag, info = m.solve()
    _ = info["lam"], info["iterations"], info["setup_time"], info["solve_time"]  # read back
    return x if exitflag >= 1 else None


def _osqp(a, m, qp, new_w):
    if new_w:
        m.update(Px=qp.W[a._pattern])
    core = a._core  # the compiled solver the osqp.OSQP class wraps (None: the class's calls)
    if core is None:
        m.update(q=qp.z, l=qp.lower, u=qp.upper)
        res = m.solve(raise_error=False)
        info, solution = res.info, res
    else:
        big = a._infinity  # the bounds clipped as osqp.OSQP.update clips them
        core.update_data_vec(q=qp.z, l=np.maximum(qp.lower, -big), u=np.minimum(qp.upper, big))
        core.solve()
        info, solution = core.info, core.solution
    _ = solution.y, info.iter, info.run_time  # read back
    return solution.x if info.status_val == a._osqp.SolverStatus.OSQP_SOLVED else None


def _proxqp(a, m, qp, new_w):
    if new_w:
        m.update(H=qp.W)
    m.update(g=qp.z, l_box=qp.lower, u_box=qp.upper)
    m.solve(a._x, None, None)  # warm from the previous x (its initial guess set once: _warm_guess)
    results = m.results
    info = results.info
    _ = results.z, info.iter, info.run_time  # read back
    if info.status != a._proxqp.QPSolverOutput.PROXQP_SOLVED:
        return None
    a._x = results.x
    return a._x


def _proxqp_warm_guess(a, m) -> None:
    """The adapter's warm start: its initial guess, set once on a set-up model."""
    m.settings.initial_guess = a._proxqp.InitialGuess.WARM_START


def _piqp(a, m, qp, new_w):
    if new_w:
        m.update(P=np.asfortranarray(qp.W))
    m.update(c=qp.z, x_l=qp.lower, x_u=qp.upper)
    status = m.solve()
    result = m.result
    _ = result.z_bu, result.z_bl, result.info.iter, result.info.run_time  # read back
    return result.x if status == a._piqp.PIQP_SOLVED else None


def _clarabel(a, m, qp, new_w):
    if new_w:
        m.update(P=qp.W[a._pattern])
    m.update(q=qp.z, b=np.concatenate((qp.upper[a._hi], -qp.lower[a._lo])))
    sol = m.solve()
    _ = sol.z, sol.iterations  # read back
    return sol.x if sol.status == a._clarabel.SolverStatus.Solved else None


def _highs(a, m, qp, new_w):
    if new_w:
        a._model = m
        a._update_weight(qp)  # passHessian of the lower triangle, as the adapter hands it
    n = qp.n
    m.changeColsCost(n, a._cols, qp.z)
    m.changeColsBounds(n, a._cols, qp.lower, qp.upper)
    m.run()
    _ = m.getInfo().qp_iteration_count  # read back
    if m.getModelStatus() != a._highspy.HighsModelStatus.kOptimal:
        return None
    sol = m.getSolution()
    _ = sol.col_dual  # read back
    return sol.col_value


def _qpalm(a, m, qp, new_w):
    if new_w:
        m.update_Q_A(qp.W[a._pattern], np.ones(qp.n))
    m.update_q(qp.z)
    m.update_bounds(bmin=qp.lower, bmax=qp.upper)
    if a._y is not None:
        m.warm_start(a._x, a._y)
    m.solve()
    info = m.info
    _ = info.iter, info.run_time  # read back
    if info.status != "solved":
        a._x = a._y = None
        return None
    a._x, a._y = m.solution.x, m.solution.y  # QPALM's own warm start, as the adapter hands it
    return a._x


def _pyqpmad(a, m, qp, new_w):
    pyqpmad = a._pyqpmad
    if new_w:
        a._H = np.array(qp.W, dtype=np.float64, order="F")
        a._params.hessian_type = pyqpmad.HessianType.HESSIAN_LOWER_TRIANGULAR
    x = np.zeros(qp.n)
    status = m.solve(x, a._H, qp.z, qp.lower, qp.upper, None, None, None, a._params)
    a._params.hessian_type = pyqpmad.HessianType.HESSIAN_CHOLESKY_FACTOR
    _ = m.get_num_iterations(), m.get_inequality_dual()  # read back
    return x if status == pyqpmad.ReturnStatus.OK else None


def _scs(a, m, qp, new_w):
    m.update(b=np.concatenate((qp.upper[a._hi], -qp.lower[a._lo], a._pad)), c=qp.z)
    result = m.solve(warm_start=True)
    info = result["info"]
    _ = result["y"], info["iter"], info["solve_time"]  # read back
    return result["x"] if info["status_val"] == 1 else None


def _gurobi(a, m, qp, new_w):
    grb = a._gurobipy.GRB
    var = a._var
    if new_w:
        a._model = m
        a._objective(m, qp)
    var.Obj = qp.z
    var.LB = np.where(np.isfinite(qp.lower), qp.lower, -grb.INFINITY)
    var.UB = np.where(np.isfinite(qp.upper), qp.upper, grb.INFINITY)
    m.optimize()
    _ = m.BarIterCount, m.IterCount, m.Runtime  # read back
    return var.X if m.Status == grb.OPTIMAL else None


def _qtqp(a, m, qp, new_w):
    b = np.concatenate((qp.upper[a._hi], -qp.lower[a._lo]))
    solver = m.QTQP(a=a._A, b=b, c=qp.z, z=0, p=a._P)
    result = solver.solve(warm_start=a._warm, **a.settings)
    if result.status != m.SolutionStatus.SOLVED:
        a._warm = None
        return None
    a._warm = (result.x, result.y, result.s)  # the previous x, y, s, as the adapter hands them
    _ = result.iterations  # read back
    return result.x


def _quadprog(a, m, qp, new_w):
    eq, lo, hi = a._eq, a._lo, a._hi
    b = np.concatenate((qp.lower[eq], qp.lower[lo], -qp.upper[hi]))
    C, b = (a._C, b) if b.size else (None, None)
    x, _, _, iterations, lag, _ = m.solve_qp(a._G, -qp.z, C, b, eq.size)
    return x


def _qpax(a, m, qp, new_w):
    x, _, z, _, converged, iterations = a._jax.block_until_ready(m(qp.W, qp.z, qp.lower, qp.upper))
    _ = int(iterations)  # read back
    return np.asarray(x) if bool(converged) else None


def _jaxopt_osqp(a, m, qp, new_w):
    init = a._init if a._init is not None else a._start(qp.W, qp.z, qp.lower, qp.upper)
    params, state = a._jax.block_until_ready(m(qp.W, qp.z, qp.lower, qp.upper, init))
    _ = int(state.iter_num)  # read back
    if int(state.status) != 1:
        a._init = None
        return None
    a._init = params  # warm from the previous KKT solution, as the adapter hands it
    return np.asarray(params.primal[0])


@dataclass(frozen=True)
class _Binding:
    """One backend's floor: ``step(adapter, model, qp, new_w)`` the call per QP after the first,
    ``what`` it calls, ``set_up(adapter, model)`` what the adapter sets once on a new model
    (None: nothing)."""

    step: Callable
    what: str
    set_up: Callable | None = None


_BINDINGS: dict[str, _Binding] = {
    "daqp": _Binding(_daqp, "daqp.Model.update(f, bupper, blower) [+ update(H)], solve(), info"),
    "osqp": _Binding(
        _osqp,
        "osqp.OSQP's compiled solver: update_data_vec(q, l, u) [+ update(Px)], solve(), "
        "info, solution x/y",
    ),
    "proxqp": _Binding(
        _proxqp,
        "proxqp.dense.QP.update(g, l_box, u_box) [+ update(H)], solve(), results",
        _proxqp_warm_guess,
    ),
    "piqp": _Binding(_piqp, "piqp.DenseSolver.update(c, x_l, x_u) [+ update(P)], solve(), result"),
    "clarabel": _Binding(
        _clarabel, "clarabel.DefaultSolver.update(q, b) [+ update(P)], solve(), solution x/z"
    ),
    "highs": _Binding(
        _highs,
        "Highs.changeColsCost, changeColsBounds, run(), getInfo, getModelStatus, getSolution",
    ),  # fmt: skip
    "qpalm": _Binding(
        _qpalm, "qpalm.Solver.update_q, update_bounds, warm_start(x, y), solve(), solution, info"
    ),
    "pyqpmad": _Binding(
        _pyqpmad, "pyqpmad.Solver.solve(x, factor, z, lower, upper), iterations, inequality dual"
    ),
    "scs": _Binding(_scs, "scs.SCS.update(b, c), solve(warm_start=True), x/y/info"),
    "gurobi": _Binding(_gurobi, "MVar.Obj/LB/UB set, Model.optimize(), X, Runtime"),
    "qtqp": _Binding(_qtqp, "qtqp.QTQP(a, b, c, p) per QP, solve(warm_start=previous x, y, s)"),
    "quadprog": _Binding(_quadprog, "quadprog.solve_qp(G, -z, C, b, meq)"),
    "qpax": _Binding(_qpax, "the jitted qpax.solve_qp, block_until_ready, x read back"),
    "jaxopt_osqp": _Binding(
        _jaxopt_osqp,
        "the jitted jaxopt.BoxOSQP.run, block_until_ready, x read back (warm from the last)",
    ),
}


def floor_names() -> list[str]:
    """Every solver with a floor here: ``e47`` and every declared native with a binding loop."""
    natives = [
        row.native_name
        for name, row in BACKENDS.items()
        if row.identity.native and name in _BINDINGS
    ]
    return [E47, *natives]


def has_floor(solver: str) -> bool:
    """Whether :func:`floor` can time ``solver``: ``e47`` or a native adapter with a binding
    loop here (installed or not: :func:`floor` says so when it is not)."""
    return solver in floor_names()


def _check(solver: str) -> None:
    if not has_floor(solver):
        raise InputError(
            f"no binding floor for solver {solver!r}; floors exist for: {', '.join(floor_names())}"
        )
    if not solver_spec(solver).installed:  # a known name: no discovery
        raise InputError(f"solver {solver!r} is not installed here, so it has no floor to time")


class BindingLoop:
    """The floor's call for one QP, untimed: ``loop.call(qp, loop.structure(qp))`` is the x read
    back (None: a failure).

    Called on the QPs of a sequence in order, it keeps what the binding keeps between them (the
    model, the warm start), as the adapter's default start arm does.

    Parameters
    ----------
    solver : str
        ``e47`` or a native adapter's name (:func:`has_floor`).
    preset : str
        The accuracy preset: the adapter's own settings at it are the binding's.
    """

    def __init__(self, solver: str, preset: str) -> None:
        _check(solver)
        self.solver = solver
        self.adapter = make_solver(solver, preset=preset)  # its settings, its default arm
        self._own = entry(solver).own  # statadj's own solver: its floor is its kernel
        if self._own:
            self.what = E47_WHAT
            self.call = self._e47
        else:
            self._binding = _BINDINGS[solver.removesuffix(".native")]
            self._step, self.what = self._binding.step, self._binding.what
            self.call = self._native
        self._model = self._key = self._W = None
        self._x = None

    def structure(self, qp: BoundQP) -> object:
        """The model's structure for ``qp`` (its adapter's): call before the timed call."""
        return None if self._own else self.adapter._structure(qp)

    def _native(self, qp: BoundQP, structure: object = None) -> np.ndarray | None:
        adapter = self.adapter
        if self._model is None or structure != self._key:
            adapter.reset()
            model = adapter._model = self._model = adapter._setup(qp)
            self._key, self._W = structure, qp.W
            # The first solve of a set-up model, as the adapter's first call makes it.
            x = adapter._x = adapter._solve(qp, True)[0]
            if self._binding.set_up is not None:
                self._binding.set_up(adapter, model)
            return x
        new_w = qp.W is not self._W
        self._W = qp.W
        return self._step(adapter, self._model, qp, new_w)

    def _e47(self, qp: BoundQP, structure: object = None) -> np.ndarray | None:
        n = qp.z.shape[0]
        if self._x is None or self._x.shape[0] != n:
            self._x, self._model = np.zeros(n), e47_scratch(n)
        a, x = self.adapter, self._x
        _, converged = e47_kernel(qp.W, qp.z, qp.lower, qp.upper, x, a.tol, a.max_iter, self._model)
        if converged:
            return x
        self._x = None  # a capped iterate is no warm start, as in E47Solver
        return None


#: What the E47 floor calls.
E47_WHAT = (
    "e47_kernel(W, z, lower, upper, x, tol, max_iter, scratch) in place, warm from the last x"
)


def floor(solver: str, qps: Sequence[BoundQP], preset: str) -> Floor:
    """The binding floor of ``solver`` over ``qps`` at ``preset`` (module doc).

    Raises
    ------
    InputError
        ``solver`` has no floor (an unknown name, a qpsolvers route, the oracle), is not
        installed here, or ``qps`` is empty.
    """
    _check(solver)
    if len(qps) == 0:
        raise InputError("floor needs at least one QP; got an empty sequence")
    loop = BindingLoop(solver, preset)
    times = np.empty(len(qps))
    xs = np.full((len(qps), qps[0].n), np.nan)
    for k, qp in enumerate(qps):
        structure = loop.structure(qp)
        t0 = perf_counter()
        x = loop.call(qp, structure)
        t1 = perf_counter()
        times[k] = t1 - t0
        if x is not None:
            xs[k] = np.asarray(x, dtype=np.float64).reshape(-1)
    return Floor(solver, times, loop.what, xs)


@dataclass(frozen=True)
class Paired:
    """An adapter's outside clock and its floor, timed call by call over one QP sequence.

    Attributes
    ----------
    solver : str
        The adapter's registry name.
    adapter, floor : ndarray, shape (k,)
        Per QP, s: ``perf_counter`` around ``Solver.solve(qp)``, and around the floor's call.
    """

    solver: str
    adapter: np.ndarray
    floor: np.ndarray

    @property
    def overhead(self) -> float:
        """median(adapter) − median(floor), s: what the adapter costs over its binding."""
        return float(np.median(self.adapter) - np.median(self.floor))


def paired(solver: str, qps: Sequence[BoundQP], preset: str) -> Paired:
    """``solver``'s adapter and its floor over ``qps``, interleaved QP by QP in this process
    (A B, then B A on the next QP, and so on), so that both see the same load of the machine.
    Each keeps its own model and warm start; the adapter is a fresh :func:`make_solver`."""
    loop = BindingLoop(solver, preset)
    adapter = make_solver(solver, preset=preset)
    a, f = np.empty(len(qps)), np.empty(len(qps))
    for k, qp in enumerate(qps):
        structure = loop.structure(qp)
        for first in (True, False) if k % 2 == 0 else (False, True):
            if first:
                t0 = perf_counter()
                adapter.solve(qp)
                a[k] = perf_counter() - t0
            else:
                t0 = perf_counter()
                loop.call(qp, structure)
                f[k] = perf_counter() - t0
    return Paired(solver, a, f)
