"""Resource guards: refuse, before allocating, a run of absurdly many steps or too big to fit.

What a process may allocate is the least of the machine's available memory (``MemAvailable``),
its address-space limit (``ulimit -v``, ``RLIMIT_AS``) less the address space it uses, its data
limit (``ulimit -d``, ``RLIMIT_DATA``: on Linux every private writable mapping, numpy's arrays
too) less the data it uses, and its cgroup's memory limit (v2 ``memory.max``, v1
``memory.limit_in_bytes``) less the cgroup's usage:
[`available_memory`][statadj.engine.resources.available_memory]. A guard refuses a job needing more
than [`memory_share`][statadj.engine.resources.memory_share] of it.
[`check_environment`][statadj.engine.resources.check_environment] refuses, before any run, a share
or a limit that no run could fit in: an error of the environment, not of a run.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from statadj.exceptions import InputError

__all__ = [
    "guard",
    "fits",
    "run_bytes",
    "available_memory",
    "memory_share",
    "check_environment",
    "MIN_RUN_MEMORY",
    "MEMORY_SHARE",
    "MEMORY_SHARE_ENV",
    "MAX_STEPS",
]

#: The environment variable that sets the share, a number in (0, 1] (default 0.5).
MEMORY_SHARE_ENV = "STATADJ_MEMORY_SHARE"
#: Largest share of the available memory one run may take; None: ``$STATADJ_MEMORY_SHARE``, read
#: (and checked) when a guard is used, or 0.5 when it is not set.
MEMORY_SHARE: float | None = None
#: The least memory a run may be given (share × available): 16 MiB, which the smallest run of
#: statadj, one row of the paper's 1000 steps recorded (0.2 MiB) with its solver's work, fits in.
MIN_RUN_MEMORY = 16 * 2**20
#: Most steps one row may take (10⁷: a day of control at h = 10 ms); more means h ≪ duration.
MAX_STEPS = 10_000_000


def memory_share() -> float:
    """The share of the available memory one run may take:
    [`MEMORY_SHARE`][statadj.engine.resources.MEMORY_SHARE] if set, else ``$STATADJ_MEMORY_SHARE``,
    else 0.5. Raises [`InputError`][statadj.exceptions.InputError] unless it is in (0, 1]."""
    if MEMORY_SHARE is not None:
        value, where = MEMORY_SHARE, "statadj.engine.resources.MEMORY_SHARE"
    else:
        value = os.environ.get(MEMORY_SHARE_ENV)
        if value is None:
            return 0.5
        where = MEMORY_SHARE_ENV
    try:
        share = float(value)
    except (TypeError, ValueError):
        share = math.nan
    if not 0 < share <= 1:  # also NaN
        raise InputError(
            f"{where} = {value!r} is not allowed: it must be a number in (0, 1], the share of "
            "the available memory one run may take (default 0.5)"
        )
    return share


def available_memory(root: str | Path = "/") -> int | None:
    """Bytes this process may still allocate, or None if unknown (module doc).

    ``root`` is where ``proc/`` and ``sys/fs/cgroup/`` are looked for (tests pass a fake one).
    """
    root = Path(root)
    limits = [
        _mem_available(root),
        _address_space_left(root),
        _data_left(root),
        *_cgroup_left(root),
    ]
    known = [v for v in limits if v is not None]
    return max(0, min(known)) if known else None


def _read(path: Path) -> str | None:
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError):
        return None


def _field_kib(text: str | None, name: str) -> int | None:
    """The ``name: N kB`` line of a ``/proc`` file, in bytes."""
    for line in (text or "").splitlines():
        if line.startswith(name + ":"):
            try:
                return int(line.split()[1]) * 1024
            except (IndexError, ValueError):
                return None
    return None


def _number(path: Path) -> int | None:
    """The integer a cgroup file holds (None for ``max``, a missing or a garbled file)."""
    text = _read(path)
    try:
        return int(text.strip()) if text is not None else None
    except ValueError:
        return None


def _mem_available(root: Path) -> int | None:
    found = _field_kib(_read(root / "proc/meminfo"), "MemAvailable")
    if found is not None or root != Path("/"):
        return found
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def _rlimit(name: str) -> int | None:
    """The soft limit ``resource.<name>`` in bytes, None when unlimited or unknown."""
    try:
        import resource
    except ImportError:  # Windows
        return None
    soft = resource.getrlimit(getattr(resource, name))[0]
    return None if soft == resource.RLIM_INFINITY or soft < 0 else soft


def _rlimit_as() -> int | None:
    """The soft ``RLIMIT_AS`` in bytes, None when unlimited or unknown."""
    return _rlimit("RLIMIT_AS")


def _address_space_left(root: Path) -> int | None:
    """``RLIMIT_AS`` less the address space in use (``VmSize``)."""
    limit = _rlimit_as()
    if limit is None:
        return None
    return limit - (_field_kib(_read(root / "proc/self/status"), "VmSize") or 0)


def _data_left(root: Path) -> int | None:
    """``RLIMIT_DATA`` (``ulimit -d``) less the data in use (``VmData``: Linux counts every
    private writable mapping against it, so a large array fails there first)."""
    limit = _rlimit("RLIMIT_DATA")
    if limit is None:
        return None
    return limit - (_field_kib(_read(root / "proc/self/status"), "VmData") or 0)


def _cgroup_left(root: Path) -> list[int]:
    """Limit less usage of this process's cgroup and each of its ancestors (v2, else v1)."""
    base = root / "sys/fs/cgroup"
    left = []
    for line in (_read(root / "proc/self/cgroup") or "0::/").splitlines():
        number, _, rest = line.partition(":")
        controllers, _, path = rest.partition(":")
        if number == "0":  # v2: memory.max and memory.current in the unified hierarchy
            folders, files = _ancestors(base, path), ("memory.max", "memory.current")
        elif "memory" in controllers.split(","):  # v1: the memory controller's own hierarchy
            folders = _ancestors(base / "memory", path)
            files = ("memory.limit_in_bytes", "memory.usage_in_bytes")
        else:
            continue
        for folder in folders:
            limit, usage = _number(folder / files[0]), _number(folder / files[1])
            if limit is not None:
                left.append(limit - (usage or 0))
    return left


def _ancestors(base: Path, path: str) -> list[Path]:
    """``base/path`` and every folder above it up to ``base`` (a namespaced ``/`` is base)."""
    parts = [p for p in path.strip().split("/") if p and p != ".."]
    return [base.joinpath(*parts[:k]) for k in range(len(parts), -1, -1)]


def fits(need: float, what: str, hint: str) -> None:
    """Raise [`InputError`][statadj.exceptions.InputError] if ``what`` (a phrase: "this run of …")
    needing ``need`` bytes takes more than [`memory_share`][statadj.engine.resources.memory_share]
    of [`available_memory`][statadj.engine.resources.available_memory]; ``hint`` says what to change
    ("use fewer rows")."""
    share = memory_share()
    avail = available_memory()
    if avail is not None and need > share * avail:
        raise InputError(
            f"{what} needs {need / 2**30:.3g} GiB, more than {share * 100:.3g}% of the "
            f"{avail / 2**30:.3g} GiB this process may allocate: {hint} (or raise "
            f"{MEMORY_SHARE_ENV}, at most 1)"
        )


def check_environment() -> None:
    """Refuse, before any run, an environment in which no run can be made: a malformed share
    ([`memory_share`][statadj.engine.resources.memory_share]), or a share of the memory this process
    may allocate (a limit such as ``ulimit -v`` or ``-d`` included) under
    [`MIN_RUN_MEMORY`][statadj.engine.resources.MIN_RUN_MEMORY].

    Raises [`InputError`][statadj.exceptions.InputError] in one line saying which and what is
    allowed; a benchmark calls it before its matrix, so that such a setting is never recorded as
    every solver's failure.
    """
    share = memory_share()
    avail = available_memory()
    if avail is not None and share * avail < MIN_RUN_MEMORY:
        raise InputError(
            f"this process may take {share * avail / 2**20:.3g} MiB ({share:.3g} of the "
            f"{avail / 2**20:.4g} MiB it may allocate), less than the {MIN_RUN_MEMORY // 2**20} "
            f"MiB any run needs: raise {MEMORY_SHARE_ENV} (at most 1) or the memory limits "
            "(ulimit -v, -d; the cgroup's)"
        )


def run_bytes(m: int, n: int, longest: int, record: bool, *, qp_rows: int = 0) -> int:
    """Bytes a run of m rows of n joints and ``longest`` steps allocates (record: every step;
    ``qp_rows``: rows of n numbers per step for its QPs, 1 for z and n more for a W per step)."""
    need = 8 * m * n * 24  # per-row state, buffers and summary
    if record:
        # θ, θ̇, lower, upper, iterations, and the QPs' rows
        need += 8 * m * (longest + 1) * ((4 + qp_rows) * n + 1)
    return need


def guard(m: int, n: int, n_steps: np.ndarray, h: float, record: bool, *, qp_rows: int = 0) -> None:
    """Refuse, before allocating, a run with absurdly many steps or one that would not fit
    (``qp_rows``: the rows of n numbers it records per step for its QPs, as
    [`run_bytes`][statadj.engine.resources.run_bytes]).

    Raises [`InputError`][statadj.exceptions.InputError] saying how much it needs and what to
    change.
    """
    longest = int(n_steps.max())
    if longest > MAX_STEPS:
        raise InputError(
            f"h = {h!r} s makes {longest:.3g} steps per run, more than the {MAX_STEPS:.0e} allowed "
            "(statadj.engine.resources.MAX_STEPS): use a larger h or a shorter duration"
        )
    hint = 'keep="summary", ' if record else ""
    fits(
        run_bytes(m, n, longest, record, qp_rows=qp_rows),
        f"this run of {m} row(s) x {longest} steps",
        f"use {hint}fewer rows or a larger h",
    )
