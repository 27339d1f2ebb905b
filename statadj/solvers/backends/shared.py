"""Option builders, readers and data helpers shared by several backend modules.

Re-exported by [`statadj.solvers.backends.base`][statadj.solvers.backends.base], which a backend
module imports (and which imports nothing of statadj's backends): tolerance options in OSQP's and
ProxQP's names, readers of qpsolvers' ``Solution.extras``, JAX's float64 switch, the finite-bound
pattern of a model with one row per bound and the values of a new W on a sparse model's fixed
pattern.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from statadj.qp.problem import BoundQP

__all__ = [
    "csc_entries",
    "dict_keys",
    "eps_abs_rel",
    "finite_rows",
    "info_attr",
    "jax_float64",
    "pattern_values",
    "with_gap",
]


def eps_abs_rel(eps: float) -> dict:
    """OSQP-style absolute tolerance ε and zero relative tolerance."""
    return {"eps_abs": eps, "eps_rel": 0.0}


def with_gap(eps: float) -> dict:
    """ProxQP/PIQP: ``eps_abs_rel`` and the gap tolerances, which act only with
    ``check_duality_gap`` on (qpbenchmark sets it too)."""
    return {
        **eps_abs_rel(eps),
        "eps_duality_gap_abs": eps,
        "eps_duality_gap_rel": 0.0,
        "check_duality_gap": True,
    }


def info_attr(*names: str, scale: float = 1.0) -> Callable[[dict], float]:
    """A reader of ``extras["info"].<name> + …`` (times in units of ``scale`` s)."""

    def read(extras: dict) -> float:
        info = extras.get("info") if isinstance(extras, dict) else None
        if info is None:
            return math.nan
        return scale * sum(float(getattr(info, n)) for n in names)

    return read


def dict_keys(*names: str, scale: float = 1.0) -> Callable[[dict], float]:
    """A reader of ``extras[<name>] + …`` (times in units of ``scale`` s)."""

    def read(extras: dict) -> float:
        if not isinstance(extras, dict) or not all(n in extras for n in names):
            return math.nan
        return scale * sum(float(extras[n]) for n in names)

    return read


def jax_float64() -> None:
    """Switch JAX to double precision (``jax_enable_x64``), process-wide.

    The JAX backends (``jaxopt_osqp``, ``qpax``) run in float32 by default, which cannot reach
    even the ``default`` acceptance of 1e-6 (jaxopt's OSQP answered 4.4e-4 outside the box at
    step 0 that way). Their modules call this as their ``prepare`` step, when one of their
    adapters is built (not at ``import statadj``: it changes every later JAX computation of the
    process, as the benchmark's batched jaxopt peer, ``benchmarks/peers.py``, also does).
    """
    import jax

    jax.config.update("jax_enable_x64", True)


def finite_rows(qp: BoundQP) -> tuple[bytes, bytes]:
    """The finite-bound pattern (upper, lower) of ``qp``: the structure of a row-per-bound model."""
    return np.isfinite(qp.upper).tobytes(), np.isfinite(qp.lower).tobytes()


def csc_entries(P) -> tuple[np.ndarray, np.ndarray]:
    """The (rows, cols) of a scipy CSC matrix's stored entries, in its storage order."""
    return P.indices.copy(), np.repeat(np.arange(P.shape[1]), np.diff(P.indptr))


def pattern_values(W: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray | None:
    """W's entries at the (rows, cols) of an upper-triangular model's P
    ([`csc_entries`][statadj.solvers.backends.shared.csc_entries]), in its order; None when W has a
    nonzero in its upper triangle outside them, which the model's fixed pattern cannot take (the
    model is then set up again)."""
    values = W[rows, cols]
    return values if np.count_nonzero(np.triu(W)) == np.count_nonzero(values) else None
