"""The state-adjustment scheme: from (t, θ) to the bound QP of Eqs. (11)–(14).

The scheme minimizes ½‖θ̇ + λ(θ − θd)‖² (Eq. 1) under the joint limits (Eq. 2) and the joint-velocity
limits (Eq. 3). It knows the robot's limits and the design parameters λ, κ, τ; it knows no solver.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from statadj.exceptions import InputError
from statadj.qp import BoundQP
from statadj.robot import Robot
from statadj.validation import flag, positive, vector, within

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
        self.ramp = flag("ramp", ramp)
        self.W = np.eye(robot.n)

    def eta(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Combined bounds (η−, η+), Eq. (10), rad/s; shape of ``theta``.

        η+ = min(θ̇+(θ), κ(θ+ − θ)) and η− = max(θ̇−(θ), κ(θ− − θ)): a joint slows down as it nears a
        limit, so that with κh ≤ 1 an Euler step θ + hθ̇ never crosses it.
        """
        return self._bounds(np.ascontiguousarray(theta, dtype=np.float64), 1.0)

    def velocity_limits(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The robot's θ̇±(θ) as C-contiguous float64 arrays of θ's shape, rad/s.

        Only ever read, so a robot may return cached, read-only or integer arrays; a robot that
        returns the wrong shape gets an :class:`InputError`.
        """
        r = self.robot
        dlo, dhi = r.velocity_limits(theta)
        dlo = np.ascontiguousarray(dlo, dtype=np.float64)
        dhi = np.ascontiguousarray(dhi, dtype=np.float64)
        if dlo.shape != theta.shape or dhi.shape != theta.shape:
            raise InputError(
                f"{type(r).__name__}.velocity_limits returned shapes {dlo.shape} and "
                f"{dhi.shape} for theta of shape {theta.shape}; both must be {theta.shape}"
            )
        return dlo, dhi

    def _bounds(self, theta: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
        """New arrays s·η± for a C-contiguous float64 θ: the per-step path of :meth:`qp`."""
        dlo, dhi = self.velocity_limits(theta)
        lo = np.empty_like(theta)
        hi = np.empty_like(theta)
        r = self.robot
        _ramped_eta(theta, dlo, dhi, r.theta_lo, r.theta_hi, self.kappa, s, lo, hi)
        return lo, hi

    def ramped_bounds(
        self,
        theta: np.ndarray,
        s: float,
        dtheta_lo: np.ndarray,
        dtheta_hi: np.ndarray,
        eta_lo: np.ndarray,
        eta_hi: np.ndarray,
    ) -> None:
        """Write s·η± (Eqs. 10, 14) into the caller's (eta_lo, eta_hi), from θ̇± at θ.

        All five arrays are C-contiguous float64 of one shape, (n,) or (m, n), as
        :meth:`velocity_limits` returns them; the compiled pass is the one :meth:`qp` uses (the
        batched loop calls this with its own buffers).
        """
        n = self.robot.n
        arrays = {
            "theta": theta,
            "dtheta_lo": dtheta_lo,
            "dtheta_hi": dtheta_hi,
            "eta_lo": eta_lo,
            "eta_hi": eta_hi,
        }
        for name, a in arrays.items():
            if (
                a.shape[-1:] != (n,)
                or a.shape != theta.shape
                or a.dtype != np.float64
                or not a.flags.c_contiguous
            ):
                raise InputError(
                    f"{name} must be a C-contiguous float64 array of theta's shape (…, {n}), "
                    f"got {a.dtype} {a.shape}"
                )
        r = self.robot
        _ramped_eta(
            theta, dtheta_lo, dtheta_hi, r.theta_lo, r.theta_hi, self.kappa, s, eta_lo, eta_hi
        )

    def ramp_factor(self, t: float) -> float:
        """s(t) = sin(πt / 2τ) of Eq. (14), held at 1 for t ≥ τ; 1 without the ramp."""
        return ramp_factor(t, self.tau, self.ramp)

    def qp(self, t: float, theta: np.ndarray) -> BoundQP:
        """The QP at time t (s) and state θ (rad, shape (n,)): Eqs. (11)–(12), or (13)–(14).

        W = I, z = λ(θ − θd), bounds s(t)·η±.
        """
        lower, upper = self._bounds(theta, self.ramp_factor(t))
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
def _ramped_eta(theta, dlo, dhi, theta_lo, theta_hi, kappa, s, lo, hi):
    """lo ← s·max(θ̇−, κ(θ− − θ)), hi ← s·min(θ̇+, κ(θ+ − θ)), Eqs. (10), (14).

    All arrays but θ± (n,) are C-contiguous of θ's shape, (n,) or (m, n); (lo, hi) may be
    (dlo, dhi). At s = 0 both are 0 exactly, even where a limit is infinite (0 · inf is NaN).
    """
    n = theta_lo.shape[0]
    th = theta.reshape(-1)
    a = dlo.reshape(-1)
    b = dhi.reshape(-1)
    low = lo.reshape(-1)
    up = hi.reshape(-1)
    for k in range(th.shape[0]):
        i = k % n
        if s == 0.0:
            low[k] = 0.0
            up[k] = 0.0
        else:
            low[k] = s * max(a[k], kappa * (theta_lo[i] - th[k]))
            up[k] = s * min(b[k], kappa * (theta_hi[i] - th[k]))
