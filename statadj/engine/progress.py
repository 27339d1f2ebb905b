"""A progress line with an ETA on stderr, for long runs (verify, large batches, sweeps)."""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """Reports ``done / total`` units, the elapsed time and an ETA on stderr.

    On a terminal the line is redrawn in place (at most 10 times a second); elsewhere (a log, a
    pipe) a line is written at each tenth of the way. Disabled, it does nothing.
    """

    def __init__(self, total: int, unit: str, *, enabled: bool = True, label: str = "statadj"):
        self.total = max(int(total), 1)
        self.unit = unit
        self.enabled = enabled
        self.label = label
        self.done = 0
        self._start = time.perf_counter()
        self._last = 0.0
        self._tty = sys.stderr.isatty()
        self._tenth = 0

    def update(self, units: int) -> None:
        """Count ``units`` more done."""
        if not self.enabled:
            return
        self.done += units
        now = time.perf_counter()
        tenth = 10 * self.done // self.total
        if (self._tty and now - self._last >= 0.1) or (not self._tty and tenth > self._tenth):
            self._last, self._tenth = now, tenth
            self._write(now)

    def close(self) -> None:
        """End the line (on a terminal)."""
        if self.enabled and self._tty:
            self._write(time.perf_counter())
            sys.stderr.write("\n")
            sys.stderr.flush()

    def _write(self, now: float) -> None:
        elapsed = now - self._start
        fraction = self.done / self.total
        eta = elapsed * (1 - fraction) / fraction if fraction > 0 else float("nan")
        line = (
            f"{self.label}: {100 * fraction:5.1f}% ({self.done:,}/{self.total:,} {self.unit}), "
            f"{elapsed:.1f} s elapsed, ETA {eta:.1f} s"
        )
        sys.stderr.write(("\r" + line) if self._tty else (line + "\n"))
        sys.stderr.flush()
