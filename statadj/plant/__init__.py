"""From joint velocities to motors: pulses (Eqs. 23–24), the motor model, the real loops.

:mod:`~statadj.plant.pulses`, :mod:`~statadj.plant.motor` and :mod:`~statadj.plant.real_loop`.
"""
