"""The report's figures: Figs. 2–11 of the paper, regenerated from statadj's runs.

Each function takes the :class:`~reproduce.runs.Runs` and the output folder, writes one PNG
(:func:`statadj.io.render.save_figure`, cropped to its content) and returns its path.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reproduce.runs import EXPERIMENT, FIG_2, FIG_3, SITUATION_2, SITUATIONS, Runs
from statadj import MDPR, Trajectory
from statadj.io.render import pyplot, save_figure
from statadj.model.paper import TAU_TRAPEZOID

plt = pyplot()
#: matplotlib's default colour cycle: joint i (or method i) is drawn in COLORS[i].
COLORS = plt.rcParams["axes.prop_cycle"].by_key()["color"]


def run_title(key: tuple[float, float]) -> str:
    """``λ = …, τ = … s`` of the run keyed (λ, τ)."""
    lam, tau = key
    return f"λ = {lam:g}, τ = {tau:g} s"


def binding(traj: Trajectory, tol: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """Which joints' lower and upper bounds are active at some step k ≥ 1, shape (n,) each.

    Step 0 is left out: with the ramp both bounds are 0 there and bind trivially.
    """
    x = traj.theta_dot[1:]
    lo = (np.abs(x - traj.lower[1:]) <= tol) & (traj.lower[1:] != traj.upper[1:])
    hi = (np.abs(x - traj.upper[1:]) <= tol) & (traj.lower[1:] != traj.upper[1:])
    return lo.any(axis=0), hi.any(axis=0)


def profiles(traj: Trajectory, title: str, path: Path, *, bounds: bool = True) -> Path:
    """θ(t) (left) and θ̇(t) (right) of every joint, with the bounds drawn where they bind."""
    fig, (ax_th, ax_v) = plt.subplots(1, 2, figsize=(12, 4.4))
    t = traj.t
    for i in range(traj.n):
        c = COLORS[i % len(COLORS)]
        ax_th.plot(t, traj.theta[:, i], color=c, label=f"θ{i + 1}")
        ax_th.axhline(traj.theta_d[i], color=c, lw=0.6, ls=":")
        ax_v.step(t[:-1], traj.theta_dot[:, i], where="post", color=c, label=f"θ̇{i + 1}")
    span = [traj.theta_dot.min(), traj.theta_dot.max()]
    if bounds:
        lo, hi = binding(traj)
        for i in range(traj.n):
            c = COLORS[i % len(COLORS)]
            for active, bound, sign in ((lo[i], traj.lower, "−"), (hi[i], traj.upper, "+")):
                if active:
                    label = f"bound x{i + 1}{sign}(t) (binds)"
                    ax_v.step(
                        t[:-1], bound[:, i], where="post", color=c, lw=1.0, ls="--", label=label
                    )
    pad = 0.08 * (span[1] - span[0]) or 0.1
    ax_v.set_ylim(span[0] - pad, span[1] + pad)
    ax_th.set(xlabel="t (s)", ylabel="θ (rad)", title="joint angles (dotted: θd)")
    ax_v.set(xlabel="t (s)", ylabel="θ̇ (rad/s)", title="joint velocities")
    ax_th.legend(ncol=2, fontsize=8)
    ax_v.legend(ncol=2, fontsize=8, loc="best")
    for ax in (ax_th, ax_v):
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return save_figure(fig, path, tight=True)


def fig02(runs: Runs, out: Path) -> Path:
    title = f"Fig. 2: no ramp (Eqs. 11–12), {run_title(FIG_2)}"
    return profiles(runs.no_ramp[FIG_2], title, out / "fig02.png")


def fig03(runs: Runs, out: Path) -> Path:
    title = f"Fig. 3: no ramp, {run_title(FIG_3)} (θ̇3–6 start clamped at the VJVL)"
    return profiles(runs.no_ramp[FIG_3], title, out / "fig03.png")


def fig04(runs: Runs, out: Path) -> Path:
    """The planar arm at sampled instants (left) and the paths of its joints (right)."""
    traj = runs.ramp[SITUATION_2]
    robot = MDPR()
    xy = robot.forward_kinematics(traj.theta)  # (N+1, 7, 2)
    fig, (ax_arm, ax_path) = plt.subplots(1, 2, figsize=(12, 5.2))
    step = round(0.25 / traj.params["h"])
    frames = list(range(0, traj.t.size, step))
    cmap = plt.get_cmap("viridis")
    for k in frames:
        color = cmap(traj.t[k] / traj.t[-1])
        ax_arm.plot(xy[k, :, 0], xy[k, :, 1], "-o", color=color, lw=0.9, ms=2)
    ax_arm.plot(xy[:, -1, 0], xy[:, -1, 1], color="k", lw=1.2, label="end-effector path")
    mid = traj.t.size // 8
    arrow = {"arrowstyle": "->", "color": "k", "lw": 1.5}
    ax_arm.annotate("", xy=xy[mid + 5, -1], xytext=xy[mid, -1], arrowprops=arrow)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, traj.t[-1]))
    fig.colorbar(sm, ax=ax_arm, label="t (s)")
    every = f"the arm every {step * traj.params['h']:g} s"
    ax_arm.set(xlabel="x (m)", ylabel="y (m)", aspect="equal", title=every)
    ax_arm.legend(loc="lower left", fontsize=8)
    for j in range(1, xy.shape[1]):
        label = "end effector" if j == xy.shape[1] - 1 else f"joint {j + 1}"
        ax_path.plot(xy[:, j, 0], xy[:, j, 1], color=COLORS[j % len(COLORS)], label=label)
        ax_path.plot(*xy[0, j], "o", color=COLORS[j % len(COLORS)], ms=4)
    ax_path.plot(xy[0, :, 0], xy[0, :, 1], "k--", lw=0.7, label="θ(0)")
    ax_path.plot(xy[-1, :, 0], xy[-1, :, 1], "k-", lw=0.9, label="θ(τ)")
    ax_path.set(xlabel="x (m)", ylabel="y (m)", aspect="equal", title="paths of the joints")
    ax_path.legend(fontsize=8)
    for ax in (ax_arm, ax_path):
        ax.grid(alpha=0.3)
    fig.suptitle(f"Fig. 4: motion of the MDPR arm, with the ramp, {run_title(SITUATION_2)}")
    return save_figure(fig, out / "fig04.png", tight=True)


def situation(runs: Runs, n: int, out: Path) -> Path:
    """Fig. 4 + n: Situation n of Table III, with the ramp."""
    key = SITUATIONS[n - 1]
    title = f"Fig. {4 + n}: Situation {n}, with the ramp, {run_title(key)}"
    return profiles(runs.ramp[key], title, out / f"fig{4 + n:02d}.png")


def fig05(runs: Runs, out: Path) -> Path:
    return situation(runs, 1, out)


def fig06(runs: Runs, out: Path) -> Path:
    return situation(runs, 2, out)


def fig07(runs: Runs, out: Path) -> Path:
    return situation(runs, 3, out)


def fig08(runs: Runs, out: Path) -> Path:
    """Pulses per second of each motor, Eqs. (23)–(24), during the experiment of Section 5."""
    traj = runs.experiment
    pps = MDPR().pulse_rates(traj.theta[:-1], traj.theta_dot)
    fig, axes = plt.subplots(2, 3, figsize=(12, 5.6), sharex=True)
    for i, ax in enumerate(axes.flat):
        ax.step(traj.t[:-1], pps[:, i], where="post", color=COLORS[i])
        kind = "servo, Eq. (23)" if i == 0 else "stepping motor, Eq. (24)"
        ax.set_title(f"joint {i + 1} ({kind})", fontsize=9)
        ax.grid(alpha=0.3)
        if i % 3 == 0:
            ax.set_ylabel("PPS (pulses/s)")
        if i >= 3:
            ax.set_xlabel("t (s)")
    experiment = run_title((EXPERIMENT.lam, EXPERIMENT.tau))
    fig.suptitle(f"Fig. 8: pulses per second sent to each motor, experiment ({experiment})")
    fig.tight_layout()
    return save_figure(fig, out / "fig08.png", tight=True)


#: The instants of Fig. 9's eight panels, s: the start, six while the arm moves, the end (τ).
FIG09_TIMES = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 7.0, 10.0)


def fig09(runs: Runs, out: Path) -> Path:
    """The arm (forward kinematics) at eight instants of the experiment, as the paper's photos."""
    traj = runs.experiment
    robot = MDPR()
    xy = robot.forward_kinematics(traj.theta)
    start, target = xy[0], robot.forward_kinematics(traj.theta_d)
    fig, axes = plt.subplots(2, 4, figsize=(11, 8.2), sharex=True, sharey=True)
    pad = 0.05
    span = np.concatenate([xy.reshape(-1, 2), target])
    lo, hi = span.min(axis=0) - pad, span.max(axis=0) + pad
    for n, (ax, t) in enumerate(zip(axes.flat, FIG09_TIMES, strict=True)):
        k = traj.index(t)
        ax.plot(start[:, 0], start[:, 1], "--", color="0.6", lw=1, label="θ(0)")
        ax.plot(target[:, 0], target[:, 1], ":", color="k", lw=1, label="θd")
        ax.plot(
            xy[k, :, 0],
            xy[k, :, 1],
            "-",
            color=COLORS[0],
            lw=3,
            solid_capstyle="round",
            label="arm",
        )
        ax.plot(xy[k, :-1, 0], xy[k, :-1, 1], "o", color="k", ms=4)
        ax.plot(*xy[k, -1], "s", color=COLORS[3], ms=5)
        margin = np.minimum(traj.theta[k] - robot.theta_lo, robot.theta_hi - traj.theta[k]).min()
        e = traj.error[k].max()
        kind = "initial state" if n == 0 else "final state" if n == 7 else "intermediate"
        title = (
            f"({'abcdefgh'[n]}) t = {t:g} s, {kind}\nmax |θ − θd| = {e:.2g} rad\n"
            f"nearest joint limit {margin:.2g} rad"
        )
        ax.set_title(title, fontsize=8.5)
        ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), aspect="equal")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="lower left")
    for ax in axes[1]:
        ax.set_xlabel("x (m)")
    for ax in axes[:, 0]:
        ax.set_ylabel("y (m)")
    experiment = run_title((EXPERIMENT.lam, EXPERIMENT.tau))
    fig.suptitle(
        f"Fig. 9: motion transients of the MDPR arm in the experiment (Section 5), {experiment}"
    )
    fig.tight_layout()
    return save_figure(fig, out / "fig09.png", tight=True)


def fig10(runs: Runs, out: Path) -> Path:
    """The VJVL θ̇±(θ) of Eqs. (15)–(16) for joints 2–6 over their joint ranges."""
    robot = MDPR()
    fig, ax = plt.subplots(figsize=(8, 5))
    for i in range(1, robot.n):
        theta = np.zeros((200, robot.n))
        grid = np.linspace(robot.theta_lo[i], robot.theta_hi[i], 200)
        theta[:, i] = grid
        lo, hi = robot.velocity_limits(theta)
        ax.plot(grid, hi[:, i], color=COLORS[i], label=f"θ̇{i + 1}+")
        ax.plot(grid, lo[:, i], color=COLORS[i], ls="--", label=f"θ̇{i + 1}−")
    ax.axhline(0, color="k", lw=0.5)
    title = "Fig. 10: joint-velocity limits θ̇±(θ) of joints 2–6, Eqs. (15)–(16)"
    ax.set(xlabel="θ_i (rad), over [θi−, θi+] of Table I", ylabel="θ̇± (rad/s)", title=title)
    ax.legend(ncol=5, fontsize=8, loc="center")
    ax.grid(alpha=0.3)
    return save_figure(fig, out / "fig10.png", tight=True)


def fig11(runs: Runs, out: Path) -> Path:
    """The trapezoid of Appendix A: θ̇ (left) and θ (right)."""
    traj = runs.trapezoid
    fig, (ax_v, ax_th) = plt.subplots(1, 2, figsize=(12, 4.4))
    for i in range(traj.n):
        c = COLORS[i]
        ax_v.step(traj.t[:-1], traj.theta_dot[:, i], where="post", color=c, label=f"θ̇{i + 1}")
        ax_th.plot(traj.t, traj.theta[:, i], color=c, label=f"θ{i + 1}")
        ax_th.axhline(traj.theta_d[i], color=c, lw=0.6, ls=":")
    end = 4 * max(traj.params["t_inc"]) + 0.5
    for ax in (ax_v, ax_th):
        ax.set_xlim(0, end)
        ax.grid(alpha=0.3)
        ax.legend(ncol=2, fontsize=8)
    ax_v.set(xlabel="t (s)", ylabel="θ̇ (rad/s)", title="joint velocities (cruise ≤ θ̇min+)")
    rest = f"joint angles (dotted: θd; at rest from here to τ = {traj.t[-1]:g} s)"
    ax_th.set(xlabel="t (s)", ylabel="θ (rad)", title=rest)
    method = "displacement-related trapezoid-velocity method"
    fig.suptitle(f"Fig. 11: {method}, Eq. (25), τ = {TAU_TRAPEZOID:g} s")
    return save_figure(fig, out / "fig11.png", tight=True)


#: The report's figures, in order.
FIGURES = [fig02, fig03, fig04, fig05, fig06, fig07, fig08, fig09, fig10, fig11]
