"""Open-loop planners to compare the QP scheme against; each returns a :class:`Trajectory`."""

from statadj.baselines.trapezoid import dtheta_min_plus, trapezoid

__all__ = ["dtheta_min_plus", "trapezoid"]
