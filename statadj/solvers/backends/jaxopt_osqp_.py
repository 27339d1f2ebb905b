"""jaxopt's OSQP (JAX), through qpsolvers only.

qpsolvers hands it the box as G x ≤ h (``jaxopt.OSQP``'s ``params_ineq``), P dense (it converts
P with ``jnp.array``, which a sparse matrix fails). Double precision: jaxopt runs in float32
unless JAX is switched to float64 (in float32 it answered 4.4e-4 outside the box at step 0 at
every preset), so this module's ``prepare`` step is :func:`~.base.jax_float64` (run when an
adapter is built; see there why not at import). Options per preset as qpbenchmark maps them:
``tol`` = ε (its default is 1e-3, which the ``default`` preset keeps). No native adapter and no
warm start: qpsolvers' adapter builds a new ``jaxopt.OSQP`` each call and ignores initvals. No
own clock.

Not in the benchmark's default matrix (:attr:`~.base.Backend.bench`): qpsolvers' adapter builds a
new ``jaxopt.OSQP`` on every call, so JAX compiles its solve loop again every step; on this
machine (2 cores) one such XLA compile took over 3 minutes, and Situation 2 at ``high`` did not
finish its first steps in 600 s. See README, *Solvers*.
"""

from __future__ import annotations

from statadj.solvers.backends.base import Backend, declare, jax_float64

__all__ = ["BACKEND"]

BACKEND = declare(
    Backend(
        "jaxopt_osqp",
        package="jaxopt",
        qpsolvers_warm=False,
        sparse=False,
        tolerance=lambda eps: {"tol": eps},
        prepare=jax_float64,
        bench="recompiled by JAX on every call through qpsolvers (a new jaxopt.OSQP each step: "
        "one XLA compile took over 3 min on 2 cores), so a run takes hours; name it with --solvers",
    )
)
