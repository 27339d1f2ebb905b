"""Defect 6 of issue 20 (numbers): a duration or h whose step count overflows is one line."""

import pytest

import statadj
from statadj import InputError
from statadj.cli import EXIT_ERROR, main
from statadj.model.paper import THETA0, THETA_D

TOO_MANY = "is inf steps of h = {h} s; allowed: a positive whole multiple of h, at most 2**53 steps"


@pytest.mark.parametrize(
    "argv, head, h",
    [
        (["simulate", "--h", "5e-324"], "tau (the duration by default) = 10.0 s", "5e-324"),
        (["simulate", "--duration", "1e308"], "duration = 1e+308 s", "0.01"),
        (["pulses", "--h", "5e-324"], "tau (the duration by default) = 10.0 s", "5e-324"),
        (["pulses", "--duration", "1e308"], "duration = 1e+308 s", "0.01"),
        (["export", "--tau", "1e308"], "tau (the duration by default) = 1e+308 s", "0.01"),
        (["export", "--h", "5e-324"], "tau (the duration by default) = 10.0 s", "5e-324"),
        (["verify", "--tau", "1e308"], "row 0: duration = 1e+308 s", "0.01"),
        (["sweep", "--tau", "1e308", "--n", "1"], "tau = 1e+308 s", "0.01"),
    ],
)
def test_defect_6_an_overflowing_duration_or_h_is_one_line(tmp_path, capsys, argv, head, h):
    out = tmp_path / "out"
    if argv[0] != "simulate":
        argv = [*argv, "--out", str(out)]
    assert main(argv) == EXIT_ERROR
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"statadj: error: {head} ")
    assert TOO_MANY.format(h=h) in err
    assert not out.exists()


@pytest.mark.parametrize("kwargs", [{"h": 5e-324}, {"duration": 1e308}, {"duration": 1e16}])
def test_defect_6_the_library_refuses_an_overflowing_step_count(kwargs):
    with pytest.raises(InputError, match=r"steps of h = .* at most 2\*\*53 steps"):
        statadj.simulate(THETA0, THETA_D, **kwargs)
