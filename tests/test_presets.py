"""Accuracy presets: names, the option table, and how simulate and the CLI take them."""

import numpy as np
import pytest

import statadj
from statadj import InputError
from statadj.cli import main
from statadj.model.paper import THETA0, THETA_D
from statadj.qp.presets import PRESETS, acceptance, check_preset
from statadj.solvers.backends import BACKENDS, backend_options
from statadj.solvers.backends.ecos_ import ECOS_DEFAULT_GAP


def test_preset_table():
    assert PRESETS == {"default": None, "high": 1e-9, "mid": 1e-6, "low": 1e-3}
    assert [acceptance(p) for p in PRESETS] == [1e-6, 1e-9, 1e-6, 1e-3]


@pytest.mark.parametrize("bad", ["nope", "", None, 1e-9, "HIGH"])
def test_unknown_preset_lists_the_allowed_names(bad):
    with pytest.raises(InputError, match="allowed: default, high, mid, low"):
        check_preset(bad)


@pytest.mark.parametrize("backend", sorted(BACKENDS))
def test_every_backend_gets_eps_and_zero_relative_tolerance(backend):
    assert backend_options(backend, "default") == {}
    options = backend_options(backend, "high")
    if backend in ("quadprog", "pyqpmad"):  # exact active-set methods: no tolerance to set
        assert options == {}
        return
    tolerances = {k: v for k, v in options.items() if k != "check_duality_gap"}
    values = set(tolerances.values())
    assert 1e-9 in values and values <= {1e-9, 0.0}
    low = {k: v for k, v in backend_options(backend, "low").items() if k != "check_duality_gap"}
    if backend == "ecos":  # its gap tolerances only ever tighten from its defaults
        assert low == {"feastol": 1e-3, "abstol": ECOS_DEFAULT_GAP, "reltol": ECOS_DEFAULT_GAP}
    else:
        assert set(low.values()) <= {1e-3, 0.0}


@pytest.mark.parametrize("preset", ["high", "mid", "low"])
@pytest.mark.parametrize("backend", ["proxqp", "piqp"])
def test_proxqp_and_piqp_check_the_duality_gap_at_every_non_default_preset(backend, preset):
    # Without it, their eps_duality_gap_* options have no effect (qpbenchmark sets it too).
    assert backend_options(backend, preset)["check_duality_gap"] is True
    assert "check_duality_gap" not in backend_options(backend, "default")
    for name in (backend, f"{backend}.native"):
        solver = statadj.make_solver(name, preset=preset)
        options = solver.options if hasattr(solver, "options") else solver.settings
        assert options["check_duality_gap"] is True


@pytest.mark.parametrize("preset", ["high", "mid", "low"])
def test_ecos_options_only_tighten_its_defaults(preset):
    options = backend_options("ecos", preset)
    assert options["feastol"] == PRESETS[preset]
    assert options["abstol"] <= ECOS_DEFAULT_GAP and options["reltol"] <= ECOS_DEFAULT_GAP


def test_e47_tol_follows_the_preset_and_explicit_options_win():
    assert statadj.make_solver("e47").tol == 1e-10
    assert statadj.make_solver("e47", preset="low").tol == 1e-3
    assert statadj.make_solver("e47", preset="low", tol=1e-7).tol == 1e-7
    assert statadj.make_solver("e47", preset="mid").preset == "mid"


def test_simulate_preset_by_name_and_instance():
    traj = statadj.simulate(THETA0, THETA_D, duration=1.0, solver="e47", preset="low")
    assert traj.params["preset"] == "low"
    high = statadj.make_solver("e47", preset="high")
    for preset in ("default", "high"):
        traj = statadj.simulate(THETA0, THETA_D, duration=1.0, solver=high, preset=preset)
        assert traj.params["preset"] == "high"
    with pytest.raises(InputError, match="built with preset 'high', not 'low'"):
        statadj.simulate(THETA0, THETA_D, solver=high, preset="low")
    with pytest.raises(InputError, match="unknown preset"):
        statadj.simulate(THETA0, THETA_D, preset="fast")


def test_low_preset_is_less_accurate_than_high():
    exact = statadj.simulate(THETA0, THETA_D, solver="exact", duration=2.0)
    err = {
        p: np.abs(statadj.simulate(THETA0, THETA_D, preset=p, duration=2.0).theta - exact.theta)
        for p in ("low", "high")
    }
    assert err["high"].max() < 1e-9 < err["low"].max()


def test_cli_preset(capsys):
    assert main(["simulate", "--preset", "high", "--duration", "1"]) == 0
    assert "(preset high)" in capsys.readouterr().out
    assert main(["simulate", "--preset", "ultra"]) == 2
    assert "allowed: default, high, mid, low" in capsys.readouterr().err
