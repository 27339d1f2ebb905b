"""bench_time.png (per-step time distributions), bench_accuracy.png (Situation 2 errors) and
bench_conditioning.png (E47's iterations per step against cond(W)) and
bench_clocks.png (where the time goes: interface wall time against each solver's own clock)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmarks.results import Results
from benchmarks.summary import E47_ROWS, time_shares
from statadj.io.render import pyplot, save_figure

__all__ = ["plot_times", "plot_accuracy", "plot_conditioning", "plot_clocks"]


def plot_times(traces: dict, path: Path, presets: list[str]) -> None:
    """Box plots of per-step solve time per solver (log scale), one panel per preset."""
    plt = pyplot()
    presets = [p for p in presets if any(k[1] == p for k in traces)]
    fig, axes = plt.subplots(len(presets), 1, figsize=(11, 3.2 * len(presets)), squeeze=False)
    for ax, preset in zip(axes[:, 0], presets, strict=True):
        items = sorted(
            ((s, tr["solve_time"] * 1e6) for (s, p), tr in traces.items() if p == preset),
            key=lambda kv: np.median(kv[1]),
        )
        ax.boxplot([v for _, v in items], whis=(1, 99), showfliers=False)
        ax.set_xticks(range(1, len(items) + 1), [s for s, _ in items], rotation=30, ha="right")
        ax.set_yscale("log")
        ax.set_ylabel("per-step solve time (µs)\n(e47.engine: whole run / steps)")
        ax.set_title(f"preset {preset}: Situation 2 (λ = 1, τ = 10 s), whiskers p1–p99")
        ax.grid(True, which="both", axis="y", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def plot_accuracy(traces: dict, path: Path, preset: str = "high") -> None:
    """Situation 2 per solver: max_i |θi(t) − θdi| (top) and the deviation from the exact run."""
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 8), sharex=True)
    for ax in (top, bottom):
        ax.set_prop_cycle(color=plt.cm.tab20.colors)  # one colour per solver: there are > 10
    for (solver, p), tr in sorted(traces.items()):
        if p != preset:
            continue
        style = {"label": solver, "lw": 2.5 if solver in E47_ROWS else 1.0}
        top.semilogy(tr["t"], np.maximum(tr["error"], 1e-16), **style)
        if "deviation" in tr:
            bottom.semilogy(tr["t"], np.maximum(tr["deviation"], 1e-17), **style)
    top.set_ylabel("max_i |θ_i(t) − θd_i| (rad)")
    top.set_title(f"Situation 2 (λ = 1, τ = 10 s, ramp), preset {preset}")
    bottom.set_ylabel("max_i |θ_i(t) − θ_i of exact run| (rad)\n(floored at 1e-17)")
    bottom.set_xlabel("t (s)")
    for ax in (top, bottom):
        ax.grid(True, which="both", alpha=0.3)
    bottom.legend(ncol=3, fontsize=8, loc="lower right")
    fig.tight_layout()
    save_figure(fig, path)


def plot_conditioning(results: Results, path: Path, conds: dict[str, float]) -> bool:
    """E47's mean (solid) and max (dashed) iterations per step against cond(W), per preset.

    ``conds`` maps the conditioned family's scenario names to cond(W): the measured counterpart
    of the Lemma's linear rate, whose contraction factor worsens with cond(W). Returns False (and
    writes nothing) without successful E47 runs of that family.
    """
    runs = results.of_solver("e47").on(conds).solved()
    if not len(runs):
        return False
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for preset in sorted(runs.distinct("preset")):
        at = runs.at(preset).df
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
    ax.set_xlabel("cond(W)")
    ax.set_ylabel("E47 iterations per step")
    ax.set_title("E47 on the conditioned family (Situation 2, constant SPD W)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    return True


def plot_clocks(results: Results, path: Path, preset: str = "high") -> None:
    """Per solver row at ``preset``: median step time (the interface wall time; for e47.engine
    the whole run's time over its steps) and own clock per step (log scale)."""

    plt = pyplot()
    shares = sorted(time_shares(results, preset), key=lambda t: t.wall_us)
    y = np.arange(len(shares))
    fig, ax = plt.subplots(figsize=(9, 0.32 * len(shares) + 1.5))
    step = "step time: interface wall time (e47.engine: whole run / steps)"
    ax.barh(y + 0.2, [t.wall_us for t in shares], height=0.4, label=step)
    ax.barh(y - 0.2, [t.own_us for t in shares], height=0.4, label="own clock (E47: its kernel)")
    ax.set_yticks(y, [t.solver for t in shares])
    ax.set_xscale("log")
    ax.set_xlabel("median per-step time (µs)")
    ax.set_title(f"where the time goes, preset {preset} (no second bar: no own clock)")
    ax.grid(True, which="both", axis="x", alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
