"""KVXOPT, a CVXOPT fork, through qpsolvers only (no native adapter: ``kvxopt.solvers.qp`` keeps
nothing between calls). qpsolvers hands it the box as G x ≤ h and forwards ``initvals`` as its
primal starting point. Options per preset: qpbenchmark sets ``feastol`` = ε; as for CVXOPT,
which stops on an absolute *or* a relative gap, ``abstol`` = ε and ``reltol`` = 0 are set too
(at its defaults it answered 8e-4 off on a 6-variable box QP). Own clock: none (qpsolvers keeps
its iteration count only). See docs/solvers/.
"""

from __future__ import annotations

from statadj.solvers.backends.base import (
    AdapterStarts,
    Backend,
    Identity,
    Options,
    Starts,
    declare,
)

__all__ = ["BACKEND"]

BACKEND = declare(
    Backend(
        "kvxopt",
        Identity(),
        Options(
            lambda eps: {"feastol": eps, "abstol": eps, "reltol": 0.0},
            sparse=False,
        ),
        AdapterStarts(
            qpsolvers=Starts(warm_primal=True),
        ),
    )
)
