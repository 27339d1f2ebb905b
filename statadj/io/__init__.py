"""Files in and out: QP sequences for other tools, saved failures, the reports' tables and figures.

:mod:`~statadj.io.export` (qpsolvers ``.npz``, qpbenchmark test sets), :mod:`~statadj.io.replay`
(reading a saved failure back, re-solving it) and :mod:`~statadj.io.render` (Markdown tables,
figure files). Every file is written through :mod:`statadj.atomic`, which sits in the base.
"""
