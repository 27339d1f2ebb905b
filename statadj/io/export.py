"""A run's QP sequence out of statadj: qpsolvers ``.npz`` files and qpbenchmark test sets.

Step k's QP is ``Scheme.qp(t_k, θ_k)`` (Eqs. 11–14) at the state θ_k of the exact oracle's
trajectory, so every solver that solves each step to ε sees these QPs up to O(ε). A qpbenchmark
test set is a Parquet problem list (``ProblemList`` format) and a module ``<set>.py`` defining its
``ParquetTestSet``. See README, *Interop: qpsolvers, qpbenchmark, replayable failures*.
"""

from __future__ import annotations

import logging
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from statadj.atomic import atomic_write, atomic_write_text
from statadj.exceptions import InputError
from statadj.model.paper import KAPPA, LAM, TAU, H
from statadj.model.robot import Robot
from statadj.optional import require
from statadj.qp.problem import BoundQP
from statadj.runs.simulate import simulate
from statadj.scheme.adjustment import Scheme
from statadj.validation import robot_or_mdpr

__all__ = ["QPSequence", "qp_sequence", "write_npz", "write_qpbenchmark", "problem_name"]

_SET_NAME = re.compile(r"[a-z][a-z0-9_]*\Z")
log = logging.getLogger(__name__)


@dataclass(frozen=True)
class QPSequence:
    """The QPs of one run, in step order.

    Attributes
    ----------
    name : str
        The scenario's name (a paper run's, or ``custom``).
    qps : list of BoundQP
        The QPs; ``qps[i]`` is posed at control step ``steps[i]``.
    steps : list of int
        The control-step index k (t = k h) of each QP, increasing.
    h : float
        Sampling gap, s.
    """

    name: str
    qps: list[BoundQP]
    steps: list[int]
    h: float


def qp_sequence(
    name: str,
    theta0,
    theta_d,
    *,
    solver: str = "exact",
    max_steps: int | None = None,
    stride: int = 1,
    robot: Robot | None = None,
    weight=None,
    lam: float = LAM,
    tau: float = TAU,
    kappa: float = KAPPA,
    h: float = H,
    ramp: bool = True,
    duration: float | None = None,
) -> QPSequence:
    """The QPs the scheme poses along the exact trajectory θ(0) → θd (module doc).

    Parameters are :func:`statadj.simulate`'s (θ in rad, λ and κ in 1/s, τ, h and duration in s,
    ``weight`` the W of Eq. 11); ``max_steps`` keeps the first steps only, ``stride`` every
    ``stride``-th of them (k = 0, stride, 2·stride, …). ``solver`` makes the trajectory the QPs
    are posed along: the exact oracle by default, any other at ``preset="high"``. Raises
    :class:`InputError` for a bad argument.
    """
    for label, value, low in (("max_steps", max_steps, 1), ("stride", stride, 1)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)):
            raise InputError(f"{label} must be an integer >= {low}, got {value!r}")
        if value is not None and value < low:
            raise InputError(f"{label} must be >= {low}, got {value}")
    robot = robot_or_mdpr(robot)
    traj = simulate(
        theta0,
        theta_d,
        lam=lam,
        tau=tau,
        kappa=kappa,
        h=h,
        ramp=ramp,
        solver=solver,
        preset="default" if solver == "exact" else "high",
        robot=robot,
        weight=weight,
        duration=duration,
    )
    scheme = Scheme(robot, theta_d, lam=lam, kappa=kappa, tau=tau, ramp=ramp, weight=weight)
    n_steps = len(traj.theta_dot) if max_steps is None else min(max_steps, len(traj.theta_dot))
    steps = list(range(0, n_steps, stride))
    qps = [scheme.qp(traj.t[k], traj.theta[k]) for k in steps]
    return QPSequence(name, qps, steps, traj.params["h"])


def problem_name(sequence: QPSequence, k: int) -> str:
    """The name of step k's problem: ``<scenario>-k<step, 5 digits>``."""
    return f"{sequence.name}-k{k:05d}"


def write_npz(sequences: Sequence[QPSequence], directory: str | Path) -> list[Path]:
    """One ``.npz`` per QP, ``directory/<scenario>/<problem_name>.npz``, in ``Problem.save``'s
    format (``qpsolvers.Problem.load`` reads each); returns the paths. Needs qpsolvers."""
    out = []
    for seq in sequences:
        folder = Path(directory) / seq.name
        folder.mkdir(parents=True, exist_ok=True)
        for qp, k in zip(seq.qps, seq.steps, strict=True):
            path = folder / f"{problem_name(seq, k)}.npz"
            with atomic_write(path, "wb") as f:  # an open file: no second ".npz" appended
                qp.to_qpsolvers().save(f)
            out.append(path)
    log.info("wrote %d QPs as .npz under %s", len(out), directory)
    return out


def _class_name(set_name: str) -> str:
    """The class qpbenchmark's ``load_test_set`` looks for in ``<set_name>.py``."""
    return set_name.title().replace("_", "")


def write_qpbenchmark(
    sequences: Sequence[QPSequence],
    directory: str | Path,
    set_name: str = "statadj",
    description: Mapping[str, str] | None = None,
) -> tuple[Path, Path]:
    """Write ``directory/<set_name>.parquet`` and the test-set module ``<set_name>.py``.

    Parameters
    ----------
    sequences : sequence of QPSequence
        Their problems, named by :func:`problem_name`, all go into the one test set.
    directory : path
        Created if missing, with an empty ``results/`` for qpbenchmark's results file.
    set_name : str
        A lowercase Python identifier (``[a-z][a-z0-9_]*``): the module's name.
    description : mapping, optional
        How each scenario was made (name → the command or parameters), for the module's docstring.

    Returns
    -------
    (parquet, module) : tuple of Path

    Needs pandas and pyarrow (``pip install 'statadj[export]'``); running the test set needs
    qpbenchmark.
    """
    if not _SET_NAME.match(set_name):
        raise InputError(
            f"test-set name must be a lowercase Python identifier ([a-z][a-z0-9_]*), "
            f"got {set_name!r}"
        )
    names = [s.name for s in sequences]
    if len(set(names)) != len(names) or not names:
        raise InputError(f"need one or more scenarios with distinct names, got {names}")
    pd = require("pandas", "export", "the qpbenchmark export")
    require("pyarrow", "export", "the qpbenchmark export")
    columns: dict[str, list] = {k: [] for k in ("P", "q", "G", "h", "A", "b", "lb", "ub", "name")}
    for seq in sequences:
        for qp, k in zip(seq.qps, seq.steps, strict=True):
            columns["P"].append(np.asarray(qp.W, dtype=np.float64).reshape(-1))
            columns["q"].append(np.asarray(qp.z, dtype=np.float64))
            for key in ("G", "h", "A", "b"):
                columns[key].append(None)
            columns["lb"].append(np.asarray(qp.lower, dtype=np.float64))
            columns["ub"].append(np.asarray(qp.upper, dtype=np.float64))
            columns["name"].append(problem_name(seq, k))
    directory = Path(directory)
    (directory / "results").mkdir(parents=True, exist_ok=True)  # qpbenchmark does not create it
    parquet = directory / f"{set_name}.parquet"
    with atomic_write(parquet, "wb") as f:
        pd.DataFrame(columns).to_parquet(f, engine="pyarrow", index=False)
    module = directory / f"{set_name}.py"
    atomic_write_text(module, _module_source(set_name, sequences, description or {}))
    log.info("wrote qpbenchmark test set %s (%d problems)", module, len(columns["name"]))
    return parquet, module


def _module_source(
    set_name: str, sequences: Sequence[QPSequence], description: Mapping[str, str]
) -> str:
    count = sum(len(s.qps) for s in sequences)
    made = "\n".join(
        f"- {s.name}: {len(s.qps)} QPs (steps {s.steps[0]}..{s.steps[-1]}, h = {s.h:g} s)"
        + (f", {description[s.name]}" if s.name in description else "")
        for s in sequences
    )
    title = f"statadj state-adjustment QPs ({', '.join(s.name for s in sequences)})"
    return f'''"""qpbenchmark test set {set_name!r}: {count} box QPs written by ``statadj export``.

Each problem is one control step of statadj's state-adjustment scheme (minimize ½ xᵀWx + zᵀx
subject to lower ≤ x ≤ upper, Eqs. 11–14 of the paper), posed along the exact trajectory:

{made}

Run it with ``qpbenchmark {set_name}.py --results-path results/{set_name}.csv run --author YOU``
or ``python {set_name}.py run --author YOU`` (results go to ``results/{set_name}.csv`` beside this
file; qpbenchmark asks for the author of its report when ``--author`` is not given).
"""

from pathlib import Path

from qpbenchmark import ParquetTestSet

HERE = Path(__file__).resolve().parent


class {_class_name(set_name)}(ParquetTestSet):
    """The problems of ``{set_name}.parquet``, with qpbenchmark's default tolerances."""

    @property
    def description(self) -> str:
        return {f"Box QPs of statadj's state-adjustment scheme, one per control step ({count})."!r}

    @property
    def title(self) -> str:
        return {title!r}

    @property
    def sparse_only(self) -> bool:
        return False

    def __init__(self):
        super().__init__(HERE / "{set_name}.parquet")


if __name__ == "__main__":
    from qpbenchmark.benchmark import main

    main(test_set_path=__file__, results_path=HERE / "results" / "{set_name}.csv")
'''
