"""The replay: recorded QP sequences, per-QP minima, E47's kernel in a compiled loop (issue 10)."""

import numpy as np
import pytest

import statadj
from benchmarks import sequence_replay
from benchmarks.scenarios import conditioned_scenarios, paper_scenarios, weighted_scenarios
from benchmarks.sequence_replay import e47_kernel_times, engine_sequence, replay
from statadj.model.paper import H
from statadj.scheme.adjustment import Scheme
from statadj.solvers import e47

SITUATION_2 = {s.name: s for s in paper_scenarios()}["situation-2"]
CONDITIONED = conditioned_scenarios()[2]  # cond(W) = 1e3
WEIGHTED = weighted_scenarios()[3]


def _run(scenario, steps, engine="auto"):
    return scenario.simulate(statadj.make_solver("e47", preset="high"), steps, H, engine)


@pytest.fixture(scope="module")
def run():
    return _run(SITUATION_2, 200)


def _arrays(qps):
    return tuple(np.stack([getattr(q, f) for q in qps]) for f in ("z", "lower", "upper"))


def _scheme(scenario):
    weight = {} if scenario.weight is None else {"weight": scenario.weight_spec()}
    robot = scenario.make_robot()
    return Scheme(robot, scenario.theta_d, lam=scenario.lam, tau=scenario.tau, **weight)


def test_recorded_qps_are_the_runs_qps_bit_for_bit(run):
    scheme = _scheme(SITUATION_2)
    qps = SITUATION_2.recorded_qps(run)
    assert len(qps) == run.theta_dot.shape[0]
    assert all(q.W is qps[0].W for q in qps)  # one W array, as the scheme passes it
    for k in (0, 1, 57, len(qps) - 1):
        ref = scheme.qp(run.t[k], run.theta[k])
        for a, b in ((qps[k].z, ref.z), (qps[k].lower, ref.lower), (qps[k].upper, ref.upper)):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("scenario", [CONDITIONED, WEIGHTED], ids=["constant W", "W = M(θ)"])
def test_recorded_qps_carry_the_runs_w(scenario):
    # Not W = I: the kernel time and the checks of a weighted run are on its own QPs.
    traj = _run(scenario, 60)
    scheme = _scheme(scenario)
    qps = scenario.recorded_qps(traj)
    assert all(q.W is qps[0].W for q in qps) == (scenario.weight != "inertia")
    for k in (0, 1, 30, 59):
        ref = scheme.qp(traj.t[k], traj.theta[k])
        np.testing.assert_allclose(qps[k].W, ref.W, rtol=1e-14, atol=0)
        np.testing.assert_allclose(qps[k].z, ref.z, rtol=1e-12, atol=1e-15)
        np.testing.assert_array_equal(qps[k].lower, ref.lower)
        np.testing.assert_array_equal(qps[k].upper, ref.upper)


def test_the_engines_kernel_is_chosen_by_the_kind_of_w(run):
    qps = SITUATION_2.recorded_qps(run)[:5]
    kernel, W, _ = engine_sequence(qps, "identity")
    assert kernel is e47.e47_identity and W.shape == (1, 6, 6)
    weighted = WEIGHTED.recorded_qps(_run(WEIGHTED, 5))
    kernel, W, _ = engine_sequence(weighted, "inertia")  # one W per step, scaled every step
    assert kernel is e47.e47_kernel and W.shape == (5, 6, 6)
    np.testing.assert_array_equal(W[3], weighted[3].W)
    conditioned = CONDITIONED.recorded_qps(_run(CONDITIONED, 5))
    kernel, W, _ = engine_sequence(conditioned, "constant")  # scaled once, as the engine does
    assert kernel is e47.e47_prescaled and W.shape == (1, 6, 6)
    with pytest.raises(statadj.InputError, match="unknown W kind 'diagonal'"):
        engine_sequence(qps, "diagonal")


def _answers(qps, kind, kernel=None):
    """The sequence's answers through :func:`engine_sequence`'s kernel (or ``kernel``)."""
    chosen, W, scratch = engine_sequence(qps, kind)
    solver = statadj.make_solver("e47", preset="high")
    z, lower, upper = _arrays(qps)
    x, out = np.zeros(z.shape[1]), np.empty_like(z)
    for k in range(z.shape[0]):  # each QP from the previous answer, as the engine runs them
        Wk = W[k if W.shape[0] > 1 else 0]
        (kernel or chosen)(Wk, z[k], lower[k], upper[k], x, solver.tol, solver.max_iter, scratch)
        out[k] = x
    return out


def test_both_kernels_give_the_runs_answers_on_w_identity(run):
    qps = SITUATION_2.recorded_qps(run)
    identity = _answers(qps, "identity")
    general = _answers(qps, "identity", kernel=e47.e47_kernel)
    np.testing.assert_array_equal(identity, general)  # the same iterates, bit for bit
    np.testing.assert_array_equal(identity, run.theta_dot)  # the engine's, from the same starts
    looped = _run(SITUATION_2, 200, engine="stepwise")  # E47Solver.solve step by step
    np.testing.assert_array_equal(general, looped.theta_dot)


def test_general_kernel_on_a_weighted_runs_qps_gives_its_answers():
    # The recorded QPs are those the engine's kernel solved (M(θ_k) as it computed it): the
    # replayed kernel's answers are the run's bit for bit.
    traj = _run(WEIGHTED, 60)
    x = _answers(WEIGHTED.recorded_qps(traj), traj.params["weight"])
    np.testing.assert_array_equal(x, traj.theta_dot)


@pytest.mark.parametrize("scenario", [SITUATION_2, CONDITIONED])
def test_kernel_times_run_the_engines_kernel_per_qp_of_the_run(monkeypatch, scenario):
    traj = _run(scenario, 40)
    kind = traj.params["weight"]  # what the bench passes as the kind
    qps = scenario.recorded_qps(traj)
    kernel, W, _ = engine_sequence(qps, kind)
    calls = []

    def spy(*args):
        calls.append(args[0])
        return kernel(*args)

    monkeypatch.setattr(
        sequence_replay, "engine_sequence", lambda q, k: (spy, *engine_sequence(q, k)[1:])
    )
    solver = statadj.make_solver("e47", preset="high")
    per_qp = e47_kernel_times(qps, kind, solver.tol, solver.max_iter, repeats=2)
    assert per_qp.shape == (40,) and (per_qp > 0).all() and (per_qp < 1e-3).all()
    assert len(calls) == 1 + 2 * 40  # compiled first, then one call per QP per pass
    np.testing.assert_array_equal(calls[-1], W[0])  # the run's own (one) W
    assert e47_kernel_times([], kind, solver.tol, solver.max_iter, repeats=2).size == 0


@pytest.mark.parametrize("name", ["daqp.native", "quadprog.native", "exact"])
def test_replay_keeps_per_qp_minima_of_each_clock(run, name):
    if name not in statadj.available_solvers():
        pytest.skip(f"{name} is not installed")
    qps = SITUATION_2.recorded_qps(run)[:50]
    rep = replay(name, "high", qps, repeats=3)
    assert rep.repeats == 3 and rep.failures == 0
    assert rep.wall.shape == (50,) and (rep.wall > 0).all() and np.isfinite(rep.wall).all()
    if name == "daqp.native":  # DAQP keeps a clock of its own, inside the interface's
        assert np.isfinite(rep.backend).all() and (rep.backend <= rep.wall).all()
    else:
        assert np.isnan(rep.backend).all()


class _Logged(statadj.Solver):
    """The exact clip (W = I), logging each call; raises ``error`` on the QPs of ``fails``."""

    name = "logged"
    warm_starts = False

    def __init__(self, preset="default", log=None, fails=(), error=RuntimeError):
        self.preset, self.log, self.fails, self.error, self.k = preset, log, set(fails), error, 0

    def reset(self):
        self.k = 0

    def solve(self, qp):
        k, self.k = self.k, self.k + 1
        self.log.append(("solve", k))
        if k in self.fails:
            raise self.error(f"fails on QP {k}")
        x = np.clip(-qp.z, qp.lower, qp.upper)
        return statadj.QPResult(x, 1, statadj.Status.SOLVED, 1e-6, backend_time=1e-6)


def _logged(monkeypatch, **kwargs):
    from statadj.solvers import SolverSpec
    from tests.solver_registry import with_solvers

    log: list = []
    factory = lambda preset="default": _Logged(preset, log, **kwargs)  # noqa: E731
    with_solvers(monkeypatch, SolverSpec("logged", factory, "statadj", "numpy", description="t"))
    return log


def _identity_qps(k):
    rng = np.random.default_rng(5)
    W = np.eye(3)
    return [statadj.BoundQP(W, rng.normal(size=3), -np.ones(3), np.ones(3)) for _ in range(k)]


def test_replay_checks_a_pass_only_after_its_last_call(monkeypatch):
    """A hot loop: no check runs between two calls of the solver, as in a user's own loop."""
    log = _logged(monkeypatch)
    checked = sequence_replay.check_answer

    def check(result, qp, eps, *, solver, step=None):
        log.append(("check", step))
        return checked(result, qp, eps, solver=solver, step=step)

    monkeypatch.setattr(sequence_replay, "check_answer", check)
    rep = replay("logged", "high", _identity_qps(4), repeats=2)
    assert rep.failures == 0 and np.isfinite(rep.wall).all()
    one_pass = [("solve", k) for k in range(4)] + [("check", k) for k in range(4)]
    assert log == one_pass * 2


def test_a_call_that_raises_is_a_failure_of_the_pass_which_goes_on(monkeypatch):
    _logged(monkeypatch, fails={1, 3})
    rep = replay("logged", "high", _identity_qps(5), repeats=2)
    assert rep.failures == 2
    assert np.isnan(rep.wall[[1, 3]]).all() and np.isfinite(rep.wall[[0, 2, 4]]).all()
    np.testing.assert_allclose(rep.backend[[0, 2, 4]], 1e-6)


def test_statadjs_own_error_in_a_pass_is_raised(monkeypatch):
    _logged(monkeypatch, fails={2}, error=statadj.InputError)
    with pytest.raises(statadj.InputError, match="fails on QP 2"):
        replay("logged", "high", _identity_qps(4), repeats=1)
