"""Every test in this folder carries the ``hostile`` marker: ``pytest -m hostile`` runs them alone
(as does ``pytest tests/hostile``), ``-m "not hostile"`` leaves them out."""

from __future__ import annotations

from pathlib import Path

import pytest

_HERE = Path(__file__).parent


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if _HERE in Path(item.path).parents:
            item.add_marker(pytest.mark.hostile)
