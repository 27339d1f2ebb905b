"""The state-adjustment scheme: from (t, θ) to the bound QP of Eqs. (11)–(14).

The scheme minimizes ½‖θ̇ + λ(θ − θd)‖² (Eq. 1) under the joint limits (Eq. 2) and the joint-velocity
limits (Eq. 3). It knows the robot's limits and the design parameters λ, κ, τ; it knows no solver.
"""

from __future__ import annotations

import math

import numpy as np

from statadj.qp import BoundQP
from statadj.robot import Robot
from statadj.validation import positive, vector, within

__all__ = ["Scheme"]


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
        dlo, dhi = self.robot.velocity_limits(theta)
        r = self.robot
        return (
            np.maximum(dlo, self.kappa * (r.theta_lo - theta)),
            np.minimum(dhi, self.kappa * (r.theta_hi - theta)),
        )

    def ramp_factor(self, t: float) -> float:
        """s(t) = sin(πt / 2τ) of Eq. (14), held at 1 for t ≥ τ; 1 without the ramp."""
        if not self.ramp or t >= self.tau:
            return 1.0
        return math.sin(math.pi * t / (2.0 * self.tau))

    def qp(self, t: float, theta: np.ndarray) -> BoundQP:
        """The QP at time t (s) and state θ (rad, shape (n,)): Eqs. (11)–(12), or (13)–(14).

        W = I, z = λ(θ − θd), bounds s(t)·η±.
        """
        eta_lo, eta_hi = self.eta(theta)
        s = self.ramp_factor(t)
        if s != 1.0:
            eta_lo *= s
            eta_hi *= s
        return BoundQP(self.W, self.lam * (theta - self.theta_d), eta_lo, eta_hi)
