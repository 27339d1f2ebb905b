"""Resource guards: refuse, before allocating, a run of absurdly many steps or too big to fit."""

from __future__ import annotations

import os

import numpy as np

from statadj.exceptions import InputError

__all__ = ["guard", "available_memory", "MEMORY_SHARE", "MAX_STEPS"]

#: Largest share of the available memory one run may take (env ``STATADJ_MEMORY_SHARE``).
MEMORY_SHARE = float(os.environ.get("STATADJ_MEMORY_SHARE", "0.5"))
#: Most steps one row may take (10⁷: a day of control at h = 10 ms); more means h ≪ duration.
MAX_STEPS = 10_000_000


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (Linux: MemAvailable), or None if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def guard(m: int, n: int, n_steps: np.ndarray, h: float, record: bool) -> None:
    """Refuse, before allocating, a run with absurdly many steps or one that would not fit.

    Raises :class:`InputError` saying how much it needs and what to change.
    """
    longest = int(n_steps.max())
    if longest > MAX_STEPS:
        raise InputError(
            f"h = {h!r} s makes {longest:.3g} steps per run, more than the {MAX_STEPS:.0e} allowed "
            "(statadj.engine.resources.MAX_STEPS): use a larger h or a shorter duration"
        )
    need = 8 * m * n * 24  # per-row state, buffers and summary
    if record:
        need += 8 * m * (longest + 1) * (4 * n + 1)  # θ, θ̇, lower, upper, iterations
    avail = available_memory()
    if avail is not None and need > MEMORY_SHARE * avail:
        hint = 'keep="summary", ' if record else ""
        raise InputError(
            f"this run of {m} row(s) x {longest} steps needs {need / 2**30:.3g} GiB, more than "
            f"{MEMORY_SHARE:.0%} of the {avail / 2**30:.3g} GiB available: use {hint}fewer rows or "
            "a larger h (or raise statadj.engine.resources.MEMORY_SHARE)"
        )
