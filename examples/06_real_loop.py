"""Baselines and the real loop: ruckig and TOPP-RA plans, and motors that miss 1% of their pulses.

Needs the baselines extra: pip install 'statadj[baselines]'.
"""

import statadj
from statadj.model.paper import THETA0_EXPERIMENT, THETA_D_EXPERIMENT

theta0, theta_d = THETA0_EXPERIMENT, THETA_D_EXPERIMENT
for name, plan in [("ruckig", statadj.ruckig_profile), ("TOPP-RA", statadj.toppra_profile)]:
    m = statadj.motion_metrics(plan(theta0, theta_d, duration=10.0))
    print(f"{name}: within 1e-4 rad at {m.settle_time:.2f} s, peak speed {m.peak_speed:.3f} rad/s")

motors = statadj.MotorModel(miss_rate=0.01, seed=1)  # whole pulses, 1% of them lost
closed = statadj.closed_loop(theta0, theta_d, motors)
replay = statadj.open_loop(statadj.simulate(theta0, theta_d), motors)
ruckig = statadj.open_loop(statadj.ruckig_profile(theta0, theta_d, duration=10.0), motors)
for name, run in [("QP closed loop", closed), ("QP replayed", replay), ("ruckig", ruckig)]:
    print(f"{name}: final error with missed pulses {run.trajectory.final_error.max():.2e} rad")
