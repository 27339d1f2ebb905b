"""The commands of a verification run and of a sweep, written from the options the library declares
and the CLI attaches: they parse back exactly, and the CLI's options are the library's."""

import argparse
import dataclasses

import numpy as np
import pytest

from statadj.cli import build_parser
from statadj.command import command_line, command_options, options
from statadj.model.paper import KAPPA, H
from statadj.runs import options as run_options
from statadj.solvers.e47 import DEFAULT_TOL
from statadj.sweep import options as sweep_options
from statadj.verify import options as verify_options
from statadj.verify import replay_command, tol_flag, verify
from statadj.verify.commands import preset_for, replay_note
from statadj.verify.options import verify_command

#: The parser of each command whose command lines the library writes.
LIBRARY = {"simulate": run_options, "verify": verify_options, "sweep": sweep_options}


def cli_parser(command: str) -> argparse.ArgumentParser:
    """The CLI's own subparser of ``statadj COMMAND``."""
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[command]


def parse(command: str):
    words = command.split()
    assert words[0] == "statadj"
    return build_parser().parse_args(words[1:])


def test_replay_command_flags():
    cmd = replay_command(np.array([0.1, 1 / 3]), np.array([0.2, 0.3]), 1.5, 2.0, kappa=2.0)
    assert cmd == (
        "statadj simulate --theta0=0.1,0.3333333333333333 --theta-d=0.2,0.3 --lam 1.5 "
        "--tau 2.0 --kappa 2.0"
    )
    assert replay_command(np.zeros(1), np.zeros(1), 1.0, 1.0, ramp=False).endswith("--no-ramp")
    assert replay_command(np.zeros(1), np.zeros(1), 1.0, 1.0, tol=1e-6).endswith("--preset mid")
    assert tol_flag(1e-10) == "" and tol_flag(1e-9) == "--preset high" and tol_flag(3e-9) is None


def test_replay_command_round_trip():
    theta0, theta_d = np.array([-0.25, 1 / 7, 0.5]), np.array([0.1, -1e-17, 2 / 3])
    cmd = replay_command(theta0, theta_d, 0.7, 2.5, kappa=2.0, h=0.005, ramp=False, tol=1e-9)
    args = parse(cmd)
    assert args.command == "simulate"
    np.testing.assert_array_equal(args.theta0, theta0)  # a leading "-" stays one word
    np.testing.assert_array_equal(args.theta_d, theta_d)
    assert (args.lam, args.tau, args.kappa, args.h) == (0.7, 2.5, 2.0, 0.005)
    assert args.ramp is False and args.preset == "high"


def test_replay_note_says_when_no_option_gives_the_tol():
    assert preset_for(DEFAULT_TOL) == "default" and preset_for(1e-3) == "low"
    assert replay_note(1e-9) == "" and replay_note(DEFAULT_TOL) == ""
    assert "no option for E47 tol = 3e-09" in replay_note(3e-9)
    assert "--preset" not in replay_command(np.zeros(1), np.zeros(1), 1.0, 1.0, tol=3e-9)


def test_verify_command_keeps_its_text_and_round_trips():
    res = verify(3, tau=[0.2])
    assert verify_command(res) == "statadj verify --n 3 --seed 0 --lam 1.0 --tau 0.2"
    args = parse(verify_command(res))
    assert (args.n, args.seed, args.lam, args.tau) == (3, 0, [1.0], [0.2])
    assert (args.kappa, args.h, args.ramp, args.preset) == (KAPPA, H, True, "default")
    other = dataclasses.replace(
        res,
        seed=5,
        lam_values=(1.0, 2.5),
        batch=dataclasses.replace(res.batch, kappa=2.0, h=0.02, ramp=False, preset="high"),
    )
    args = parse(verify_command(other))
    assert (args.seed, args.lam, args.kappa, args.h) == (5, [1.0, 2.5], 2.0, 0.02)
    assert (args.ramp, args.preset) == (False, "high")
    raw = dataclasses.replace(res, batch=dataclasses.replace(res.batch, preset=None, tol=1e-8))
    assert verify_command(raw).endswith(
        "(with verify(options=SolveOptions(tol=1e-08, max_iter=100000, eps=None)), which no "
        "preset gives)"
    )
    urdf = verify_command(dataclasses.replace(res, robot="three_link"))
    assert urdf.endswith("--robot <three_link>")  # a URDF's path is the user's to give


@pytest.mark.parametrize("command", sorted(LIBRARY))
def test_the_cli_attaches_the_options_the_library_declares(command):
    def table(parser):
        return {
            dest: (a.option_strings, a.default, a.nargs, a.required, getattr(a.type, "__name__", 0))
            for dest, a in options(parser).items()
        }

    mine = table(LIBRARY[command].parser())
    assert mine and table(cli_parser(command)) == mine
    assert LIBRARY[command].parser().prog == cli_parser(command).prog == f"statadj {command}"


def test_command_options_follow_the_parser():
    parser = verify_options.parser()
    defaults = vars(build_parser().parse_args(["verify"]))
    at_defaults = {dest: defaults[dest] for dest in ("kappa", "h", "ramp", "preset")}
    assert command_options(parser, at_defaults) == []  # nothing at its default is written
    assert command_options(parser, {"kappa": 2.0}, always=["n"]) == ["--kappa", "2.0"]
    assert command_options(parser, {"n": 10_000}, always=["n"]) == ["--n", "10000"]
    assert command_options(parser, {"ramp": False}) == ["--no-ramp"]
    assert command_options(parser, {"kappa": -1.0}) == ["--kappa=-1.0"]
    for dest, action in options(parser).items():  # every flag written is the parser's own
        if action.nargs != 0:
            words = command_options(parser, {dest: "x"})
            assert words[0].split("=")[0] in action.option_strings, (dest, words)
    with pytest.raises(KeyError, match="statadj verify has no option for 'theta0'"):
        command_line(parser, {"theta0": np.zeros(6)})


@pytest.mark.parametrize("command", ["simulate", "verify", "sweep", "export"])
def test_every_option_given_round_trips(command):
    """Each option set off its default, written and parsed again, gives back its value."""
    off = {float: 0.125, int: 7, None: None}
    values = {}
    parser = cli_parser(command)
    for dest, action in options(parser).items():
        if action.nargs == 0 and action.default in (True, False):
            values[dest] = not action.default
        elif action.type in (float, int):
            one = off[action.type]
            values[dest] = [one, 2 * one] if action.nargs == "+" else one
        elif action.required:  # --out
            values[dest] = "some/folder"
    args = parse(command_line(parser, values))
    assert {dest: getattr(args, dest) for dest in values} == values
