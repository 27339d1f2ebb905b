"""Any arm plugs in as a Robot: here a 3-joint arm with constant velocity limits."""

import numpy as np

import statadj

robot = statadj.Robot(
    theta_lo=[-np.pi / 2, 0.0, -1.0],  # rad
    theta_hi=[np.pi / 2, 2.0, 1.0],
    dtheta_hi=[1.0, 0.5, 0.5],  # rad/s, symmetric
    link_lengths=[0.4, 0.3, 0.2],  # m
)
traj = statadj.simulate([1.2, 0.1, -0.9], [-0.3, 1.5, 0.0], robot=robot, lam=2.0, tau=8.0)
print("final error (rad):", traj.final_error)
print("end effector at t = 0 and T (m):", robot.forward_kinematics(traj.theta[[0, -1]])[:, -1])
