"""The verification run: draw the scenarios, run them batched, check every guarantee, profile."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from statadj.exceptions import InputError
from statadj.model.paper import KAPPA, LAM, TAU, H
from statadj.model.robot import Robot
from statadj.qp.presets import DEFAULT_ACCEPTANCE
from statadj.runs.batch import BatchResult, simulate_batch
from statadj.runs.options import SolveOptions, solve_options
from statadj.validation import robot_or_mdpr
from statadj.verify.guarantees import Violation, find_violations
from statadj.verify.profiling import profile
from statadj.verify.sampling import draw

__all__ = ["verify", "VerifyResult", "MAX_TOL"]

#: Largest tol a verification takes: the ε every answer must meet (DEFAULT_ACCEPTANCE). tol is
#: also the slack of the checks, so a larger one would pass them however far a run strays.
MAX_TOL = DEFAULT_ACCEPTANCE


@dataclass(frozen=True)
class VerifyResult:
    """What [`verify`][statadj.verify.run.verify] found.

    Attributes
    ----------
    batch : BatchResult
        The summary-mode batched run (``batch.summary`` has every per-scenario number).
    seed : int
        Seed of the draws.
    lam_values, tau_values : tuple of float
        The λ and τ values scenarios were drawn from.
    violations : list of Violation
        Every scenario that broke a guarantee (empty when all hold).
    wall_time : float
        Wall time of the batched run, s.
    peak_traced : int
        Peak of the memory traced by ``tracemalloc`` (numpy arrays and Python objects) during a
        second, identical run (tracing slows the loop, so the timed run is not traced), bytes.
    max_rss : float
        Peak resident set size of the process up to the end of the timed run (``getrusage``
        ``ru_maxrss``), bytes, NaN without ``resource`` (Windows): includes the interpreter, numpy,
        numba and its compiled code.
    repeatable : bool
        Whether the second run gave bit-identical final states (the parallel kernel is
        deterministic: each row is solved by one thread, in a fixed order).
    robot : str
        The robot's name (the batch's ``weight`` says which W).
    """

    batch: BatchResult
    seed: int
    lam_values: tuple[float, ...]
    tau_values: tuple[float, ...]
    violations: list[Violation]
    wall_time: float
    peak_traced: int
    max_rss: float
    repeatable: bool
    robot: str = "MDPR"

    @property
    def passed(self) -> bool:
        """True when no scenario broke a guarantee."""
        return not self.violations

    @property
    def solves_per_second(self) -> float:
        """QPs solved per second by the batched run (bounds, E47, step and checks included)."""
        return self.batch.solves / self.wall_time


def verify(
    n: int = 10_000,
    *,
    seed: int = 0,
    lam: Sequence[float] = (LAM,),
    tau: Sequence[float] = (TAU,),
    kappa: float = KAPPA,
    h: float = H,
    ramp: bool = True,
    preset: str | None = None,
    options: SolveOptions | None = None,
    progress: bool = False,
    robot: Robot | None = None,
    weight=None,
) -> VerifyResult:
    """Draw ``n`` random adjustments of the arm, run them batched, check every guarantee.

    Parameters
    ----------
    n : int
        Number of scenarios m.
    seed : int
        Seed of ``numpy.random.default_rng``; θ(0), θd ~ U[θ−, θ+] per joint, then λ and τ
        uniformly from ``lam`` and ``tau``.
    lam, tau : sequence of float
        Values λ (1/s) and τ (s) are drawn from; each τ must be a whole multiple of h.
    kappa, h, ramp
        As in [`statadj.simulate`][statadj.runs.simulate.simulate].
    preset, options
        How accurately E47 solves, as in [simulate_batch][statadj.runs.batch.simulate_batch]:
        a preset name (``default``, ``high``, ``mid``; ``low`` is too loose) or raw
        [SolveOptions][statadj.runs.options.SolveOptions], not both. The tolerance is also the
        slack of the checks, so it is at most [`MAX_TOL`][statadj.verify.run.MAX_TOL] (1e-6).
    progress : bool
        Show a progress bar with an ETA on stderr for the timed run.
    robot, weight
        The arm (default the MDPR) and W (default the identity), as in
        [`statadj.simulate`][statadj.runs.simulate.simulate].

    Returns
    -------
    VerifyResult
        What the run found ([VerifyResult][statadj.verify.run.VerifyResult]).
    """
    robot = robot_or_mdpr(robot)
    settings = solve_options(preset, options)
    if not settings.tol <= MAX_TOL:
        what = f"preset {preset!r}" if options is None else "options"
        raise InputError(
            f"{what}: tol = {settings.tol!r} cannot show convergence: it is also the slack of "
            f"every check; allowed: a tol <= {MAX_TOL:g} (presets default, high, mid)"
        )
    s = draw(robot, n, seed=seed, lam=lam, tau=tau)
    common = dict(kappa=kappa, h=h, robot=robot, options=settings, weight=weight)
    # Warm-up: load (or compile) the numba kernels, so that neither time nor memory counts it.
    simulate_batch(s.theta0[:1], s.theta_d[:1], duration=h, **common)

    def run(progress: bool = False) -> BatchResult:
        return simulate_batch(
            s.theta0,
            s.theta_d,
            lam=s.lam,
            tau=s.tau,
            ramp=ramp,
            keep="summary",
            on_failure="mark",
            progress=progress,
            **common,
        )

    batch, prof = profile(run, progress)
    return VerifyResult(
        batch=batch,
        seed=s.seed,
        lam_values=s.lam_values,
        tau_values=s.tau_values,
        violations=find_violations(batch),
        wall_time=prof.wall_time,
        peak_traced=prof.peak_traced,
        max_rss=prof.max_rss,
        repeatable=prof.repeatable,
        robot=robot.name,
    )
