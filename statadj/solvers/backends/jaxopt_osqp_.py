"""jaxopt's OSQP (JAX): through qpsolvers and natively (``jaxopt.BoxOSQP``, jitted).

qpsolvers hands it the box as G x ≤ h (``jaxopt.OSQP``'s ``params_ineq``), P dense (it converts
P with ``jnp.array``, which a sparse matrix fails). Double precision: jaxopt runs in float32
unless JAX is switched to float64 (in float32 it answered 4.4e-4 outside the box at step 0 at
every preset), so this module's ``prepare`` step is `jax_float64` (run when an
adapter is built; see there why not at import). Options per preset as qpbenchmark maps them:
``tol`` = ε (its default is 1e-3, which the ``default`` preset keeps). qpsolvers' adapter
builds a new ``jaxopt.OSQP`` each call and ignores initvals. No own clock.

The native adapter ``jaxopt_osqp.native`` runs ``jaxopt.BoxOSQP`` (l ≤ A x ≤ u with A = I: the
box itself) inside one ``jax.jit`` per settings, so JAX traces and compiles it once per shape n
(the first call of a shape pays that: seconds) and every later call runs the compiled function,
warm-started from the previous step's ``KKTSolution`` (x, z and y); each call blocks until the
answer is ready, so its time is the whole solve. It returns no box multipliers here (BoxOSQP's
y is the multiplier of A x = z, whose sign convention statadj does not rely on).

Slow through qpsolvers ([`slow`][statadj.solvers.backends.facts.Identity.slow]): qpsolvers' adapter
builds a new ``jaxopt.OSQP`` on every call, so JAX traces and compiles its solve loop again every
step, seconds where the natively jitted call takes milliseconds (its answers agree with ``exact``
at ``high``). At ``default`` it keeps jaxopt's tol = 1e-3 and fails the checks at step 0 (4.4e-4
outside the box), as OSQP does at its defaults. See docs/solvers/.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from statadj.qp.problem import BoundQP
from statadj.solvers.backends.base import (
    AdapterStarts,
    Backend,
    Identity,
    NativeSolver,
    Options,
    Starts,
    declare,
    jax_float64,
)

__all__ = ["BACKEND", "JaxoptOSQPNative", "TRACES"]

#: How many times JAX traced the native adapter's solve, per settings (one trace per shape n).
TRACES: Counter = Counter()
_JITTED: dict = {}


def _jitted(settings: tuple):
    """(the jitted warm-started BoxOSQP run, its initial KKTSolution builder) for ``settings``."""
    pair = _JITTED.get(settings)
    if pair is None:
        import jax
        import jax.numpy as jnp
        from jaxopt import BoxOSQP

        solver = BoxOSQP(**dict(settings))

        def run(W, z, lower, upper, init):
            TRACES[settings] += 1  # Python runs here only while JAX traces
            eye = jnp.eye(z.shape[0])
            return solver.run(init, params_obj=(W, z), params_eq=eye, params_ineq=(lower, upper))

        def start(W, z, lower, upper):
            eye = jnp.eye(z.shape[0])
            return solver.init_params(None, (W, z), eye, (lower, upper))

        pair = _JITTED[settings] = (jax.jit(run), jax.jit(start))
    return pair


class JaxoptOSQPNative(NativeSolver):
    """``jaxopt.BoxOSQP`` jitted once per shape, warm-started (settings: ``BoxOSQP``'s)."""

    _init = None  # the previous step's KKTSolution: the warm start

    def _import(self) -> None:
        import jax

        self._jax = jax

    def _setup(self, qp: BoundQP):
        self._run, self._start = _jitted(tuple(sorted(self.settings.items())))
        return self._run

    def _update_weight(self, qp: BoundQP) -> bool:
        return True  # nothing kept: the new W goes to the next call, as z and the bounds do

    def _update(self, qp: BoundQP) -> None:
        """Nothing to update: the data go to each call."""

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        init = self._init if self._x is not None else None
        if init is None:
            init = self._start(qp.W, qp.z, qp.lower, qp.upper)
        params, state = self._jax.block_until_ready(self._run(qp.W, qp.z, qp.lower, qp.upper, init))
        iterations = int(state.iter_num)
        if int(state.status) != 1:  # BoxOSQP.SOLVED
            self._init = None
            return (None, iterations, math.nan, None)
        self._init = params
        return (np.asarray(params.primal[0]), iterations, math.nan, None)


BACKEND = declare(
    Backend(
        "jaxopt_osqp",
        Identity(
            package="jaxopt",
            prepare=jax_float64,
            native=JaxoptOSQPNative,
            native_what="jaxopt.BoxOSQP (A = I) jitted once per shape, float64, warm-started from "
            "the previous KKT solution, each call blocked until ready (the first call of a shape "
            "compiles: seconds)",
            slow="through qpsolvers JAX compiles a new jaxopt.OSQP on every call (seconds a call); "
            "the native adapter compiles once per shape n (seconds on its first call)",
        ),
        Options(
            lambda eps: {"tol": eps},
            sparse=False,
        ),
        AdapterStarts(
            native=Starts(
                warm_primal=True,
                warm_dual=True,
                updates="nothing (W, z and the box go to each call)",
                updates_weight=True,
            ),
        ),
    )
)
