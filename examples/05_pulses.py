"""The Section 5 experiment as integer pulses per motor and 10 ms sample (Eqs. 23–24)."""

import statadj
from statadj.model.paper import THETA0_EXPERIMENT, THETA_D_EXPERIMENT

traj = statadj.simulate(THETA0_EXPERIMENT, THETA_D_EXPERIMENT, lam=1.0, tau=10.0)
schedule = statadj.pulse_schedule(traj)
print("pulses of the first five samples:\n", schedule.counts[:5])
print("net pulses per motor over the run:", schedule.total)
