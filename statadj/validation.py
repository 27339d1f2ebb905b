"""Argument checks shared by the public entry points; each raises
[`InputError`][statadj.exceptions.InputError]."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from statadj.exceptions import InputError

__all__ = [
    "positive",
    "vector",
    "within",
    "flag",
    "one_of",
    "count",
    "kappa_h",
    "MOST_STEPS",
    "steps_for",
    "RunLength",
    "run_length",
    "robot_or_mdpr",
    "states",
    "per_row",
]


def positive(name: str, value: object) -> float:
    """Return ``value`` as a float, or raise unless it is finite and > 0 (and not a bool)."""
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be a positive number, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a positive number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def _reals(name: str, value: object, expected: str) -> np.ndarray:
    """``value`` as a float64 array; InputError for complex values (a cast would drop their
    imaginary part, silently: issue 30), and ``expected`` for what is no array of numbers."""
    try:
        raw = np.asarray(value)
        complex_ = np.iscomplexobj(raw)
        arr = None if complex_ else np.array(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(expected) from None
    if complex_:
        raise InputError(
            f"{name} has complex values; allowed: real numbers (a cast would drop the imaginary "
            "part)"
        )
    return arr


def vector(name: str, value: object, n: int) -> np.ndarray:
    """Return ``value`` as a finite float64 array of shape (n,), or raise."""
    arr = _reals(name, value, f"{name} must be a sequence of {n} numbers, got {value!r}")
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


def flag(name: str, value: object) -> bool:
    """Return ``value`` if it is a bool; else raise (``"no"`` is not False)."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def one_of(name: str, value: object, allowed: tuple) -> object:
    """``value`` if it is one of ``allowed`` and of the same type (1 is not True, a numpy bool
    is a bool); else raise."""
    if isinstance(value, np.bool_):
        value = bool(value)
    if not any(type(value) is type(a) and value == a for a in allowed):
        names = [repr(a) for a in allowed]
        choices = ", ".join(names[:-1]) + " or " + names[-1] if len(names) > 1 else names[0]
        raise InputError(f"{name} must be {choices}, got {value!r}")
    return value


def count(name: str, value: object, minimum: int = 1) -> int:
    """Return ``value`` as an int, or raise unless it is an integer >= ``minimum`` (not a bool)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise InputError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def kappa_h(kappa: float, h: float) -> None:
    """Raise unless κh ≤ 1, which keeps an Euler step θ + h·η± inside the joint limits (Eq. 10)."""
    if kappa * h > 1.0:
        raise InputError(
            f"kappa * h = {kappa * h:.6g} must be <= 1: otherwise one step may cross a "
            "joint limit (Eq. 10)"
        )


#: The most steps [`steps_for`][statadj.validation.steps_for] counts: 2**53, beyond which a float64
#: no longer tells N from N + 1 (the engine's own, smaller limit is
#: statadj.engine.resources.MAX_STEPS).
MOST_STEPS = 2**53


def steps_for(duration: float, h: float, name: str = "duration") -> int:
    """Number of steps N with N h = duration; raises unless duration is a multiple of h.

    A ratio duration / h that overflows (``h = 5e-324``, ``duration = 1e308``) or exceeds
    [`MOST_STEPS`][statadj.validation.MOST_STEPS] is an
    [`InputError`][statadj.exceptions.InputError] too, never an ``OverflowError``.
    """
    ratio = duration / h
    if not ratio <= MOST_STEPS:  # also inf and NaN
        raise InputError(
            f"{name} = {duration!r} s is {ratio:.3g} steps of h = {h!r} s; allowed: a positive "
            "whole multiple of h, at most 2**53 steps"
        )
    n_steps = round(ratio)
    if n_steps < 1 or abs(n_steps * h - duration) > 1e-9 * max(1.0, duration):
        raise InputError(f"{name} = {duration} s must be a positive whole multiple of h = {h} s")
    return n_steps


class RunLength(NamedTuple):
    """A run's step h (s), its duration T (s) and its N steps, N h = T, checked by
    [`run_length`][statadj.validation.run_length]."""

    h: float
    duration: float
    n_steps: int


def run_length(h: object, duration: object, kappa: float, tau: float) -> RunLength:
    """``h`` > 0 with κh ≤ 1 ([`kappa_h`][statadj.validation.kappa_h]), and ``duration`` (None:
    τ, the ramp's) a positive whole multiple of it ([`steps_for`][statadj.validation.steps_for])."""
    h = positive("h", h)
    kappa_h(kappa, h)
    if duration is None:
        return RunLength(h, tau, steps_for(tau, h, "tau (the duration by default)"))
    duration = positive("duration", duration)
    return RunLength(h, duration, steps_for(duration, h))


def robot_or_mdpr(robot: object):
    """``robot``, or a new MDPR when it is None; raise unless it is a
    [`Robot`][statadj.model.robot.Robot] whose position limits are sound
    ([`check_limits`][statadj.model.robot.Robot.check_limits])."""
    from statadj.model.robot import MDPR, Robot

    if robot is None:
        return MDPR()
    if not isinstance(robot, Robot):
        raise InputError(f"robot must be a statadj.Robot (or None for the MDPR), got {robot!r}")
    robot.check_limits()
    return robot


def states(name: str, value: object, robot) -> np.ndarray:
    """``value``, shape (n,) or (m, n), as a finite float64 (m, n) array inside the joint limits.

    Errors name the entry; for a batch (m, n) they name the row too.
    """
    n = robot.n
    if np.ndim(value) != 2:
        arr = vector(name, value, n)
        within(name, arr, robot.theta_lo, robot.theta_hi, " rad")
        return arr[None, :]
    arr = _reals(name, value, f"{name} must be an (m, {n}) array of numbers, got {value!r}")
    if arr.shape[1] != n or arr.shape[0] < 1:
        raise InputError(f"{name} must have shape (m, {n}) with m >= 1, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        p, i = (int(v) for v in np.argwhere(bad)[0])
        raise InputError(
            f"{name}: row {p} is invalid: {name}[{p}, {i}] = {arr[p, i]} is not finite"
        )
    out = (arr < robot.theta_lo) | (arr > robot.theta_hi)
    if out.any():
        p, i = (int(v) for v in np.argwhere(out)[0])
        raise InputError(
            f"{name}: row {p} is invalid: {name}[{p}, {i}] = {arr[p, i]!r} rad is outside its "
            f"limits [{robot.theta_lo[i]:.6g}, {robot.theta_hi[i]:.6g}] rad"
        )
    return arr


def per_row(name: str, value: object, m: int) -> np.ndarray:
    """``value`` (a number or shape (m,)) as a float64 (m,) array of finite numbers > 0."""
    if np.ndim(value) == 0:
        return np.full(m, positive(name, value))
    arr = _reals(name, value, f"{name} must be a number or an array of {m} numbers, got {value!r}")
    if arr.shape != (m,):
        raise InputError(
            f"{name} must be a number or have shape ({m},), one per row, got shape {arr.shape}"
        )
    bad = ~(np.isfinite(arr) & (arr > 0))
    if bad.any():
        p = int(np.flatnonzero(bad)[0])
        raise InputError(
            f"{name}: row {p} is invalid: {name}[{p}] = {arr[p]} must be finite and > 0"
        )
    return arr
