"""Every run the paper reports, computed once with statadj's defaults (E47, h = 0.01 s, Euler)."""

from __future__ import annotations

from dataclasses import dataclass

import statadj
from statadj.baselines import trapezoid
from statadj.model import paper


@dataclass(frozen=True)
class Runs:
    """The paper's runs, as :class:`statadj.Trajectory` objects.

    Attributes
    ----------
    no_ramp : dict
        Eqs. (11)–(12), keyed by (λ, τ): (1, 30) is Table II and Fig. 2, (2, 10) is Fig. 3.
    ramp : dict
        Eqs. (13)–(14), keyed by (λ, τ): Situations 1–3 of Table III, Figs. 5–7 (and Fig. 4).
    experiment : Trajectory
        Section 5: ``paper.THETA0_EXPERIMENT`` → ``paper.THETA_D_EXPERIMENT``, λ = 1, τ = 10 s
        (Fig. 8).
    experiment_theta0 : Trajectory
        The same from Section 4's 4-decimal θ(0), ``paper.THETA0``.
    trapezoid : Trajectory
        Appendix A with the paper's printed θ̇min+ (Fig. 11).
    trapezoid_eq16 : Trajectory
        Appendix A with statadj's θ̇min+ (Eq. 16 at θ = 0, joint 1 unrounded 25π/24).
    """

    no_ramp: dict
    ramp: dict
    experiment: statadj.Trajectory
    experiment_theta0: statadj.Trajectory
    trapezoid: statadj.Trajectory
    trapezoid_eq16: statadj.Trajectory


#: (λ, τ) of the paper's Section 4 runs without and with the ramp (:data:`~.paper.RUNS`):
#: the keys of :attr:`Runs.no_ramp` and :attr:`Runs.ramp` (and of ``paper.TABLE_III``).
NO_RAMP = [(r.lam, r.tau) for n, r in paper.RUNS.items() if n.startswith("no-ramp")]
SITUATIONS = [(r.lam, r.tau) for n, r in paper.RUNS.items() if n.startswith("situation")]
#: Fig. 2 (Table II; λ = 1, τ = 30 s) and Fig. 3 (λ = 2, τ = 10 s), no ramp.
FIG_2, FIG_3 = NO_RAMP
#: Situations 1–3 of Table III, with the ramp: (1, 30 s), (1, 10 s), (2, 10 s).
SITUATION_1, SITUATION_2, SITUATION_3 = SITUATIONS
#: Section 5's experiment (λ = 1, τ = 10 s, with the ramp).
EXPERIMENT = paper.RUNS["experiment"]


def compute_runs() -> Runs:
    """Run every simulation and planner the report needs (about a second)."""
    theta0, theta_d = paper.THETA0, paper.THETA_D

    def run(lam: float, tau: float, ramp: bool, start=theta0, target=theta_d):
        return statadj.simulate(start, target, lam=lam, tau=tau, ramp=ramp, solver="e47")

    experiment = EXPERIMENT.lam, EXPERIMENT.tau, EXPERIMENT.ramp
    return Runs(
        no_ramp={key: run(*key, ramp=False) for key in NO_RAMP},
        ramp={key: run(*key, ramp=True) for key in SITUATIONS},
        experiment=run(*experiment, EXPERIMENT.theta0, EXPERIMENT.theta_d),
        experiment_theta0=run(*experiment, theta0, EXPERIMENT.theta_d),
        trapezoid=trapezoid(
            theta0, theta_d, tau=paper.TAU_TRAPEZOID, dtheta_min=paper.DTHETA_MIN_PLUS
        ),
        trapezoid_eq16=trapezoid(theta0, theta_d, tau=paper.TAU_TRAPEZOID),
    )
