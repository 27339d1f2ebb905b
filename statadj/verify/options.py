"""The command-line options of ``statadj verify``, and the command that reproduces a run.

Declared here, beside [`verify`][statadj.verify.run.verify] whose defaults they take, so that
[`verify_command`][statadj.verify.options.verify_command] writes the command from the same parser
the CLI attaches.
"""

from __future__ import annotations

import argparse

from statadj.command import command_line, default_of
from statadj.model.paper import LAM, TAU
from statadj.runs.options import (
    SolveOptions,
    add_off_switch,
    add_preset_option,
    add_robot_options,
    add_step_options,
)
from statadj.verify.run import VerifyResult, verify

__all__ = ["add_options", "parser", "verify_command"]


def add_options(p) -> None:
    """The options of ``statadj verify``, with [`verify`][statadj.verify.run.verify]'s defaults."""
    n, seed = default_of(verify, "n"), default_of(verify, "seed")
    p.add_argument("--n", type=int, default=n, help=f"number of scenarios ({n})")
    p.add_argument("--seed", type=int, default=seed, help=f"seed of the random draws ({seed})")
    p.add_argument(
        "--lam", type=float, nargs="+", default=[LAM], help=f"λ values to draw from, 1/s ({LAM:g})"
    )
    p.add_argument(
        "--tau",
        type=float,
        nargs="+",
        default=[TAU],
        help=f"τ values to draw from, s; each run lasts its τ ({TAU:g})",
    )
    add_step_options(p)
    add_robot_options(p)
    add_preset_option(p)
    p.add_argument("--out", default="results", help="directory for verify.md and verify.png")
    add_off_switch(p, "progress", "no progress bar on stderr")


def parser() -> argparse.ArgumentParser:
    """A parser of ``statadj verify``'s options, to write its command lines from."""
    p = argparse.ArgumentParser(prog="statadj verify", add_help=False)
    add_options(p)
    return p


def verify_command(result: VerifyResult) -> str:
    """The ``statadj verify`` command that reproduces ``result``."""
    b = result.batch
    values = dict(
        n=b.m,
        seed=result.seed,
        lam=list(result.lam_values),
        tau=list(result.tau_values),
        kappa=b.kappa,
        h=b.h,
        ramp=b.ramp,
        robot="mdpr" if result.robot == "MDPR" else f"<{result.robot}>",  # a URDF's: the user's
        weight=b.weight,
    )
    if b.preset is not None:
        values["preset"] = b.preset
    command = command_line(parser(), values, always=("n", "seed", "lam", "tau"))
    if b.preset is None:  # raw options: the command line says accuracy by preset only
        command += f" (with verify(options={SolveOptions(tol=b.tol)!r}), which no preset gives)"
    return command
