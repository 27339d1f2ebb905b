"""Native persistent adapters: set a backend up once, then update only what changes each step.

One module per backend (``osqp``, ``proxqp``, ``piqp``, ``clarabel``), each importing its backend
on first use. They are registered as ``<backend>.native``; their qpsolvers counterparts, which
rebuild the problem on every call, are registered under the bare backend name.
"""
