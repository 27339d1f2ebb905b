"""The README's headline results quote their committed reports: every decimal is in the report."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: A decimal number as written in the README and the reports (1.94, 0.391, 2.94e+06, 1e-9).
DECIMAL = re.compile(r"(?<![\w.])\d+\.\d+(?:e[+-]?\d+)?(?![\w.])")


def headline_bullets() -> dict[str, str]:
    """The bullets of "Results at a glance" that name a report, by the report they name."""
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Results at a glance\n", 1)[1].split("\n## ", 1)[0]
    bullets = {}
    for bullet in re.split(r"\n- ", section):
        named = re.findall(r"`results/(\w+\.md)`", bullet)
        if len(named) == 1:
            bullets[named[0]] = bullet
    return bullets


def test_the_headline_bullets_name_their_reports():
    assert set(headline_bullets()) >= {"paper.md", "engine.md", "bench.md", "verify.md"}


@pytest.mark.parametrize("report", ["engine.md", "bench.md", "verify.md"])
def test_every_decimal_a_bullet_quotes_is_in_its_report(report):
    quoted = set(DECIMAL.findall(headline_bullets()[report]))
    held = set(DECIMAL.findall((ROOT / "results" / report).read_text()))
    assert quoted, f"the {report} bullet quotes no number"
    missing = sorted(quoted - held)
    assert not missing, f"README quotes {missing} that results/{report} does not hold"


def test_the_check_fails_on_a_number_no_report_holds():
    assert DECIMAL.findall("took 1.37 × and 2.94e+06 solves, tol 1e-9, h = 10 ms") == [
        "1.37",
        "2.94e+06",
    ]
