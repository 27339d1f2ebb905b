"""bench.md's figures say what they show (issue 22, item 7): one figure (or panel) per family,
titled by family, preset and clock; a failed run drawn as an ✕, never dropped; at most 8 series a
panel."""

import numpy as np
import pytest

from benchmarks import plots
from benchmarks.measure import step_histogram
from benchmarks.results import Results

pytest.importorskip("matplotlib")

SOLVERS = ["e47", "daqp.native", "osqp.native", "osqp", "daqp", "cvxopt", "ecos", "scs"]
SOLVERS += ["clarabel", "kvxopt", "piqp", "qpalm"]  # 10 qpsolvers rows: two panels


def _row(solver, scenario, family, preset, median_us, ok=True):
    rng = np.random.default_rng(len(solver) + len(scenario))
    steps = rng.lognormal(np.log(median_us * 1e-6), 0.2, 50)
    row = {
        "solver": solver,
        "preset": preset,
        "scenario": scenario,
        "family": family,
        "n_steps": 50,
        "package": "p",
        "version": "1",
        "success": ok,
        "failure": "" if ok else "solver 'x' at step 3: returned status 'failed'",
        "failed_step": None if ok else 3,
        "claimed_but_invalid": False,
    }
    if ok:
        row.update(
            step_time_median_us=float(np.median(steps) * 1e6),
            step_time_p999_us=float(np.percentile(steps, 99.9) * 1e6),
            step_time_max_us=float(steps.max() * 1e6),
            step_time_hist=step_histogram(steps),
            run_time_s=0.01,
            deadline_misses=0,
            clock="c" if solver.endswith(".native") else "",
            backend_time_median_us=median_us / 2 if solver.endswith(".native") else None,
        )
    return row


@pytest.fixture
def results():
    rows = []
    # fr3: a family beyond FAMILIES, as a robot's own run (--robot) has.
    for family, scenario in (("paper", "situation-2"), ("fr3", "fr3-1"), ("urdf", "panda-1")):
        for preset in ("high", "low"):
            for i, solver in enumerate(SOLVERS):
                rows.append(_row(solver, scenario, family, preset, 2.0 * (i + 1)))
            rows.append(_row("ecos", scenario + "-b", family, preset, 1.0, ok=False))
    return Results.from_rows(rows)


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plots would save, by file name, instead of saving them."""
    figures = {}
    monkeypatch.setattr(plots, "save_figure", lambda fig, path: figures.setdefault(path.name, fig))
    return figures


def _crosses(fig) -> int:
    """How many ✕ (failed runs) the figure draws."""
    return sum(
        len(c.get_offsets()) for ax in fig.axes for c in ax.collections if c.get_gid() == "failed"
    )


def test_panels_hold_one_kind_and_at_most_8_series():
    panels = plots._panels(SOLVERS + ["e47.engine", "qpalm.native"])
    assert [t for t, _ in panels] == ["core", "native", "qpsolvers 1/2", "qpsolvers 2/2"]
    assert all(len(names) <= plots.PANEL_SERIES for _, names in panels)
    assert sorted(n for _, names in panels for n in names) == sorted(
        SOLVERS + ["e47.engine", "qpalm.native"]
    )


def test_every_family_has_its_figures_titled_and_its_failures_drawn(results, drawn, tmp_path):
    names = plots.write_figures(results, {}, tmp_path, ["high", "low"], {})
    for family in ("paper", "fr3", "urdf"):
        assert f"bench_time_{family}.png" in names and f"bench_hist_{family}.png" in names
        times = drawn[f"bench_time_{family}.png"]
        titles = [ax.get_title() for ax in times.axes]
        assert titles == [
            f"family {family}, preset {p}: {plots.STEP_CLOCK}" for p in ("high", "low")
        ]
        assert _crosses(times) == 2  # one failed run a preset: an ✕ at h, not dropped
        hist = drawn[f"bench_hist_{family}.png"]
        assert _crosses(hist) == 1 and all(
            f"family {family}, preset high" in ax.get_title() for ax in hist.axes
        )
        for ax in hist.axes:
            assert len(ax.get_legend().get_texts()) <= plots.PANEL_SERIES + 1  # + the deadline
    assert "bench_time_conditioned.png" not in names  # no runs of that family here


def test_bench_clocks_has_a_panel_per_family_with_its_failures(results, drawn, tmp_path):
    plots.plot_clocks(results, tmp_path / "bench_clocks.png")
    fig = drawn["bench_clocks.png"]
    assert [ax.get_title().split(",")[0] for ax in fig.axes] == [
        "family paper",
        "family urdf",
        "family fr3",
    ]
    # ecos solved some runs of each family, so it has bars; a solver with none is an ✕ at h.
    only_failed = Results.from_rows(
        [_row("highs", "s", "urdf", "high", 1.0, ok=False), _row("e47", "s", "urdf", "high", 2.0)]
    )
    plots.plot_clocks(only_failed, tmp_path / "c2.png")
    (ax,) = drawn["c2.png"].axes
    assert _crosses(drawn["c2.png"]) == 1 and "highs" in [
        t.get_text() for t in ax.get_yticklabels()
    ]


def test_a_panel_whose_runs_all_failed_draws_its_crosses_without_a_warning(tmp_path):
    """Such a panel holds one value (h, where a failed run is drawn, and the deadline line): it
    gets a decade either side, not matplotlib's singular-limits warning. The times figure of a
    family whose every run failed; the histogram's natives panel when only e47 solved."""
    import warnings

    natives = [
        _row(s, "cond-1", "doomed", "high", 1.0, ok=False) for s in ("daqp.native", "osqp.native")
    ]
    doomed = Results.from_rows([_row("e47", "cond-1", "doomed", "high", 1.0, ok=False), *natives])
    half = Results.from_rows([_row("e47", "cond-1", "doomed", "high", 1.0), *natives])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert plots.plot_family_times(doomed, tmp_path / "t.png", "doomed")
        assert plots.plot_family_hist(half, tmp_path / "h.png", "doomed")
    assert (tmp_path / "t.png").stat().st_size > 0 and (tmp_path / "h.png").stat().st_size > 0
