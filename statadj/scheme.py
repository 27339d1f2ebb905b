"""The state-adjustment scheme: from (t, θ) to the bound QP of Eqs. (11)–(14).

The scheme minimizes ½‖θ̇ + λ(θ − θd)‖² (Eq. 1) under the joint limits (Eq. 2) and the joint-velocity
limits (Eq. 3). It knows the robot's limits and the design parameters λ, κ, τ; it knows no solver.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from statadj.qp import BoundQP
from statadj.robot import Robot
from statadj.validation import positive, vector, within

__all__ = ["Scheme", "ramp_factor"]


class Scheme:
    """Builds the QP of one control step.

    Parameters
    ----------
    robot : Robot
        Supplies θ± and θ̇±(θ).
    theta_d : array_like, shape (n,)
        Desired configuration θd, rad; must lie inside the joint limits.
    lam : float
        Convergence rate λ > 0 of Eq. (1), 1/s.
    kappa : float
        κ > 0 of Eq. (10), 1/s: scales how fast a joint may approach its limit.
    tau : float
        Task duration τ > 0 of the zero-initial-velocity ramp, Eq. (14), s.
    ramp : bool
        Impose the ramp of Eqs. (13)–(14); without it the QP is Eqs. (11)–(12).
    """

    def __init__(
        self,
        robot: Robot,
        theta_d,
        *,
        lam: float = 1.0,
        kappa: float = 4.0,
        tau: float = 10.0,
        ramp: bool = True,
    ) -> None:
        self.robot = robot
        self.theta_d = vector("theta_d", theta_d, robot.n)
        within("theta_d", self.theta_d, robot.theta_lo, robot.theta_hi, " rad")
        self.lam = positive("lam", lam)
        self.kappa = positive("kappa", kappa)
        self.tau = positive("tau", tau)
        self.ramp = bool(ramp)
        self.W = np.eye(robot.n)

    def eta(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Combined bounds (η−, η+), Eq. (10), rad/s; shape of ``theta``.

        η+ = min(θ̇+(θ), κ(θ+ − θ)) and η− = max(θ̇−(θ), κ(θ− − θ)): a joint slows down as it nears a
        limit, so that with κh ≤ 1 an Euler step θ + hθ̇ never crosses it.
        """
        theta = np.asarray(theta, dtype=np.float64)
        eta_lo, eta_hi = self.robot.velocity_limits(theta)
        self.ramped_bounds(theta, 1.0, eta_lo, eta_hi)
        return eta_lo, eta_hi

    def ramped_bounds(self, theta: np.ndarray, s: float, lo: np.ndarray, hi: np.ndarray) -> None:
        """Overwrite the velocity limits θ̇± in (lo, hi), shape of θ, with s·η± (Eqs. 10, 14).

        One compiled pass, shared by :meth:`qp`, :meth:`eta` and the batched loop.
        """
        r = self.robot
        _ramped_eta(
            theta.reshape(-1, r.n),
            r.theta_lo,
            r.theta_hi,
            self.kappa,
            s,
            lo.reshape(-1, r.n),
            hi.reshape(-1, r.n),
        )

    def ramp_factor(self, t: float) -> float:
        """s(t) = sin(πt / 2τ) of Eq. (14), held at 1 for t ≥ τ; 1 without the ramp."""
        return ramp_factor(t, self.tau, self.ramp)

    def qp(self, t: float, theta: np.ndarray) -> BoundQP:
        """The QP at time t (s) and state θ (rad, shape (n,)): Eqs. (11)–(12), or (13)–(14).

        W = I, z = λ(θ − θd), bounds s(t)·η±.
        """
        lower, upper = self.robot.velocity_limits(theta)
        self.ramped_bounds(theta, self.ramp_factor(t), lower, upper)
        return BoundQP(self.W, self.lam * (theta - self.theta_d), lower, upper)


def ramp_factor(t: float, tau: float, ramp: bool = True) -> float:
    """s(t) = sin(πt / 2τ) of Eq. (14) for time t and duration τ (s), held at 1 for t ≥ τ.

    1 without the ramp. Shared by :meth:`Scheme.ramp_factor` and the batched loop
    (:func:`statadj.simulate_batch`), so that both ramp with the same arithmetic.
    """
    if not ramp or t >= tau:
        return 1.0
    return math.sin(math.pi * t / (2.0 * tau))


@njit(cache=True)
def _ramped_eta(theta, theta_lo, theta_hi, kappa, s, lo, hi):
    """lo ← s·max(lo, κ(θ− − θ)), hi ← s·min(hi, κ(θ+ − θ)) per row of θ (m, n), Eqs. 10, 14."""
    for r in range(theta.shape[0]):
        for i in range(theta.shape[1]):
            lo[r, i] = s * max(lo[r, i], kappa * (theta_lo[i] - theta[r, i]))
            hi[r, i] = s * min(hi[r, i], kappa * (theta_hi[i] - theta[r, i]))
