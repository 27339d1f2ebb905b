"""Issue 30, defect 8: after ``--rerun`` with fewer ``--repeats``, the verdict took every repeat
row bench.csv held, whatever run left it; now only the repeats this run asked for enter it."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from benchmarks.confirm import repeat_keys
from benchmarks.matrix import Matrix
from benchmarks.scenarios import paper_scenarios

pytestmark = pytest.mark.hostile


def test_defect_8_an_earlier_runs_higher_repeats_are_not_this_runs():
    matrix = Matrix(("e47",), ("high",), tuple(paper_scenarios()[:1]))
    (first,) = matrix.keys()
    held = {first._replace(repeat=repeat): {} for repeat in range(4)}  # an earlier --repeats 4
    store = SimpleNamespace(rows=held)
    assert sorted(k.repeat for k in repeat_keys(store, matrix, 2)) == [1]
    assert sorted(k.repeat for k in repeat_keys(store, matrix, 4)) == [1, 2, 3]
    assert repeat_keys(store, matrix, 1) == []
