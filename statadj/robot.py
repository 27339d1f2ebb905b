"""Robot models: joint limits θ±, joint-velocity limits θ̇±(θ), pulses and kinematics.

A :class:`Robot` is all the scheme needs: the joint limits θ± of Eq. (2) and the joint-velocity
limits θ̇±(θ) of Eq. (3), which may depend on θ. :class:`MDPR` is the six-link motor-driven push-rod
arm of the paper (Table I, Eqs. 15–16, 23–24).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from statadj.exceptions import InputError

__all__ = ["Robot", "MDPR"]


class Robot:
    """A planar serial arm with box joint limits and constant joint-velocity limits.

    Subclasses override :meth:`velocity_limits` when the limits depend on θ (as in :class:`MDPR`).

    Parameters
    ----------
    theta_lo, theta_hi : array_like, shape (n,)
        Joint limits θ−, θ+ of Eq. (2), rad.
    dtheta_hi : array_like, shape (n,)
        Joint-velocity limit θ̇+ of Eq. (3), rad/s; θ̇− = −θ̇+.
    link_lengths : array_like, shape (n,), optional
        Link lengths l_i, m, for :meth:`forward_kinematics`; default 1 m each.
    """

    def __init__(self, theta_lo, theta_hi, dtheta_hi, link_lengths=None) -> None:
        self.theta_lo = np.array(theta_lo, dtype=np.float64)
        self.theta_hi = np.array(theta_hi, dtype=np.float64)
        n = self.theta_lo.size
        try:
            self._dtheta_hi = np.broadcast_to(np.array(dtheta_hi, dtype=np.float64), (n,)).copy()
        except ValueError:
            raise InputError(
                f"dtheta_hi must be a number or have shape ({n},), got {np.shape(dtheta_hi)}"
            ) from None
        lengths = np.ones(n) if link_lengths is None else link_lengths
        self.link_lengths = np.array(lengths, dtype=np.float64)
        shapes = {a.shape for a in (self.theta_lo, self.theta_hi, self.link_lengths)}
        if self.theta_lo.ndim != 1 or n == 0 or len(shapes) != 1:
            raise InputError(f"robot arrays must all have one shape (n,), got {sorted(shapes)}")
        if not (self.theta_lo < self.theta_hi).all():
            raise InputError("every joint limit must satisfy theta_lo < theta_hi")
        if not (self._dtheta_hi > 0).all():
            raise InputError("every joint-velocity limit dtheta_hi must be > 0")

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.theta_lo.size

    def velocity_limits(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint-velocity limits (θ̇−, θ̇+) at θ, Eq. (3), rad/s; shape of ``theta``.

        Returns two new arrays, which the caller may overwrite (the scheme does).
        """
        hi = np.broadcast_to(self._dtheta_hi, np.shape(theta)).copy()
        return -hi, hi

    def forward_kinematics(self, theta: np.ndarray) -> np.ndarray:
        """Planar joint positions, m: shape (n+1, 2) for θ (n,), or (m, n+1, 2) for θ (m, n).

        The base is at the origin; link i points along the accumulated angle θ1 + … + θi.
        """
        phi = np.cumsum(np.asarray(theta, dtype=np.float64), axis=-1)
        ell = self.link_lengths
        xy = np.stack([ell * np.cos(phi), ell * np.sin(phi)], axis=-1)
        origin = np.zeros(xy.shape[:-2] + (1, 2))
        return np.concatenate([origin, np.cumsum(xy, axis=-2)], axis=-2)


class MDPR(Robot):
    """The 6-DOF motor-driven push-rod (MDPR) planar arm of the paper.

    Joint 1 is a servo-driven pivot with |θ̇1| ≤ 25π/24 rad/s. Joints 2–6 are driven by stepping
    motors through push rods; each joint is a triangle with edges a_i, b_i and a push rod c_i, so
    the velocity limits depend on the joint angle by the law of cosines, Eqs. (15)–(16).

    Attributes are the paper's Table I and Section 2 values; units are rad, m, rot/s, m/rot.

    One deviation from Table I: θ5− is 0.0349 rad, not the printed 0.035. Both are 2° rounded
    (π/90 = 0.034907), and the paper's own θ(0) of Section 4 starts joint 5 at 0.0349, which the
    printed limit would reject; the smaller value makes the paper's start admissible.
    """

    #: Table I: θ− and θ+ (rad), link lengths l (m), triangle edges a, b (m) of joints 2–6.
    THETA_LO = (0.000, 0.000, 0.035, 0.052, 0.0349, 0.000)
    THETA_HI = (4.587, 0.816, 0.621, 0.599, 0.599, 0.445)
    LINKS = (0.301, 0.290, 0.230, 0.225, 0.214, 0.103)
    A = (0.250, 0.250, 0.190, 0.185, 0.174)
    B = (0.080, 0.080, 0.080, 0.080, 0.080)
    #: Joint 1 velocity limit, rad/s; motor rate limit |v|max, rot/s; push-rod lead s, m/rot.
    DTHETA1_MAX = 25 * np.pi / 24
    V_MAX = 10.0
    S = 2.5e-3
    #: Eq. (23): pulses per revolution of the joint-1 servo; Eq. (24): step angle and subdivision.
    GAMMA = 3.2e5
    STEP_ANGLE = 0.01 * np.pi
    SUBDIVISION = 32

    def __init__(self) -> None:
        super().__init__(self.THETA_LO, self.THETA_HI, 1.0, self.LINKS)
        self.a = np.array(self.A)
        self.b = np.array(self.B)
        self._ab = self.a * self.b
        self._a2b2 = self.a**2 + self.b**2

    def velocity_limits(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """VJVL (θ̇−(θ), θ̇+(θ)), Eqs. (15)–(16), rad/s; shape of ``theta``, (n,) or (m, n).

        With v− = −v+ = −|v|max the two limits are symmetric: θ̇− = −θ̇+.
        """
        theta = np.asarray(theta, dtype=np.float64)
        rows = theta.reshape(-1, self.n)
        hi = np.empty_like(rows)
        _vjvl_hi(rows, self._a2b2, self._ab, self.V_MAX * self.S, self.DTHETA1_MAX, hi)
        hi = hi.reshape(theta.shape)
        return -hi, hi

    def pulse_rates(self, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """Pulses per second sent to each motor, Eqs. (23)–(24); shape of ``theta``.

        PPS1 = γ θ̇1 / 2π for the servo; PPS_{i+1} = 2π / (step angle / subdivision) · v_{i+1}
        for the stepping motors, with the motor rate
        v_{i+1} = ab θ̇ cos θ / (s √(a² + b² + 2ab sin θ)) = |v|max · θ̇ / θ̇+(θ), since Eq. (16) is
        that same law of cosines at the rate |v|max. Signed: negative pulses turn a motor backwards.
        """
        theta = np.asarray(theta, dtype=np.float64)
        theta_dot = np.asarray(theta_dot, dtype=np.float64)
        pps = np.empty(np.broadcast_shapes(theta.shape, theta_dot.shape))
        pps[..., 0] = self.GAMMA * theta_dot[..., 0] / (2 * np.pi)
        per_rot = 2 * np.pi / (self.STEP_ANGLE / self.SUBDIVISION)
        _, hi = self.velocity_limits(theta)
        pps[..., 1:] = per_rot * self.V_MAX * theta_dot[..., 1:] / hi[..., 1:]
        return pps


@njit(cache=True)
def _vjvl_hi(theta, a2b2, ab, vs, dtheta1, hi):
    """θ̇+ of Eq. (16) for rows of θ (m, 6) into ``hi``; compiled, as it runs every control step."""
    for r in range(theta.shape[0]):
        hi[r, 0] = dtheta1
        for i in range(1, theta.shape[1]):
            t = theta[r, i]
            hi[r, i] = (
                vs * np.sqrt(a2b2[i - 1] + 2.0 * ab[i - 1] * np.sin(t)) / (ab[i - 1] * np.cos(t))
            )
