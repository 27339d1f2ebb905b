"""The robots: joint limits, state-dependent velocity limits θ̇±(θ), inertia M(θ), pulses.

:mod:`~statadj.model.robot` (``Robot``, the MDPR of Table I and Eqs. 15–16, 23–24),
:mod:`~statadj.model.inertia` (M(θ) of a planar chain), :mod:`~statadj.model.urdf` (arms from
URDF via pinocchio) and :mod:`~statadj.model.paper` (the paper's printed inputs and results).
It imports nothing above it: a robot knows no QP.
"""
