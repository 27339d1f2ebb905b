"""Command lines built from the parser itself: each option in its own spelling, against its default.

:func:`command_line` writes the ``statadj`` command that gives chosen values, so a renamed flag or
a changed default in the subcommand's ``add_parser`` can never leave a printed command stale.
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Collection, Mapping

import numpy as np

__all__ = ["command_line", "command_options", "options"]


@functools.cache
def options(command: str) -> dict[str, argparse.Action]:
    """The options of ``statadj COMMAND``, by destination (the namespace attribute)."""
    from statadj.cli import build_parser  # here: statadj.cli imports the modules that use this

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return {a.dest: a for a in sub.choices[command]._actions if a.option_strings}


def command_line(command: str, values: Mapping[str, object], always: Collection[str] = ()) -> str:
    """``statadj COMMAND`` followed by :func:`command_options`."""
    return " ".join(["statadj", command, *command_options(command, values, always)])


def command_options(
    command: str, values: Mapping[str, object], always: Collection[str] = ()
) -> list[str]:
    """The words of ``statadj COMMAND`` for each of ``values`` (dest → value) off its default.

    Options come in the order of ``values``, spelled as the parser spells them (its first long
    flag); a dest of ``always`` is written even at its default. Values are written at full
    precision (``repr`` of floats), so parsing the words gives them back: a list as one word
    each, an array as ``--flag=v1,v2,...``, a flag without argument when its value is not its
    default. Text values (``--robot``, ``--preset``) are passed as the command line spells them.
    """
    words = []
    known = options(command)
    for dest, value in values.items():
        if dest not in known:
            raise KeyError(f"statadj {command} has no option for {dest!r}")
        action = known[dest]
        flag = next(s for s in action.option_strings if s.startswith("--"))
        tokens = _tokens(value)
        if dest not in always and tokens == _tokens(action.default):
            continue
        if action.nargs == 0:  # store_true / store_false: the flag is the value
            words.append(flag)
        elif isinstance(value, np.ndarray) or (len(tokens) == 1 and tokens[0].startswith("-")):
            words.append(f"{flag}={tokens[0]}")  # one word, even where it starts with "-"
        else:
            words += [flag, *tokens]
    return words


def _tokens(value: object) -> list[str]:
    """``value`` as command-line words: floats by ``repr``, arrays comma-joined, lists one each."""
    if isinstance(value, np.ndarray):
        return [",".join(repr(float(v)) for v in value.ravel())]
    if isinstance(value, (list, tuple)):
        return [t for v in value for t in _tokens(v)]
    if isinstance(value, (bool, np.bool_)):
        return [str(bool(value))]
    if isinstance(value, (int, np.integer)):
        return [str(int(value))]
    if isinstance(value, (float, np.floating)):
        return [repr(float(value))]
    return [str(value)]
