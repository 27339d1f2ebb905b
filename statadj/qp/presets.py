"""Accuracy presets: one name per accuracy level, applied uniformly to every solver.

A preset names one absolute tolerance ε, following qpbenchmark's settings table (``default``,
``high_accuracy`` 1e-9, ``mid_accuracy`` 1e-6, ``low_accuracy`` 1e-3): each backend's own options
for it are in its row of the backend table (:func:`statadj.solvers.backends.backend_options`),
E47's tol is ε, and ``default`` leaves every solver at its own defaults. The same ε is what every
answer is then validated against (:mod:`statadj.qp.check`); ``default`` is validated against
:data:`DEFAULT_ACCEPTANCE`.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from statadj.exceptions import InputError

__all__ = ["PRESETS", "DEFAULT_ACCEPTANCE", "check_preset", "acceptance"]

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
    """The ε that answers solved at ``preset`` must meet (see :mod:`statadj.qp.check`)."""
    eps = PRESETS[check_preset(preset)]
    return DEFAULT_ACCEPTANCE if eps is None else eps
