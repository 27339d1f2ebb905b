"""Monte-Carlo verification of the scheme's guarantees over random adjustments.

:func:`verify` draws the scenarios (:mod:`.sampling`), runs them with
:func:`statadj.simulate_batch` in summary mode, checks every guarantee at every step
(:mod:`.guarantees`), times it and compares it with its batched peers (:mod:`.profiling`);
:mod:`.commands` writes the command that replays a scenario, :mod:`.options` ``statadj verify``'s
options and the command that reproduces the run, :mod:`.report` ``verify.md`` and ``.png``.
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
