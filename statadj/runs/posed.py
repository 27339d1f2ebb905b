"""The QPs a run posed, as it handed them to its solver:
[`PosedQPs`][statadj.runs.posed.PosedQPs].

``simulate(..., record_qps=True)`` and ``simulate_task(..., record_qps=True)`` keep this record on
their trajectory's ``qps``: the W, z and bounds of every step's QP (Eq. 11), bit for bit the arrays
the solver was handed (the solver loop's [`BoundQP`][statadj.qp.problem.BoundQP], or what the
compiled engine's E47 kernel solved). A W that does not change from step to step (the identity, a
constant W) is stored once, not N times.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from statadj.exceptions import InputError
from statadj.qp.problem import BoundQP

__all__ = ["PosedQPs"]


@dataclass(frozen=True)
class PosedQPs:
    """The N QPs of a run of n joints, in step order: minimize ½ xᵀW_k x + z_kᵀx on the box of
    step k (Eqs. 11, 10 and 14).

    Attributes
    ----------
    W : ndarray, shape (n, n) or (N, n, n)
        One W shared by every step (the identity or a constant W), or W_k per step (W(θ), M(θ),
        the task-space W(θ) = JᵀJ + μI).
    z : ndarray, shape (N, n)
        z_k of each step (z = λW(θ_k − θd) for the joint-space scheme).
    lower, upper : ndarray, shape (N, n)
        The box of each step, rad/s: the trajectory's own ``lower`` and ``upper`` (not copies).

    Indexing gives step k's [`BoundQP`][statadj.qp.problem.BoundQP] (views into these arrays);
    with a shared W every step's QP carries the same W object, as the run handed it, so that an
    adapter that sets up once per W object does so once on a replay too.
    """

    W: np.ndarray
    z: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        N, n = np.shape(self.z) if np.ndim(self.z) == 2 else (-1, -1)
        shapes = {np.shape(self.lower), np.shape(self.upper)}
        if N < 0 or shapes != {(N, n)} or np.shape(self.W) not in ((n, n), (N, n, n)):
            raise InputError(
                "PosedQPs needs z, lower, upper of shape (N, n) and W of shape (n, n) or "
                f"(N, n, n), got W {np.shape(self.W)}, z {np.shape(self.z)}, lower "
                f"{np.shape(self.lower)}, upper {np.shape(self.upper)}"
            )

    @property
    def shared(self) -> bool:
        """True when one W serves every step (``W`` of shape (n, n))."""
        return self.W.ndim == 2

    def W_at(self, k: int) -> np.ndarray:
        """W of step k, shape (n, n): the shared W itself, or W_k."""
        return self.W if self.shared else self.W[k]

    def __len__(self) -> int:
        return self.z.shape[0]

    def __getitem__(self, k: int) -> BoundQP:
        if not isinstance(k, (int, np.integer)) or isinstance(k, bool):
            raise InputError(f"a step index must be an integer, got {k!r}")
        N = len(self)
        if not -N <= k < N:
            raise InputError(f"step {k} is outside the run's {N} QPs")
        k = int(k) % N
        return BoundQP(self.W_at(k), self.z[k], self.lower[k], self.upper[k])

    def __iter__(self) -> Iterator[BoundQP]:
        return (self[k] for k in range(len(self)))


class QPKeeper:
    """Keeps each step's QP as a run's loop hands it to its solver, for a
    [`PosedQPs`][statadj.runs.posed.PosedQPs].

    Parameters
    ----------
    shared_W : ndarray, shape (n, n), or None
        The W every step's QP carries (kept once, as a copy), or None for a W per step.
    n_steps, n : int
        Steps of the run and joints.
    """

    def __init__(self, shared_W: np.ndarray | None, n_steps: int, n: int) -> None:
        self._shared = shared_W is not None
        self.W = np.array(shared_W, dtype=np.float64) if self._shared else np.empty((n_steps, n, n))
        self.z = np.empty((n_steps, n))

    def keep(self, k: int, qp: BoundQP) -> None:
        """Keep step k's QP (its z, and its W unless shared)."""
        self.z[k] = qp.z
        if not self._shared:
            self.W[k] = qp.W

    def posed(self, lower: np.ndarray, upper: np.ndarray) -> PosedQPs:
        """The record, with the run's own bounds (N, n)."""
        return PosedQPs(self.W, self.z, lower, upper)
