"""Grid sweeps of many random adjustments, in-process or on Dask, stored as Parquet chunks.

:mod:`~statadj.sweep.grid` (the grid and its seeded pairs), :mod:`~statadj.sweep.chunks` (one
chunk's rows through the batched engine), :mod:`~statadj.sweep.dask_` (the chunks on a Dask
cluster), :mod:`~statadj.sweep.run` (``sweep()``: the chunks to run, in-process or on Dask),
:mod:`~statadj.sweep.store` (the locked, stamped folder) and :mod:`~statadj.sweep.report` (the
Markdown report); :mod:`~statadj.sweep.options` declares ``statadj sweep``'s options and writes
the command that reproduces a sweep.
"""
