"""The statadj solver benchmark: every solver × accuracy preset × scenario of the MDPR adjustment.

Run it with ``make bench`` or ``python -m benchmarks [options]``; it writes ``results/bench.csv``,
``results/bench.md`` and two figures. It imports statadj; statadj never imports it.
"""
