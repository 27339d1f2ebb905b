"""Argument checks shared by the public entry points; each raises :class:`InputError`."""

from __future__ import annotations

import math

import numpy as np

from statadj.exceptions import InputError


def positive(name: str, value: object) -> float:
    """Return ``value`` as a float, or raise unless it is finite and > 0."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a positive number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def vector(name: str, value: object, n: int) -> np.ndarray:
    """Return ``value`` as a finite float64 array of shape (n,), or raise."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of {n} numbers, got {value!r}") from None
    if arr.shape != (n,):
        raise InputError(f"{name} must have shape ({n},), got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"{name}[{i}] must be finite, got {arr[i]}")
    return arr


def within(name: str, value: np.ndarray, lo: np.ndarray, hi: np.ndarray, unit: str = "") -> None:
    """Raise unless ``lo <= value <= hi`` elementwise, naming the first offending entry."""
    bad = (value < lo) | (value > hi)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(
            f"{name}[{i}] = {value[i]:.6g}{unit} is outside its limits "
            f"[{lo[i]:.6g}, {hi[i]:.6g}]{unit}"
        )
