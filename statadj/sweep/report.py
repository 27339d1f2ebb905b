"""``sweep.md`` and ``sweep.png``: per grid point, the final error, convergence time, E47
iterations and guarantee violations of a :func:`statadj.sweep` run."""

from __future__ import annotations

import os
import platform
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from statadj.io.render import md_table, pyplot, save_figure
from statadj.runs.batch import CONVERGED_BELOW
from statadj.sweep.grid import GRID_AXES, SweepSpec
from statadj.sweep.run import SweepResult
from statadj.sweep.store import iter_chunks
from statadj.verify import checks

__all__ = ["per_point", "to_markdown", "plot", "write"]

#: Columns the report reads (a sweep's other columns stay on disk).
_NEEDED = [
    "grid_point",
    "final_error",
    "convergence_time",
    "iterations",
    "max_iterations",
    "n_steps",
    "joint_violation",
    "velocity_violation",
    "bound_violation",
    "initial_speed",
    "failures",
]


def _violating(frame, spec: SweepSpec) -> np.ndarray:
    """Rows breaking any guarantee, with the slack of :func:`statadj.verify.checks`."""
    summary = SimpleNamespace(**{c: frame[c].to_numpy() for c in _NEEDED})
    batch = SimpleNamespace(summary=summary, h=spec.h, tol=spec.tol, ramp=spec.ramp, m=len(frame))
    return np.logical_or.reduce([c.failed for c in checks(batch)])


def per_point(frames, spec: SweepSpec):
    """One row per grid point: its values and the statistics of its rows (a DataFrame).

    ``frames`` is a DataFrame of rows, or an iterable of them in row order
    (:func:`statadj.sweep.store.iter_chunks`): a grid point's rows are consecutive (row r is
    point r // n), so each point is summarised as soon as its last row is read, and memory holds
    one point's rows and one chunk, however large the sweep.

    Columns: the grid axes, ``rows``, ``final_error_median`` / ``_max`` (rad),
    ``converged`` (fraction below :data:`CONVERGED_BELOW` within τ), ``convergence_time_median``
    / ``_p95`` (s, over converged rows), ``iterations_per_solve`` (mean),
    ``max_iterations`` (most at one step), ``violating`` (rows breaking a guarantee),
    ``worst_violation`` (largest joint (rad), VJVL or bound (rad/s) excursion).
    """
    import pandas as pd

    if isinstance(frames, pd.DataFrame):
        frames = [frames]
    out = []
    pending = None
    for frame in frames:
        pending = frame if pending is None else pd.concat([pending, frame], ignore_index=True)
        complete = (int(pending["row"].max()) + 1) // spec.n  # points below are all read
        done = pending["grid_point"] < complete
        out += _summaries(pending[done], spec)
        pending = pending[~done]
    if pending is not None:
        out += _summaries(pending, spec)  # points whose last rows are missing from the folder
    return pd.DataFrame(out)


def _summaries(frame, spec: SweepSpec) -> list[dict]:
    """The :func:`per_point` rows of the grid points in ``frame``."""
    frame = frame.assign(
        violating=_violating(frame, spec),
        worst=frame[["joint_violation", "velocity_violation", "bound_violation"]].max(axis=1),
        its=frame["iterations"] / frame["n_steps"],
    )
    points = spec.points
    out = []
    for g, rows in frame.groupby("grid_point", sort=True):
        conv = rows["convergence_time"].dropna()
        out.append(
            {
                **points[int(g)],
                "rows": len(rows),
                "final_error_median": rows["final_error"].median(),
                "final_error_max": rows["final_error"].max(),
                "converged": len(conv) / len(rows),
                "convergence_time_median": conv.median() if len(conv) else np.nan,
                "convergence_time_p95": conv.quantile(0.95) if len(conv) else np.nan,
                "iterations_per_solve": rows["its"].mean(),
                "max_iterations": int(rows["max_iterations"].max()),
                "violating": int(rows["violating"].sum()),
                "worst_violation": rows["worst"].max(),
            }
        )
    return out


def _command(spec: SweepSpec, result: SweepResult) -> str:
    """The ``statadj sweep`` command of this sweep, written from the CLI parser."""
    from statadj.cli.command import command_line  # here: the CLI imports this module

    grid = {name: list(values) for name, values in spec.grid}
    values = {"n": spec.n, **grid, "seed": spec.seed, "chunk": spec.chunk, "h": spec.h}
    values.update(ramp=spec.ramp, tol=spec.tol, max_iter=spec.max_iter)
    if result.where.startswith("local"):
        values["cluster"] = result.where
    elif result.where != "in-process":
        values["scheduler"] = result.where
    values["out"] = "DIR"
    return command_line("sweep", values, always=("n", *grid, "seed", "chunk", "out"))


def to_markdown(
    result: SweepResult, points, figure: str = "sweep.png", extra: str = "", command: str = ""
) -> str:
    """The report of ``result``, whose per-grid-point table is ``points`` (:func:`per_point`).

    ``extra`` is appended (Markdown); ``command`` replaces the ``statadj sweep`` command line
    that the report names as its source (for a report written by another program).
    """
    spec = result.spec
    lines = [
        "# Parameter sweep of the state-adjustment scheme",
        "",
        f"Generated by `{command or _command(spec, result)}`.",
        "",
        f"{len(points)} grid points × {spec.n} random start/goal pairs = {spec.rows:,} "
        f"adjustments of the MDPR arm, in {spec.chunks} chunks of ≤ {spec.chunk} rows. "
        f"θ(0), θd ~ U[θ−, θ+] per joint, pair j drawn by `default_rng([{spec.seed}, j])`, the "
        f"same pairs at every grid point; h = {spec.h:g} s, ramp {'on' if spec.ramp else 'off'}, "
        f"each run lasts its τ; batched E47 (Eqs. 18–21), tol ‖E‖₂ ≤ {spec.tol:g}.",
        "",
        "## Per grid point",
        "",
    ]
    lines += _point_table(points, spec)
    total_bad = int(points["violating"].sum())
    lines += [
        "",
        f"Converged: first ‖θ − θd‖∞ < {CONVERGED_BELOW:g} rad within τ; the times are over the "
        "converged rows. Violating: rows where θ left [θ−, θ+] by more than h·tol, θ̇ left the "
        "VJVL (Eqs. 15–16) or the ramped bounds (Eqs. 10, 14) by more than tol, θ̇(0) ≠ 0 with "
        f"the ramp, or an E47 solve missed tol (as `statadj verify` checks): **{total_bad}** in "
        "all.",
        "",
        f"![per grid point]({figure})",
        "",
        "## This run",
        "",
    ]
    lines += md_table(["quantity", "value"], _run_cells(result))
    lines += [
        "",
        f"Machine: {platform.machine()}, {os.cpu_count()} CPU(s), Python "
        f"{platform.python_version()}, numpy {np.__version__}.",
    ]
    if extra:
        lines += ["", extra.rstrip()]
    return "\n".join(lines) + "\n"


def _point_table(points, spec: SweepSpec) -> list[str]:
    """The per-grid-point table of :func:`to_markdown`."""
    axes = {a.name: a for a in GRID_AXES}
    header = [f"{name} ({axes[name].unit})" for name, _ in spec.grid]
    header += ["rows", "final error median / max (rad)", "converged"]
    header += ["conv. time median / p95 (s)", "E47 its per solve", "max its", "violating"]
    cells = []
    for _, p in points.iterrows():
        conv = (
            f"{p.convergence_time_median:.2f} / {p.convergence_time_p95:.2f}"
            if np.isfinite(p.convergence_time_median)
            else "–"
        )
        cells.append(
            [f"{p[name]:g}" for name, _ in spec.grid]
            + [str(int(p.rows)), f"{p.final_error_median:.2e} / {p.final_error_max:.2e}"]
            + [f"{100 * p.converged:.0f}%", conv, f"{p.iterations_per_solve:.1f}"]
            + [str(int(p.max_iterations)), str(int(p.violating)), f"{p.worst_violation:.1e}"]
        )
    return md_table(header + ["worst (rad, rad/s)"], cells)


def _run_cells(result: SweepResult) -> list[list[str]]:
    """The rows of the "This run" table: where and how fast the sweep ran."""
    cells = [
        ["where", f"{result.where} ({result.workers} worker process(es))"],
        ["chunks computed / skipped (already on disk)", f"{result.written} / {result.skipped}"],
        ["rows computed", f"{result.rows_computed:,}"],
        ["QP solves", f"{result.solves:,}"],
        ["wall time (first chunk submitted to last written)", f"{result.wall_time:.2f} s"],
    ]
    if result.wall_time > 0 and result.rows_computed:
        cells += [
            ["adjustments per second", f"{result.rows_computed / result.wall_time:,.0f}"],
            ["QP solves per second", f"{result.solves / result.wall_time:,.0f}"],
        ]
    if result.startup_time:
        cells.append(
            ["LocalCluster start-up (not in the wall time)", f"{result.startup_time:.1f} s"]
        )
    return cells


def plot(points, spec: SweepSpec, path: str | Path):
    """Four panels against the first axis with several values, one line per other combination."""
    plt = pyplot()
    names = [name for name, _ in spec.grid]
    varied = [name for name, values in spec.grid if len(values) > 1]
    x = varied[0] if varied else names[0]
    others = [name for name in names if name != x]
    unit = {a.name: a.unit for a in GRID_AXES}[x]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    panels = [
        ("final_error_median", "median final error ‖θ(T) − θd‖∞ (rad)", True),
        ("convergence_time_median", "median convergence time of the converged rows (s)", False),
        ("iterations_per_solve", "E47 iterations per solve (mean)", False),
        ("worst_violation", "worst excursion (rad, rad/s); 0 drawn at 1e-18", True),
    ]
    groups = points.groupby(others, sort=False) if others else [((), points)]
    for key, rows in groups:
        key = key if isinstance(key, tuple) else (key,)
        label = ", ".join(f"{n} = {v:g}" for n, v in zip(others, key, strict=True)) or None
        rows = rows.sort_values(x)
        for ax, (col, _, log) in zip(axes.flat, panels, strict=True):
            y = rows[col].to_numpy(dtype=float)
            ax.plot(rows[x], np.maximum(y, 1e-18) if log else y, "o-", label=label)
    for ax, (_, title, log) in zip(axes.flat, panels, strict=True):
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(f"{x} ({unit})")
        if log:
            ax.set_yscale("log")
    if others:
        axes.flat[0].legend(fontsize=8)
    fig.suptitle(f"{spec.rows:,} adjustments: {len(points)} grid points × {spec.n} pairs")
    return save_figure(fig, path)


def write(
    result: SweepResult, report: str | Path | None = None, extra: str = "", command: str = ""
) -> tuple[Path, Path]:
    """Write ``sweep.md`` and ``sweep.png`` into ``report`` (default: the sweep's folder).

    ``extra`` and ``command`` as in :func:`to_markdown`.
    """
    out = Path(report) if report is not None else result.out
    out.mkdir(parents=True, exist_ok=True)
    points = per_point(iter_chunks(result.out, columns=_NEEDED), result.spec)
    png = plot(points, result.spec, out / "sweep.png")
    md = out / "sweep.md"
    md.write_text(to_markdown(result, points, png.name, extra, command), encoding="utf-8")
    return md, png
