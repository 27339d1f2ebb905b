"""Files in and out: QP sequences for other tools, saved failures, the reports' tables and figures.

:mod:`~statadj.io.export` (qpsolvers ``.npz``, qpbenchmark test sets), :mod:`~statadj.io.replay`
(re-solving a saved failure) and :mod:`~statadj.io.render` (Markdown tables, figure files).
"""
