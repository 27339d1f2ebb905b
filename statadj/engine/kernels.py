"""One step of a row, compiled: the scheme's QP, E47, the ε-KKT check, the Euler step, the record.

[`step`][statadj.engine.kernels.step] is what every path of the engine runs per row and step;
[`account`][statadj.engine.kernels.account] its last part (θ_{k+1} = θ_k + h x_k and the
guarantees), which the solver loop of [`statadj.simulate`][statadj.runs.simulate.simulate] runs too,
so that every path reports the same summary. W is None (the identity) or an array whose Jacobi
scaling is already in ``work``: None is a type to numba, so W = I compiles to kernels of its own
([`e47_identity`][statadj.solvers.e47.e47_identity]), chosen when they are compiled. The names of
the arrays are those of [`statadj.engine.state`][statadj.engine.state].
"""

from __future__ import annotations

import numpy as np

from statadj.compiled import compiled
from statadj.engine.state import (
    CONVERGED_BELOW,
    DHI,
    DLO,
    HI,
    INVALID,
    LO,
    NOT_CONVERGED,
    OK,
    T_DOT,
    T_LOWER,
    T_THETA,
    T_UPPER,
    T_W,
    T_Z,
    THETA,
    THETA_D,
    X,
    Z,
)
from statadj.qp.check import OPTIMALITY_SLACK, residuals
from statadj.scheme.adjustment import linear_term, ramped_eta
from statadj.solvers.e47 import EXTRA, e47_identity, e47_prescaled

__all__ = ["step", "account"]


@compiled(error_model="numpy", inline="always")
def account(k, h, x, its, box, buf, theta, theta_d, summary, p):
    """θ ← θ + h x (Eq. 9's Euler step, θ (n,) in place) and row p's guarantees of step k.

    ``buf`` holds θ̇±(θ_k) and the QP's bounds (rows DLO, DHI, LO, HI of
    [`BUFFERS`][statadj.engine.state.BUFFERS]), ``its`` the solve's iterations; the worst joint,
    velocity and bound violations, the iteration counts, the initial speed, the convergence time
    and the final error of ``summary[p]`` are updated.
    """
    out = summary[p]
    dlo, dhi, lo, hi = buf[DLO], buf[DHI], buf[LO], buf[HI]
    joint, velocity, bound = out.joint_violation, out.velocity_violation, out.bound_violation
    err = 0.0
    if k == 0:
        out.initial_speed = np.abs(x).max()
    for i in range(theta.shape[0]):
        v = x[i]
        velocity = max(velocity, dlo[i] - v, v - dhi[i])
        bound = max(bound, lo[i] - v, v - hi[i])
        th = theta[i] + h * v  # θ_{k+1} = θ_k + h x_k
        theta[i] = th
        joint = max(joint, box[0, i] - th, th - box[1, i])
        err = max(err, abs(th - theta_d[i]))
    out.joint_violation, out.velocity_violation, out.bound_violation = joint, velocity, bound
    out.iterations += its
    out.max_iterations = max(out.max_iterations, its)
    if np.isnan(out.convergence_time) and err < CONVERGED_BELOW:
        out.convergence_time = (k + 1) * h
    out.final_error = err


@compiled(error_model="numpy")
def step(p, k, s, cfgs, box, W, work, inputs, vectors, summary, trace, its):
    """Step k of row p at ramp s, from θ_k to θ_{k+1} in ``vectors``; returns OK or why not.

    ``work`` holds θ̇±(θ_k) (and, for an array W, its scaling). The QP's bounds (Eqs. 10, 14),
    z = λW(θ − θd), E47 (Eqs. 18–21) from the previous x or 0, the ε-KKT check of the answer
    ([`statadj.qp.check`][statadj.qp.check]), then [`account`][statadj.engine.kernels.account] and
    the record (the QP's z and W too when ``trace`` has their rows). With ``mark`` a failed
    solve is counted and the row goes on from its iterate (a projection, Eq. 20, so inside the
    box).
    """
    cfg = cfgs[0]
    n = box.shape[1]
    buf = work[n + EXTRA :]
    theta, theta_d, x = vectors[p, THETA], vectors[p, THETA_D], vectors[p, X]
    lo, hi, z = buf[LO], buf[HI], buf[Z]
    ramped_eta(theta, buf[DLO], buf[DHI], box[0], box[1], cfg.kappa, s, lo, hi)
    linear_term(inputs[p].lam, W, theta, theta_d, z)
    if not cfg.warm:
        x[:] = 0.0
    if W is None:
        n_its, converged = e47_identity(W, z, lo, hi, x, cfg.tol, cfg.max_iter, work)
    else:
        n_its, converged = e47_prescaled(W, z, lo, hi, x, cfg.tol, cfg.max_iter, work)
    status = NOT_CONVERGED
    if converged:
        violation, dual, gap, _, _, limit = residuals(
            W, z, lo, hi, x, OPTIMALITY_SLACK * cfg.eps, True
        )
        status = OK if violation <= cfg.eps and dual <= limit and gap <= limit else INVALID
    if status != OK:
        if not cfg.mark:
            return status
        out = summary[p]
        out.failures += 1
        if out.first_failure < 0:
            out.first_failure = k
    account(k, cfg.h, x, n_its, box, buf, theta, theta_d, summary, p)
    if cfg.record:  # element by element: numba's slice assignment costs a microsecond each
        for i in range(n):
            trace[T_DOT, p, k, i] = x[i]
            trace[T_LOWER, p, k, i] = lo[i]
            trace[T_UPPER, p, k, i] = hi[i]
            trace[T_THETA, p, k + 1, i] = theta[i]
        its[p, k] = n_its
        if trace.shape[0] > T_Z:  # the QP itself, asked for (state.QP_TRACE)
            _record_qp(p, k, W, z, trace)
    return OK


@compiled(error_model="numpy")
def _record_qp(p, k, W, z, trace):
    """z of row p's step k into ``trace``, and W (None: the identity) when it has W's rows."""
    n = z.shape[0]
    for i in range(n):
        trace[T_Z, p, k, i] = z[i]
    if W is not None:
        if trace.shape[0] > T_W:
            for i in range(n):
                for j in range(n):
                    trace[T_W + i, p, k, j] = W[i, j]
