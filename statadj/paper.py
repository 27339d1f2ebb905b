"""The paper's printed inputs (Section 4 and 5), for examples, tests and the reproduction."""

import numpy as np

__all__ = ["THETA0", "THETA_D", "THETA_D_EXPERIMENT"]

#: θ(0) of Section 4, rad, as printed (4 decimals).
THETA0 = np.array([1.2219, 0.3491, 0.5062, 0.0611, 0.0349, 0.0349])
#: θd of Section 4, rad.
THETA_D = np.array([0.3491, 0.3491, np.pi / 12, np.pi / 12, np.pi / 12, np.pi / 12])
#: θd of the experiment of Section 5, rad.
THETA_D_EXPERIMENT = np.array([1.135, 0.349, np.pi / 12, np.pi / 12, np.pi / 12, np.pi / 12])
