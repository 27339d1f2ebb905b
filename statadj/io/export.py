"""A run's QP sequence out of statadj: qpsolvers ``.npz`` files and qpbenchmark test sets.

Step k's QP is the one the run of the exact oracle posed at its state θ_k (Eqs. 11–14), as
``simulate(..., record_qps=True)`` recorded it (``Trajectory.qps``), so every solver that solves
each step to ε sees these QPs up to O(ε). A qpbenchmark
test set is a Parquet problem list (``ProblemList`` format) and a module ``<set>.py`` defining its
``ParquetTestSet``. See docs/guide/export.md.
"""

from __future__ import annotations

import importlib.util
import keyword
import logging
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from statadj.atomic import atomic_write, atomic_write_text, sub_folder
from statadj.engine.resources import fits
from statadj.exceptions import InputError
from statadj.model.paper import KAPPA, LAM, TAU, H
from statadj.model.robot import Robot
from statadj.optional import require
from statadj.qp.problem import BoundQP
from statadj.runs.simulate import simulate
from statadj.validation import robot_or_mdpr

__all__ = [
    "QPSequence",
    "qp_sequence",
    "write_npz",
    "write_qpbenchmark",
    "problem_name",
    "qp_count",
    "check_export_size",
    "check_set_name",
]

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
    """The QPs the scheme poses along the exact trajectory θ(0) → θd (module doc): those the run
    recorded (``Trajectory.qps``), bit for bit, not posed again.

    Parameters are [`statadj.simulate`][statadj.runs.simulate.simulate]'s (θ in rad, λ and κ in 1/s,
    τ, h and duration in s, ``weight`` the W of Eq. 11); ``max_steps`` keeps the first steps only,
    ``stride`` every ``stride``-th of them (k = 0, stride, 2·stride, …). ``solver`` makes the
    trajectory the QPs are posed along: the exact oracle by default, any other at ``preset="high"``.
    Raises [`InputError`][statadj.exceptions.InputError] for a bad argument.
    """
    for label, value, low in (("max_steps", max_steps, 1), ("stride", stride, 1)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)):
            raise InputError(f"{label} must be an integer >= {low}, got {value!r}")
        if value is not None and value < low:
            raise InputError(f"{label} must be >= {low}, got {value}")
    robot = robot_or_mdpr(robot)
    count = qp_count(tau if duration is None else duration, h, max_steps, stride)
    check_export_size(count, robot.n)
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
        record_qps=True,
    )
    n_steps = len(traj.theta_dot) if max_steps is None else min(max_steps, len(traj.theta_dot))
    steps = list(range(0, n_steps, stride))
    return QPSequence(name, [traj.qps[k] for k in steps], steps, traj.params["h"])


def qp_count(duration, h, max_steps: int | None = None, stride: int = 1) -> int:
    """How many QPs a run of ``duration`` s in steps of ``h`` s exports (0 for a duration or h
    that [`statadj.simulate`][statadj.runs.simulate.simulate] refuses, which it then does with its
    own message)."""
    try:
        ratio = float(duration) / float(h)
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return 0
    if not 0 < ratio < math.inf or isinstance(stride, bool) or not isinstance(stride, int):
        return 0  # refused later, with its own message
    if stride < 1 or (max_steps is not None and not isinstance(max_steps, int)):
        return 0
    steps = ratio if max_steps is None else min(ratio, max_steps)
    return math.ceil(round(steps) / stride)


#: Bytes one exported QP of n joints takes (its four arrays, their headers and its share of the
#: trajectory), and what writing it adds (.npz: its file's buffers; a qpbenchmark set: its
#: columns, the DataFrame, the Arrow table and the Parquet buffer, which tracemalloc does not see):
#: the growth of the peak resident size per QP, measured for n = 6 over 20,000 and 60,000 QPs
#: (950 bytes in memory, 1,240 written as .npz, 2,900-3,900 as a qpbenchmark set), with half
#: again to spare. The guard it replaced asked 8 times too much of a qpbenchmark set (issue 30).
def _qp_bytes(n: int, fmt: str | None) -> int:
    data = 8 * (n * n + 3 * n)
    extra = {"qpbenchmark": 2048 + 6 * data, "npz": 512}.get(fmt or "", 0)
    return 1024 + data + extra


def check_export_size(count: int, n: int, fmt: str | None = None) -> None:
    """Refuse, before computing any, ``count`` QPs of ``n`` joints that would not fit in memory
    (``fmt`` "qpbenchmark": written as one test set); an
    [`InputError`][statadj.exceptions.InputError] saying what to do."""
    what = "" if fmt is None else f" as {fmt}"
    fits(
        count * _qp_bytes(n, fmt),
        f"exporting {count:,} QPs{what}",
        "keep fewer steps (max_steps, stride) or export a shorter run",
    )


def check_set_name(set_name: object, directory: str | Path | None = None) -> str:
    """``set_name`` if it can name the test set's module: a lowercase identifier, no keyword,
    that no importable module has (``pandas`` would be imported instead of the set, or the set
    instead of pandas); the module it would write in ``directory`` itself does not count."""
    allowed = (
        "allowed: a lowercase Python identifier ([a-z][a-z0-9_]*) that is not a keyword nor the "
        "name of an importable module"
    )
    if not isinstance(set_name, str) or not _SET_NAME.match(set_name):
        raise InputError(f"test-set name {set_name!r} is not a lowercase identifier; {allowed}")
    if keyword.iskeyword(set_name):
        raise InputError(f"test-set name {set_name!r} is a Python keyword; {allowed}")
    try:
        spec = importlib.util.find_spec(set_name)
    except (ImportError, ValueError):  # a broken module of that name: still taken
        spec = True
    own = None if directory is None else (Path(directory) / f"{set_name}.py").resolve()
    if spec is not None and not (own and spec is not True and _origin(spec) == own):
        raise InputError(f"test-set name {set_name!r} names an importable module; {allowed}")
    return set_name


def _origin(spec) -> Path | None:
    return Path(spec.origin).resolve() if getattr(spec, "origin", None) else None


def problem_name(sequence: QPSequence, k: int) -> str:
    """The name of step k's problem: ``<scenario>-k<step, 5 digits>``."""
    return f"{sequence.name}-k{k:05d}"


def write_npz(sequences: Sequence[QPSequence], directory: str | Path) -> list[Path]:
    """One ``.npz`` per QP, ``directory/<scenario>/<problem_name>.npz``, in ``Problem.save``'s
    format (``qpsolvers.Problem.load`` reads each); returns the paths. Needs qpsolvers."""
    out = []
    for seq in sequences:
        folder = sub_folder(directory, seq.name)  # a link planted there is refused, not followed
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
    set_name: str = "statadj_qps",
    description: Mapping[str, str] | None = None,
) -> tuple[Path, Path]:
    """Write ``directory/<set_name>.parquet`` and the test-set module ``<set_name>.py``.

    Parameters
    ----------
    sequences : sequence of QPSequence
        Their problems, named by [`problem_name`][statadj.io.export.problem_name], all go into the
        one test set.
    directory : path
        Created if missing, with an empty ``results/`` for qpbenchmark's results file.
    set_name : str
        A lowercase Python identifier (``[a-z][a-z0-9_]*``), no keyword and no importable
        module's name ([`check_set_name`][statadj.io.export.check_set_name]): the module's name.
    description : mapping, optional
        How each scenario was made (name → the command or parameters), for the module's docstring.

    Returns
    -------
    (parquet, module) : tuple of Path

    Needs pandas and pyarrow (``pip install 'statadj[export]'``); running the test set needs
    qpbenchmark.
    """
    check_set_name(set_name, directory)
    names = [s.name for s in sequences]
    if len(set(names)) != len(names) or not names:
        raise InputError(f"need one or more scenarios with distinct names, got {names}")
    n = sequences[0].qps[0].n if sequences[0].qps else 0
    check_export_size(sum(len(s.qps) for s in sequences), n, "qpbenchmark")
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
    sub_folder(directory, "results")  # qpbenchmark does not create it; no link followed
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
