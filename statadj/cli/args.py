"""Argument types shared by the subcommands."""

from __future__ import annotations

import argparse

import numpy as np


def joint_vector(text: str) -> np.ndarray:
    """Parse ``v1,...,vn`` (rad) into a float array; argparse reports a bad entry in one line."""
    try:
        return np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers such as 0.35,0.35,0.26, got {text!r}"
        ) from None


def add_scheme_options(parser) -> None:
    """The scheme's design parameters, with simulate()'s defaults."""
    parser.add_argument("--lam", type=float, default=1.0, help="convergence rate λ, 1/s (1)")
    parser.add_argument("--tau", type=float, default=10.0, help="task duration τ, s (10)")
    parser.add_argument("--kappa", type=float, default=4.0, help="κ of Eq. (10), 1/s (4)")
    parser.add_argument("--h", type=float, default=0.01, help="sampling gap, s (0.01)")
    parser.add_argument(
        "--no-ramp",
        dest="ramp",
        action="store_false",
        help="drop the zero-initial-velocity ramp (Eqs. 11-12)",
    )
