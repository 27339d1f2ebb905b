"""Move the MDPR arm from the paper's θ(0) to θd (Situation 2 of Table III) with E47."""

import numpy as np

import statadj

# A first short run loads the compiled engine from its disk cache: time the second.
statadj.simulate(statadj.THETA0, statadj.THETA_D, lam=1.0, tau=10.0, duration=0.1)
traj = statadj.simulate(statadj.THETA0, statadj.THETA_D, lam=1.0, tau=10.0, solver="e47")

print(f"{len(traj.theta_dot)} steps of {traj.params['h']} s")
print("final error |θ(T) − θd| per joint (rad):", traj.final_error)
print(f"largest joint speed: {abs(traj.theta_dot).max():.4f} rad/s")
# The compiled engine keeps no clock per step: its step time is the whole run's over its steps.
print(f"E47 in the compiled engine: {1e6 * np.median(traj.solve_time):.1f} µs a step")
