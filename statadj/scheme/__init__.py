"""The state-adjustment scheme: from (t, θ) to the QP of Eqs. (10)–(14).

:mod:`~statadj.scheme.adjustment` (``Scheme``: the combined bound of Eq. 10, the ramp of Eq. 14,
z = λW(θ − θd)) and :mod:`~statadj.scheme.weight` (W: identity, constant, W(θ) or M(θ)).
"""
