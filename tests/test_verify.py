"""The Monte-Carlo verification end to end: :func:`statadj.verify.verify` and its report."""

import dataclasses

import numpy as np

from statadj.cli import main
from statadj.verify import find_violations, verify
from statadj.verify.options import verify_command
from statadj.verify.report import to_markdown, write


def test_verify_writes_the_report(tmp_path):
    res = verify(40, seed=3, lam=[1.0, 4.0], tau=[0.5, 1.0])
    assert res.passed and res.violations == []
    assert res.batch.m == 40 and res.batch.solves == int(res.batch.summary.n_steps.sum())
    assert set(np.unique(res.batch.tau)) == {0.5, 1.0}
    assert res.repeatable
    md, png = write(res, tmp_path)
    text = md.read_text(encoding="utf-8")
    for needle in (
        "| final error",
        "| convergence time",
        "p99",
        "solves per second",
        "tracemalloc",
    ):
        assert needle in text
    assert "all guarantees hold" in text
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "peers" not in text.lower()  # a timing comparison: the benchmark's, not verify's


def test_verify_cli(tmp_path, capsys):
    out = tmp_path / "results"
    assert main(["verify", "--n", "10", "--tau", "0.5", "--out", str(out)]) == 0
    assert "all guarantees hold" in capsys.readouterr().out
    assert (out / "verify.md").exists() and (out / "verify.png").exists()


def test_report_lists_violations(tmp_path):
    res = verify(3, seed=2, tau=[0.2])
    s = res.batch.summary
    bad = s.velocity_violation.copy()
    bad[0] = 0.5
    batch = dataclasses.replace(res.batch, summary=dataclasses.replace(s, velocity_violation=bad))
    res = dataclasses.replace(res, batch=batch, violations=find_violations(batch))
    assert not res.passed
    text = to_markdown(res)
    assert "VIOLATIONS FOUND" in text and "| 0.5 | 1 |" in text
    assert "violation in scenario 0: VJVL" in text and res.violations[0].command in text


def test_verify_with_the_inertia_weight(tmp_path):
    result = verify(20, tau=(0.5,), weight="inertia")
    assert result.passed and result.batch.weight == "inertia"
    assert verify_command(result).endswith("--weight inertia")
    assert main(["verify", "--n", "5", "--tau", "0.2", "--weight", "inertia", "--out",
                 str(tmp_path), "--no-progress"]) == 0  # fmt: skip
    assert "W = inertia" in (tmp_path / "verify.md").read_text(encoding="utf-8")
