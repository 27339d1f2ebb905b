"""How fast and how lean a verification run is: its wall time, traced memory and peak RSS.

The batched E47 against other solvers is a timing comparison, the benchmark's
(``python -m benchmarks peers``), not the library's.
"""

from __future__ import annotations

import sys
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from statadj.runs.batch import BatchResult

__all__ = ["Profile", "profile", "peak_rss"]


@dataclass(frozen=True)
class Profile:
    """Time and memory of a batched run (see
    [`statadj.verify.VerifyResult`][statadj.verify.run.VerifyResult])."""

    wall_time: float
    peak_traced: int
    max_rss: float
    repeatable: bool


def profile(run: Callable[..., BatchResult], progress: bool) -> tuple[BatchResult, Profile]:
    """``run(progress)`` timed, then ``run()`` again under ``tracemalloc`` (which slows the loop,
    so it is kept off the timed run); the first run's result and what both measured."""
    start = time.perf_counter()
    batch = run(progress)
    wall = time.perf_counter() - start
    max_rss = peak_rss()
    tracemalloc.start()
    again = run()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    repeatable = bool(np.array_equal(again.summary.final_theta, batch.summary.final_theta))
    return batch, Profile(wall, peak, max_rss, repeatable)


def peak_rss() -> float:
    """This process's peak resident set size, bytes, from getrusage; NaN where there is none.

    ``resource`` is POSIX-only, so it is imported here, not when the CLI starts (Windows).
    """
    try:
        import resource
    except ImportError:
        return float("nan")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return float(peak if sys.platform == "darwin" else peak * 1024)  # bytes on macOS, else KiB
