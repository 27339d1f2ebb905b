"""The bound-constrained QP every step poses, whatever solves it.

:mod:`~statadj.qp.problem` (``BoundQP``, ``QPResult``, the ``Solver`` interface),
:mod:`~statadj.qp.check` (the independent ε-KKT check of every answer) and
:mod:`~statadj.qp.presets` (accuracy presets, one ε for every solver).
"""
