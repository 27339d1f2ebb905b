"""qpax (JAX, a differentiable primal–dual interior point): through qpsolvers and natively.

qpsolvers turns the box into G x ≤ h for it. Double precision: qpax runs in float32 unless JAX is
switched to float64, so this module's ``prepare`` step is `jax_float64` (run when
an adapter is built; see there why not at import). Options per preset as qpbenchmark maps them:
``solver_tol`` = ε. No own clock.

The native adapter ``qpax.native`` hands the box to ``qpax.solve_qp`` as G = [I; −I],
h = [upper; −lower] inside one ``jax.jit`` per settings, so JAX traces and compiles it once per
shape n (the first call of a shape pays that: seconds) and every later call runs the compiled
function; each call blocks until the answer is ready, so its time is the whole solve. qpax keeps
no model and takes no warm start: every call starts from its own initial point. The box
multipliers are z[:n] − z[n:]. At ``high`` (``solver_tol`` = 1e-9) qpax reported no
convergence on 6-variable box QPs here (nor at 1e-8, with 30 or 100 iterations), so its runs
fail there, natively as through qpsolvers; at ``mid`` (1e-6) it converges (``solver_tol`` =
1e-7 took 7 iterations).

Slow through qpsolvers ([`slow`][statadj.solvers.backends.facts.Identity.slow]): qpsolvers' adapter
calls ``qpax.solve_qp`` unjitted, so JAX traces the solve again on every call, seconds where the
natively jitted call takes milliseconds. See docs/solvers/.
"""

from __future__ import annotations

import math
from collections import Counter
from functools import partial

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

__all__ = ["BACKEND", "QpaxNative", "TRACES"]

#: How many times JAX traced the native adapter's solve, per settings (one trace per shape n):
#: the count a test reads to see that a call after the first runs the compiled function.
TRACES: Counter = Counter()
_JITTED: dict = {}


def _jitted(settings: tuple):
    """The jitted box solve for ``settings`` (sorted (name, value) pairs), built once."""
    fn = _JITTED.get(settings)
    if fn is None:
        import jax
        import jax.numpy as jnp
        import qpax

        options = dict(settings)

        def solve(W, z, lower, upper):
            TRACES[settings] += 1  # Python runs here only while JAX traces
            n = z.shape[0]
            eye = jnp.eye(n)
            G, h = jnp.vstack((eye, -eye)), jnp.concatenate((upper, -lower))
            return qpax.solve_qp(W, z, jnp.zeros((0, n)), jnp.zeros(0), G, h, **options)

        fn = _JITTED[settings] = jax.jit(solve)
    return fn


def _box(n: int, z) -> np.ndarray:
    """The box multipliers of the rows G = [I; −I]: z[:n] − z[n:]."""
    z = np.asarray(z)
    return z[:n] - z[n:]


class QpaxNative(NativeSolver):
    """``qpax.solve_qp`` jitted once per shape (settings: its keyword options)."""

    def _import(self) -> None:
        import jax

        self._jax = jax

    def _setup(self, qp: BoundQP):
        return _jitted(tuple(sorted(self.settings.items())))

    def _update_weight(self, qp: BoundQP) -> bool:
        return True  # nothing kept: the new W goes to the next call, as z and the bounds do

    def _update(self, qp: BoundQP) -> None:
        """Nothing to update: the data go to each call."""

    def _solve(self, qp: BoundQP, fresh: bool) -> tuple:
        x, _, z, _, converged, iterations = self._jax.block_until_ready(
            self._model(qp.W, qp.z, qp.lower, qp.upper)
        )
        iterations = int(iterations)  # one scalar at a time: cheaper than jax.device_get
        if not bool(converged):
            return (None, iterations, math.nan, None)
        # z (a JAX array, immutable) is turned into box multipliers only when they are read.
        return (np.asarray(x), iterations, math.nan, partial(_box, qp.n, z))


BACKEND = declare(
    Backend(
        "qpax",
        Identity(
            prepare=jax_float64,
            native=QpaxNative,
            native_what="qpax.solve_qp jitted once per shape (the box as G = [I; -I]), float64, "
            "each call blocked until ready (the first call of a shape compiles: seconds)",
            slow="through qpsolvers JAX traces its solve again on every call (seconds a call); the "
            "native adapter compiles once per shape n (seconds on its first call)",
        ),
        Options(
            lambda eps: {"solver_tol": eps},
            sparse=False,
        ),
        AdapterStarts(
            # qpsolvers' qpax adapter ignores initvals
            native=Starts(
                updates="nothing (W, z and the box go to each call)",
                persistent=False,
                updates_weight=True,
            ),
        ),
    )
)
