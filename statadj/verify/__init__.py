"""Monte-Carlo verification of the scheme's guarantees over random adjustments.

[`verify`][statadj.verify.run.verify] draws the scenarios ([`sampling`][statadj.verify.sampling]),
runs them with [`statadj.simulate_batch`][statadj.runs.batch.simulate_batch] in summary mode, checks
every guarantee at every step ([`guarantees`][statadj.verify.guarantees]), times and profiles it
([`profiling`][statadj.verify.profiling]; its batched peers are the benchmark's,
``python -m benchmarks peers``);
[`commands`][statadj.verify.commands] writes the command that replays a scenario,
[`options`][statadj.verify.options] ``statadj verify``'s options and the command that reproduces the
run, [`report`][statadj.verify.report] ``verify.md`` and ``.png``.
"""

from statadj.verify.commands import replay_command, tol_flag
from statadj.verify.guarantees import Check, Violation, checks, find_violations
from statadj.verify.run import VerifyResult, verify

__all__ = [
    "verify",
    "VerifyResult",
    "Violation",
    "find_violations",
    "replay_command",
    "tol_flag",
    "checks",
    "Check",
]
