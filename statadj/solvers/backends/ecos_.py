"""ECOS, through qpsolvers only: qpsolvers hands it the QP as a second-order cone program, the box
as G x ≤ h rows (no native adapter, no warm start). The presets only ever tighten ECOS's gap
tolerances from its own defaults. See docs/solvers/.
"""

from __future__ import annotations

import math

from statadj.solvers.backends.base import (
    Backend,
    Clocks,
    Identity,
    Options,
    declare,
)

__all__ = ["BACKEND", "ECOS_DEFAULT_GAP"]

#: ECOS's own defaults for abstol and reltol: the preset may tighten them, never loosen them.
ECOS_DEFAULT_GAP = 1e-8


def _ecos(eps: float) -> dict:
    gap = min(eps, ECOS_DEFAULT_GAP)
    return {"feastol": eps, "abstol": gap, "reltol": gap}


def _ecos_clock(extras: dict) -> float:
    timing = extras.get("timing") if isinstance(extras, dict) else None
    return math.nan if timing is None else float(timing["runtime"])


BACKEND = declare(
    Backend(
        "ecos",
        Identity(),
        Options(
            _ecos,
            sparse=False,
        ),
        clocks=Clocks(
            own="info timing runtime (setup + solve)",
            qpsolvers=_ecos_clock,
        ),
    )
)
