"""Regenerate the paper's tables and figures (Sections 4–5, Appendix A) beside the published ones.

``python -m reproduce --out results`` (what ``make paper`` runs) writes ``results/paper.md`` and
``results/figures/*.png``. This package is not installed: it imports statadj, statadj never imports
it.
"""
