"""A thousand random adjustments at once, keeping only per-scenario summaries."""

import numpy as np

import statadj

robot = statadj.MDPR()
rng = np.random.default_rng(0)
theta0, theta_d = rng.uniform(robot.theta_lo, robot.theta_hi, size=(2, 1000, robot.n))
result = statadj.simulate_batch(theta0, theta_d, lam=2.0, tau=10.0, keep="summary")
error = result.summary.final_error
print(f"{len(error)} runs: final error median {np.median(error):.1e}, max {error.max():.1e} rad")
