"""Accuracy presets: one name per accuracy level, applied uniformly to every solver.

A preset sets each backend's own tolerance options to one absolute tolerance ε with zero relative
tolerance, following qpbenchmark's settings table (``default``, ``high_accuracy`` 1e-9,
``mid_accuracy`` 1e-6, ``low_accuracy`` 1e-3), and sets E47's tol to ε. ``default`` leaves every
solver at its own defaults. The same ε is what every answer is then validated against
(:mod:`statadj.check`); ``default`` is validated against :data:`DEFAULT_ACCEPTANCE`.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from statadj.exceptions import InputError

__all__ = ["PRESETS", "DEFAULT_ACCEPTANCE", "check_preset", "acceptance", "backend_options"]

#: Preset name → absolute tolerance ε it asks of the solver (None: the solver's own defaults);
#: read-only, as every solver shares it.
PRESETS: Mapping[str, float | None] = MappingProxyType(
    {"default": None, "high": 1e-9, "mid": 1e-6, "low": 1e-3}
)

#: The ε that answers at ``default`` are validated against: what the paper's runs need (a step
#: error of 1e-6 rad/s moves θ by 1e-8 rad per step), not what each solver's defaults promise.
DEFAULT_ACCEPTANCE = 1e-6


def check_preset(preset: object) -> str:
    """Return ``preset`` if it names a preset; else raise :class:`InputError` listing the names."""
    if not isinstance(preset, str) or preset not in PRESETS:
        raise InputError(f"unknown preset {preset!r}; allowed: {', '.join(PRESETS)}")
    return preset


def acceptance(preset: str) -> float:
    """The ε that answers solved at ``preset`` must meet (see :mod:`statadj.check`)."""
    eps = PRESETS[check_preset(preset)]
    return DEFAULT_ACCEPTANCE if eps is None else eps


def _eps_abs_rel(eps: float) -> dict[str, float]:
    return {"eps_abs": eps, "eps_rel": 0.0}


def _with_gap(eps: float) -> dict[str, float]:
    return {**_eps_abs_rel(eps), "eps_duality_gap_abs": eps, "eps_duality_gap_rel": 0.0}


#: Backend (as qpsolvers names it) → its option names for an absolute tolerance ε and zero relative
#: tolerance: qpbenchmark's table (``SolverSettings.set_eps_abs`` / ``set_eps_rel``). quadprog has
#: no tolerance to set. The native adapters use the same names: they are the backends' own.
_TOLERANCE_OPTIONS = {
    "clarabel": lambda eps: {"tol_feas": eps, "tol_gap_abs": eps, "tol_gap_rel": 0.0},
    # cvxopt and ecos stop on an absolute *or* a relative gap: both must be asked for ε (ecos
    # refuses a zero reltol, so it gets ε there too).
    "cvxopt": lambda eps: {"feastol": eps, "abstol": eps, "reltol": 0.0},
    "daqp": lambda eps: {"primal_tol": eps, "dual_tol": eps},
    "ecos": lambda eps: {"feastol": eps, "abstol": eps, "reltol": eps},
    "highs": lambda eps: {"primal_feasibility_tolerance": eps, "dual_feasibility_tolerance": eps},
    "osqp": _eps_abs_rel,
    "piqp": _with_gap,
    "proxqp": _with_gap,
    "qpalm": _eps_abs_rel,
    "quadprog": lambda eps: {},
    "scs": _eps_abs_rel,
}


def backend_options(backend: str, preset: str) -> dict[str, float]:
    """The options that apply ``preset`` to ``backend`` (a qpsolvers name); {} at ``default``.

    A backend statadj has no table for gets {} at every preset; its answers are still validated
    against the preset's tolerance.
    """
    eps = PRESETS[check_preset(preset)]
    if eps is None or backend not in _TOLERANCE_OPTIONS:
        return {}
    return _TOLERANCE_OPTIONS[backend](eps)
