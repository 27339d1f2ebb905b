"""Native persistent adapters: set a backend up once, then update only what changes each step.

One module per backend, each a :class:`~statadj.solvers.native.base.NativeSolver` subclass named
in the ``native`` column of :data:`statadj.solvers.backends.BACKENDS` and registered as
``<backend>.native``. A backend is set up again when W is another array, so W must not be modified
in place between steps. See README, *How each part works: Solvers and adapters*.
"""
