"""The README's headline results quote their committed reports: every number of a row of its
*Results at a glance* table is in the report the row links."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: A number as written in the README and the reports: 1.94, 0.391, 2.94e+06, 1e-4, 10,000, 22.
NUMBER = re.compile(r"(?<![\w.,])(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.\d+)?(?:e[+-]?\d+)?(?![\w,]|\.\d)")
#: Where the README names what it quotes (a table row names its report's file, `make` targets).
NOT_QUOTED = re.compile(r"\[`results/\w+\.md`\]\(results/\w+\.md\)|\(`make \w+`\)")


def headline_rows() -> dict[str, str]:
    """The rows of the "Results at a glance" table, by the report each links."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("\n## Results at a glance\n", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        named = re.findall(r"\(results/(\w+\.md)\)", line)
        if line.startswith("| ") and len(named) == 1:
            rows[named[0]] = NOT_QUOTED.sub("", line)
    return rows


def numbers(text: str) -> set[str]:
    """Every number of ``text``, thousands separators dropped (10,000 and 10000 are one)."""
    return {n.replace(",", "") for n in NUMBER.findall(text)}


def test_the_headline_rows_name_their_reports():
    assert set(headline_rows()) >= {"paper.md", "engine.md", "bench.md", "verify.md"}


@pytest.mark.parametrize("report", sorted(headline_rows()))
def test_every_number_a_row_quotes_is_in_its_report(report):
    quoted = numbers(headline_rows()[report])
    held = numbers((ROOT / "results" / report).read_text(encoding="utf-8"))
    assert quoted, f"the {report} row quotes no number"
    missing = sorted(quoted - held)
    assert not missing, f"README quotes {missing} that results/{report} does not hold"


def test_the_check_fails_on_a_number_no_report_holds():
    assert sorted(numbers("took 1.37 × and 2.94e+06 solves of 10,000 runs, tol 1e-9")) == [
        "1.37",
        "10000",
        "1e-9",
        "2.94e+06",
    ]
    assert "9.99" not in numbers((ROOT / "results" / "engine.md").read_text(encoding="utf-8"))
