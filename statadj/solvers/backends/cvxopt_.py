"""CVXOPT, through qpsolvers only: an interior-point cone solver (no native adapter: ``cvxopt.
solvers.qp`` keeps nothing between calls). qpsolvers hands it the box as G x ≤ h and forwards
``initvals`` as its primal starting point. See docs/solvers/.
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
        "cvxopt",
        Identity(),
        Options(
            # cvxopt stops on an absolute *or* a relative gap: both must be asked for ε.
            lambda eps: {"feastol": eps, "abstol": eps, "reltol": 0.0},
            sparse=False,
        ),
        AdapterStarts(
            qpsolvers=Starts(warm_primal=True),
        ),
    )
)
