"""Benchmark scenarios: the paper's runs (Sections 4–5) and seeded random start/goal pairs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import statadj
from statadj import MDPR
from statadj.paper import THETA0, THETA0_EXPERIMENT, THETA_D, THETA_D_EXPERIMENT

__all__ = ["Scenario", "paper_scenarios", "random_scenarios", "ACCURACY_SCENARIO"]

#: The scenario whose |θ(t) − θd| curves bench_accuracy.png draws (Situation 2 of Table III).
ACCURACY_SCENARIO = "situation-2"


@dataclass(frozen=True)
class Scenario:
    """One adjustment task: θ(0) → θd with λ (1/s), τ (s) and the ramp on or off."""

    name: str
    theta0: tuple[float, ...]
    theta_d: tuple[float, ...]
    lam: float
    tau: float
    ramp: bool

    def simulate(self, solver, n_steps: int, h: float) -> statadj.Trajectory:
        """Run this task for ``n_steps`` steps of ``h`` s with ``solver`` (a name or a Solver)."""
        return statadj.simulate(
            self.theta0,
            self.theta_d,
            lam=self.lam,
            tau=self.tau,
            ramp=self.ramp,
            solver=solver,
            duration=n_steps * h,
            h=h,
        )

    def n_steps(self, h: float, max_steps: int | None) -> int:
        """Steps of the run: τ/h, capped at ``max_steps``."""
        full = round(self.tau / h)
        return full if max_steps is None else min(full, max_steps)


def _paper(
    name: str, theta_d: np.ndarray, lam: float, tau: float, ramp: bool, theta0: np.ndarray = THETA0
) -> Scenario:
    return Scenario(name, tuple(theta0), tuple(theta_d), lam, tau, ramp)


def paper_scenarios() -> list[Scenario]:
    """The runs the paper reports: Figs. 2–3 (no ramp), Table III (ramp), and Section 5."""
    return [
        _paper("no-ramp-lam1-tau30", THETA_D, 1.0, 30.0, False),
        _paper("no-ramp-lam2-tau10", THETA_D, 2.0, 10.0, False),
        _paper("situation-1", THETA_D, 1.0, 30.0, True),
        _paper(ACCURACY_SCENARIO, THETA_D, 1.0, 10.0, True),
        _paper("situation-3", THETA_D, 2.0, 10.0, True),
        # Section 5 prints its θ(0) to 3 decimals: with it joint 2 starts at its target.
        _paper("experiment", THETA_D_EXPERIMENT, 1.0, 10.0, True, THETA0_EXPERIMENT),
    ]


def random_scenarios(count: int, seed: int = 0) -> list[Scenario]:
    """``count`` start/goal pairs drawn uniformly inside the MDPR joint limits; λ = 1, τ = 10 s."""
    robot = MDPR()
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        theta0, theta_d = rng.uniform(robot.theta_lo, robot.theta_hi, size=(2, robot.n))
        out.append(
            Scenario(f"random-{seed}-{i:03d}", tuple(theta0), tuple(theta_d), 1.0, 10.0, True)
        )
    return out
