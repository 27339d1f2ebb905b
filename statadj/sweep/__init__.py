"""Grid sweeps of many random adjustments, in-process or on Dask, stored as Parquet chunks.

:mod:`~statadj.sweep.grid` (the grid and its seeded pairs), :mod:`~statadj.sweep.run` (the
chunks and where they run), :mod:`~statadj.sweep.store` (the locked, stamped folder) and
:mod:`~statadj.sweep.report` (the Markdown report); :mod:`~statadj.sweep.options` declares
``statadj sweep``'s options and writes the command that reproduces a sweep.
"""
