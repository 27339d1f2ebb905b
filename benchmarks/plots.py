"""bench.md's figures, each titled by what it shows: family, preset and clock.

Per family (small multiples): ``bench_time_<family>.png`` (each run's median and p99.9 step per
solver, one panel per preset), ``bench_hist_<family>.png`` (the histogram of per-step times at
``high``, panels of at most :data:`PANEL_SERIES` solvers of one kind) and one panel per family in
``bench_clocks.png`` (the outside clock against each solver's own clock). Situation 2's traces:
``bench_time.png`` and ``bench_accuracy.png``; ``bench_conditioning.png``: E47's iterations per
step against cond(W); ``bench_profile_<family>.png``: the Dolan–Moré performance profiles
(:mod:`benchmarks.profiles`), one panel per group and preset. A failed run is never dropped: it
is an ✕ at h = 10 ms, where the rankings count it, or at its failed step in time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmarks.bench_entries import E47, entry
from benchmarks.measure import HIST_EDGES_US
from benchmarks.profiles import profiles
from benchmarks.results import Results
from benchmarks.scenarios import ACCURACY_SCENARIO
from benchmarks.summary import FAIL_US, families_in, kind, rank, time_shares
from benchmarks.verdict import verdicts
from statadj.io.render import pyplot, save_figure
from statadj.model.paper import H

__all__ = [
    "ACCURACY_ORDER",
    "PANEL_SERIES",
    "STEP_CLOCK",
    "plot_times",
    "accuracy_preset",
    "plot_accuracy",
    "plot_conditioning",
    "plot_clocks",
    "plot_family_times",
    "plot_family_hist",
    "plot_profiles",
    "write_figures",
]

#: Most series (lines, histograms) one panel draws, so that its legend stays readable.
PANEL_SERIES = 8
#: The presets, most accurate first (ε of :data:`statadj.qp.presets.PRESETS`; ``default``'s
#: answers are validated at 1e-6): the accuracy figure is drawn at the first a run has.
ACCURACY_ORDER = ("high", "mid", "default", "low")
#: The clock of every step-time axis.
STEP_CLOCK = "outside clock per step (e47.engine: whole run / steps)"
#: How a failed run is drawn.
_FAILED = {"marker": "x", "color": "red", "s": 40, "zorder": 5, "gid": "failed"}


def _panels(solvers: list[str]) -> list[tuple[str, list[str]]]:
    """``solvers`` in panels of one kind (core, native, qpsolvers) and at most
    :data:`PANEL_SERIES` each, in their order: (title, solvers) per panel."""
    out = []
    for k in ("core", "native", "qpsolvers"):
        mine = [s for s in solvers if kind(s) == k]
        chunks = [mine[i : i + PANEL_SERIES] for i in range(0, len(mine), PANEL_SERIES)]
        out += [
            (k if len(chunks) == 1 else f"{k} {j}/{len(chunks)}", c)
            for j, c in enumerate(chunks, 1)
        ]
    return out


def _log_scale(ax, axis: str = "y") -> None:
    """A log scale on ``axis``; a panel whose data sit at one value (only failed runs, drawn at
    h, and the deadline line) gets a decade either side instead of singular limits."""
    lo, hi = ax.dataLim.intervaly if axis == "y" else ax.dataLim.intervalx
    if 0 < lo < np.inf and np.isclose(lo, hi, rtol=1e-9, atol=0):
        (ax.set_ylim if axis == "y" else ax.set_xlim)(lo / 10, hi * 10)
    (ax.set_yscale if axis == "y" else ax.set_xscale)("log")


def _deadline(ax, horizontal: bool = True) -> None:
    """The deadline h, where failed runs are drawn."""
    line = ax.axhline if horizontal else ax.axvline
    line(FAIL_US, color="red", lw=0.8, ls=":", label="h = 10 ms: ✕ a failed run")


def plot_times(
    traces: dict, path: Path, presets: list[str], results: Results | None = None
) -> None:
    """Box plots of Situation 2's per-step times per solver (log scale), one panel per preset;
    a solver whose Situation 2 run failed there is an ✕ at h."""
    plt = pyplot()
    presets = [p for p in presets if any(k[1] == p for k in traces)]
    fig, axes = plt.subplots(len(presets), 1, figsize=(11, 3.2 * len(presets)), squeeze=False)
    failed = _failed_runs(results, [ACCURACY_SCENARIO])
    for ax, preset in zip(axes[:, 0], presets, strict=True):
        items = sorted(
            ((s, tr["solve_time"] * 1e6) for (s, p), tr in traces.items() if p == preset),
            key=lambda kv: np.median(kv[1]),
        )
        names = [s for s, _ in items]
        names += sorted({s for s, p, _ in failed if p == preset} - set(names))
        ax.boxplot([v for _, v in items], whis=(1, 99), showfliers=False)
        for i in range(len(items), len(names)):
            ax.scatter([i + 1], [FAIL_US], **_FAILED)
        _deadline(ax)
        ax.set_xticks(range(1, len(names) + 1), names, rotation=30, ha="right")
        _log_scale(ax, "y")
        ax.set_ylabel("µs")
        ax.set_title(
            f"family paper, Situation 2 (λ = 1, τ = 10 s), preset {preset}: {STEP_CLOCK},"
            " whiskers p1–p99",
            fontsize=9,
        )
        ax.grid(True, which="both", axis="y", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def _failed_runs(results: Results | None, scenarios=None) -> list[tuple[str, str, int]]:
    """(solver, preset, failed step, −1 when unknown) of the failed runs of ``results``."""
    if results is None:
        return []
    runs = (results.on(scenarios) if scenarios is not None else results).failed()
    steps = [-1 if s != s or s is None else int(s) for s in runs.df["failed_step"].astype(float)]
    return list(zip(runs.values("solver"), runs.values("preset"), steps, strict=True))


def accuracy_preset(traces: dict) -> str | None:
    """The preset of the accuracy figure: the most accurate of :data:`ACCURACY_ORDER` that
    ``traces`` has (``high`` in the default matrix; a matrix without it has another), or None."""
    traced = {p for _, p in traces}
    return next((p for p in ACCURACY_ORDER if p in traced), None)


def plot_accuracy(
    traces: dict, path: Path, preset: str = "high", results: Results | None = None
) -> bool:
    """Situation 2 at ``preset``: max_i |θi(t) − θdi| (left) and the deviation from the exact run
    (right), one row of panels per kind of solver (at most :data:`PANEL_SERIES` lines each); a
    failed run is an ✕ at its failed step. Returns False (and draws nothing) when no run is at
    ``preset``."""
    plt = pyplot()
    failed = {s: k for s, p, k in _failed_runs(results, [ACCURACY_SCENARIO]) if p == preset}
    solvers = sorted({s for s, p in traces if p == preset} | set(failed))
    if not solvers:
        return False
    panels = _panels(solvers)
    fig, axes = plt.subplots(
        len(panels), 2, figsize=(12, 3.2 * len(panels)), sharex=True, squeeze=False
    )
    for (title, names), row in zip(panels, axes, strict=True):
        for ax in row:
            ax.set_prop_cycle(color=plt.cm.tab10.colors)
        for solver in names:
            tr = traces.get((solver, preset))
            style = {"label": solver, "lw": 2.2 if entry(solver, maybe_plugin=True).own else 1.0}
            if tr is None:  # failed: no trace, an ✕ at its step
                t = H * max(failed.get(solver, 0), 0)
                for ax in row:  # on the panel's top edge, whatever its scale
                    top = {"transform": ax.get_xaxis_transform()}
                    ax.scatter(
                        [t], [0.95], **_FAILED, **top, label=f"{solver}: failed at t = {t:g} s"
                    )
                continue
            row[0].semilogy(tr["t"], np.maximum(tr["error"], 1e-16), **style)
            row[1].semilogy(tr["t"], np.maximum(tr["deviation"], 1e-17), **style)
        row[0].set_ylabel(f"{title}\nmax_i |θ_i(t) − θd_i| (rad)")
        row[1].set_ylabel("max_i |θ_i − θ_i of exact run| (rad)\n(floored at 1e-17)")
        row[1].legend(fontsize=7, loc="lower right", ncol=2)
        for ax in row:
            ax.grid(True, which="both", alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(f"family paper, Situation 2 (λ = 1, τ = 10 s, ramp), preset {preset}")
    fig.tight_layout()
    save_figure(fig, path)
    return True


def plot_conditioning(results: Results, path: Path, conds: dict[str, float]) -> bool:
    """E47's mean (solid) and max (dashed) iterations per step against cond(W), per preset.

    ``conds`` maps the conditioned family's scenario names to cond(W): the measured counterpart
    of the Lemma's linear rate, whose contraction factor worsens with cond(W). Returns False (and
    writes nothing) without successful E47 runs of that family. A failed run is an ✕ at its
    cond(W) on the top edge.
    """
    runs = results.of_solver(E47).on(conds)
    if not len(runs.solved()):
        return False
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for preset in sorted(runs.distinct("preset")):
        at = runs.at(preset).solved().df
        at = at[at["iterations_mean"].notna()]
        pts = sorted(
            zip(
                at["scenario"].map(conds).tolist(),
                at["iterations_mean"].tolist(),
                at["iterations_max"].astype(float).tolist(),
                strict=True,
            )
        )
        if not pts:
            continue
        c, mean, most = (np.array(v) for v in zip(*pts, strict=True))
        (line,) = ax.loglog(c, mean, "o-", label=f"{preset}: mean")
        ax.loglog(c, most, "s--", color=line.get_color(), alpha=0.6, label=f"{preset}: max")
    lost = [conds[s] for s in runs.failed().values("scenario")]
    if lost:  # on the top edge
        top = {"transform": ax.get_xaxis_transform()}
        ax.scatter(lost, [0.95] * len(lost), **_FAILED, **top, label="a failed run (any preset)")
    ax.set_xlabel("cond(W)")
    ax.set_ylabel("E47 iterations per step")
    ax.set_title("family conditioned (Situation 2, constant SPD W): E47 through Solver.solve")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    return True


def plot_clocks(results: Results, path: Path, preset: str = "high") -> None:
    """One panel per family at ``preset``: per solver row, its median step time (the outside
    clock) and own clock per step (log scale); a solver with no solved run there is an ✕ at h."""
    plt = pyplot()
    at = results.at(preset)
    fams = families_in(at)
    sizes = [len(at.of_family(f).distinct("solver")) for f in fams]
    fig, axes = plt.subplots(
        len(fams),
        1,
        figsize=(9, 0.3 * sum(sizes) + 2.2 * len(fams)),
        squeeze=False,
        gridspec_kw={"height_ratios": [max(s, 1) for s in sizes]},
    )
    for ax, fam in zip(axes[:, 0], fams, strict=True):
        runs = at.of_family(fam)
        shares = sorted(time_shares(runs, preset), key=lambda t: t.wall_us)
        lost = sorted(runs.distinct("solver") - {t.solver for t in shares})
        y = np.arange(len(shares) + len(lost))
        ax.barh(y[: len(shares)] + 0.2, [t.wall_us for t in shares], height=0.4, label=STEP_CLOCK)
        own = [t.own_us for t in shares]
        ax.barh(y[: len(shares)] - 0.2, own, height=0.4, label="own clock (E47: its kernel per QP)")
        if lost:
            ax.scatter([FAIL_US] * len(lost), y[len(shares) :], **_FAILED, label="no solved run")
        ax.set_yticks(y, [t.solver for t in shares] + lost, fontsize=8)
        _log_scale(ax, "x")
        ax.set_xlabel("median per-step time (µs)")
        ax.set_title(
            f"family {fam}, preset {preset}: where the time goes (no 2nd bar: no own clock)"
        )
        ax.grid(True, which="both", axis="x", alpha=0.3)
        ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


def _ranked_order(at: Results, preset: str) -> list[str]:
    """The solvers of ``at`` in bench.md's order: the verdict's candidates as it ranks them,
    then the rest by success rate and time."""
    order: list[str] = []
    for v in verdicts(at):
        order += [st.solver for st in v.ranking if st.solver not in order]
    return order + [r.solver for r in rank(at, preset) if r.solver not in order]


def plot_family_times(results: Results, path: Path, family: str) -> bool:
    """Family ``family``, one panel per preset: per solver (in bench.md's order), each
    run's median step (●) and p99.9 step (▲), and each failed run as an ✕ at h. False (nothing
    written) when the family has no runs."""
    runs = results.of_family(family)
    presets = [p for p in ("default", "high", "mid", "low") if p in runs.distinct("preset")]
    if not presets:
        return False
    plt = pyplot()
    fig, axes = plt.subplots(len(presets), 1, figsize=(12, 3.4 * len(presets)), squeeze=False)
    for ax, preset in zip(axes[:, 0], presets, strict=True):
        at = runs.at(preset)
        order = _ranked_order(at, preset)
        x = {s: i for i, s in enumerate(order)}
        ok, bad = at.solved().df, at.failed().df
        ax.scatter(
            ok["solver"].map(x), ok["step_time_median_us"], s=12, label="a run's median step"
        )
        ax.scatter(
            ok["solver"].map(x),
            ok["step_time_p999_us"],
            s=12,
            marker="^",
            alpha=0.6,
            label="a run's p99.9 step",
        )
        ax.scatter(bad["solver"].map(x), [FAIL_US] * len(bad), **_FAILED)
        _deadline(ax)
        ax.set_xticks(range(len(order)), order, rotation=35, ha="right", fontsize=8)
        _log_scale(ax, "y")
        ax.set_ylabel("µs")
        ax.set_title(f"family {family}, preset {preset}: {STEP_CLOCK}", fontsize=10)
        ax.grid(True, which="both", axis="y", alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    save_figure(fig, path)
    return True


def step_counts(runs: Results) -> np.ndarray:
    """The per-step time counts of ``runs`` summed over their ``step_time_hist`` cells (the bins
    of :data:`~benchmarks.measure.HIST_EDGES_US`); rows without one add nothing."""
    total = np.zeros(len(HIST_EDGES_US) - 1)
    for cell in runs.values("step_time_hist"):
        counts = np.array(str(cell).split(), dtype=float) if cell == cell and cell else ()
        if len(counts) == total.size:
            total += counts
    return total


def plot_family_hist(results: Results, path: Path, family: str, preset: str = "high") -> bool:
    """Family ``family`` at ``preset``: the share of all steps of each solver's solved runs per
    bin of per-step time, in panels of one kind and at most :data:`PANEL_SERIES` solvers; a
    solver's failed runs are ✕ at h (their count in its label). False when there is nothing to
    draw (no solved run with a histogram)."""
    at = results.of_family(family).at(preset)
    solvers = [r.solver for r in rank(at, preset)]
    counts = {s: step_counts(at.of_solver(s).solved()) for s in solvers}
    if not any(c.sum() for c in counts.values()):
        return False
    plt = pyplot()
    panels = _panels(solvers)
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 3.0 * len(panels)), squeeze=False)
    for (title, names), ax in zip(panels, axes[:, 0], strict=True):
        ax.set_prop_cycle(color=plt.cm.tab10.colors)
        for i, solver in enumerate(names):
            c, lost = counts[solver], len(at.of_solver(solver).failed())
            label = solver + (f" ({lost} run{'s' * (lost > 1)} failed: ✕)" if lost else "")
            if c.sum():
                ax.stairs(
                    c / c.sum(),
                    HIST_EDGES_US,
                    label=label,
                    lw=1.6 if entry(solver, maybe_plugin=True).own else 1,
                )
            if lost:  # in the solver's colour, spread along the top so that each stays visible
                style = {**_FAILED, "color": plt.cm.tab10.colors[i]}
                ax.scatter([FAIL_US * 1.15**i], [1.0], **style, label=None if c.sum() else label)
        _deadline(ax, horizontal=False)
        _log_scale(ax, "x")
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("share of steps")
        ax.set_title(f"family {family}, preset {preset}, {title}: {STEP_CLOCK}", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(True, which="both", alpha=0.3)
    axes[-1, 0].set_xlabel("µs (bins of 4 a decade)")
    fig.tight_layout()
    save_figure(fig, path)
    return True


def plot_profiles(results: Results, path: Path, family: str) -> bool:
    """Family ``family``'s performance profiles on the outside clock, one panel per group (robot)
    and preset: ρ_s(τ) against τ (log scale) for the :data:`PANEL_SERIES` solvers with the most
    scenarios solved, then the most won. False (nothing written) when the family has no runs."""
    mine = [p for p in profiles(results) if p.group.split(" / ")[0] == family]
    if not mine:
        return False
    plt = pyplot()
    fig, axes = plt.subplots(len(mine), 1, figsize=(9, 3.2 * len(mine)), squeeze=False)
    for ax, prof in zip(axes[:, 0], mine, strict=True):
        taus = prof.taus()
        top = max(taus[-1] * 1.5, 2.0)
        grid = np.concatenate([taus, [top]])
        best = sorted(prof.ratios, key=lambda s: (-prof.rho(s, np.inf)[0], -prof.rho(s, 1)[0], s))
        for solver in best[:PANEL_SERIES]:
            ax.step(grid, prof.rho(solver, grid), where="post", label=f"{solver}")
        _log_scale(ax, "x")
        ax.set_xlim(1.0, top)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("τ (× the fastest on each scenario)")
        ax.set_ylabel("ρ_s(τ)")
        ax.set_title(
            f"{prof.group}, preset {prof.preset}: performance profile, outside clock"
            f" ({len(prof.scenarios)} scenarios; a failure is not solved)",
            fontsize=10,
        )
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    save_figure(fig, path)
    return True


def write_figures(
    results: Results, traces: dict, out: Path, presets: list[str], conds: dict[str, float]
) -> list[str]:
    """Every figure of ``results`` (and Situation 2's ``traces``) into ``out``; their names, in
    the order bench.md shows them."""
    figures = []
    if traces:
        plot_times(traces, out / "bench_time.png", presets, results)
        figures.append("bench_time.png")
        preset = accuracy_preset(traces)  # a matrix without high draws at another (issue 30)
        if preset and plot_accuracy(traces, out / "bench_accuracy.png", preset, results):
            figures.append("bench_accuracy.png")
    if plot_conditioning(results, out / "bench_conditioning.png", conds):
        figures.append("bench_conditioning.png")
    if len(results.at("high").solved()):
        plot_clocks(results, out / "bench_clocks.png")
        figures.append("bench_clocks.png")
    for fam in families_in(results):
        if plot_family_times(results, out / f"bench_time_{fam}.png", fam):
            figures.append(f"bench_time_{fam}.png")
        if plot_family_hist(results, out / f"bench_hist_{fam}.png", fam):
            figures.append(f"bench_hist_{fam}.png")
        if plot_profiles(results, out / f"bench_profile_{fam}.png", fam):
            figures.append(f"bench_profile_{fam}.png")
    return figures
