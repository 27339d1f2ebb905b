"""The time loop, once: θ_{k+1} = θ_k + h·x_k for m rows, compiled where it can be.

:mod:`~statadj.engine.loop` (the kernels, the per-step path, the resource guards) and
:mod:`~statadj.engine.progress` (the progress line on stderr).
"""
