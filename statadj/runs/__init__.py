"""What a user runs and gets back: one adjustment, many at once, and what a motion did.

:mod:`~statadj.runs.simulate`, :mod:`~statadj.runs.batch`, :mod:`~statadj.runs.trajectory`,
:mod:`~statadj.runs.metrics`, and :mod:`~statadj.runs.options` (a run's command-line options).
"""
