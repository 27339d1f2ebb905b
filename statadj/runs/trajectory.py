"""The record of one adjustment run: states, velocities, bounds and per-step solver stats."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from statadj.atomic import atomic_write
from statadj.exceptions import InputError
from statadj.runs.posed import PosedQPs

__all__ = ["Trajectory"]


@dataclass(frozen=True)
class Trajectory:
    """One run of N control steps of length h.

    Attributes
    ----------
    t : ndarray, shape (N+1,)
        Sample times t_k = k h, s.
    theta : ndarray, shape (N+1, n)
        Joint angles θ(t_k), rad.
    theta_dot : ndarray, shape (N, n)
        Joint velocities x_k = θ̇(t_k) applied on [t_k, t_k+1), rad/s.
    lower, upper : ndarray, shape (N, n)
        The bounds x∓(t_k) of the QP solved at each step (Eq. 10, ramped by Eq. 14), rad/s.
    iterations : ndarray of int, shape (N,)
        Iterations the solver reported at each step.
    solve_time : ndarray, shape (N,)
        Step k's solver time, s. Through the common interface (``engine="stepwise"``, or any
        solver but E47) it is the wall time of that step's
        [`Solver.solve`][statadj.qp.problem.Solver.solve] call. When the engine ran the whole loop
        (E47 by default) no step has a clock of its own: every entry is the run's wall time over
        its N steps (bounds, checks and the Euler step included), the same for each step, and
        [`BatchResult.trajectory`][statadj.runs.batch.BatchResult.trajectory] gives each row its
        share of each batched step. ``params["engine"]`` says which it was.
    theta_d : ndarray, shape (n,)
        Desired configuration θd, rad.
    params : dict
        The run's settings: lam, tau, kappa, h, ramp, solver, duration, and any a planner adds.
    summary : dict
        The guarantees [`statadj.simulate`][statadj.runs.simulate.simulate] measured as it ran, by
        the names of [`statadj.engine.GUARANTEES`][statadj.engine.state.GUARANTEES] (worst joint,
        velocity and bound violations, E47 iterations, initial speed, convergence time, final
        error); empty for other planners.
    qps : PosedQPs or None
        The QPs the run handed its solver, bit for bit ([PosedQPs][statadj.runs.posed.PosedQPs]),
        when it was asked to keep them (``simulate(..., record_qps=True)``); else None.
    """

    t: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    iterations: np.ndarray
    solve_time: np.ndarray
    theta_d: np.ndarray
    params: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)
    qps: PosedQPs | None = None

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.theta.shape[1]

    @property
    def error(self) -> np.ndarray:
        """|θ(t_k) − θd| per joint, rad, shape (N+1, n)."""
        return np.abs(self.theta - self.theta_d)

    @property
    def final_error(self) -> np.ndarray:
        """|θ(T) − θd| per joint at the last sample, rad, shape (n,)."""
        return self.error[-1]

    @property
    def delta(self) -> np.ndarray:
        """θd-difference ratio δ(t_k) = ‖θ(t_k) − θd‖₂ / ‖θ(0) − θd‖₂, Eq. (8), shape (N+1,).

        All zeros when the run starts at θd.
        """
        dist = np.linalg.norm(self.theta - self.theta_d, axis=1)
        return dist / dist[0] if dist[0] > 0 else np.zeros_like(dist)

    def index(self, t: float) -> int:
        """Index k of the sample nearest to time t (s); raises InputError outside [0, T]."""
        h = self.t[1] - self.t[0] if self.t.size > 1 else 1.0
        k = int(round(t / h))
        if not 0 <= k < self.t.size or abs(self.t[k] - t) > 0.5 * h:
            raise InputError(f"t = {t} s is outside the run [0, {self.t[-1]}] s")
        return k

    def at(self, t: float) -> np.ndarray:
        """θ at the sample nearest to time t (s), rad, shape (n,)."""
        return self.theta[self.index(t)]

    def to_frame(self):
        """A pandas DataFrame, one row per sample: t, theta_i, theta_dot_i, lower_i, upper_i, …

        The last row (t = T) has no velocity, bounds or solver stats: those columns are NaN there.
        Needs pandas (``pip install 'statadj[report]'``).
        """
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError(
                "Trajectory.to_frame needs pandas: pip install 'statadj[report]'"
            ) from None
        return pd.DataFrame(self._columns())

    def to_csv(self, path: str | Path) -> Path:
        """Write ``to_frame``'s columns as CSV (no pandas needed); return the path."""
        cols = self._columns()
        path = Path(path)
        data = np.column_stack(list(cols.values()))
        with atomic_write(path) as f:
            np.savetxt(f, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")
        return path

    def _columns(self) -> dict[str, np.ndarray]:
        def pad(a: np.ndarray) -> np.ndarray:
            a = a.astype(np.float64)
            return np.concatenate([a, np.full((1,) + a.shape[1:], np.nan)])

        cols: dict[str, np.ndarray] = {"t": self.t}
        per_joint = {
            "theta": self.theta,
            "theta_dot": pad(self.theta_dot),
            "lower": pad(self.lower),
            "upper": pad(self.upper),
        }
        for name, arr in per_joint.items():
            for i in range(self.n):
                cols[f"{name}_{i + 1}"] = arr[:, i]
        cols["iterations"] = pad(self.iterations)
        cols["solve_time"] = pad(self.solve_time)
        return cols
