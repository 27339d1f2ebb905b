"""``statadj simulate``: one adjustment run; prints the final error per joint."""

from __future__ import annotations

from statadj.cli.args import add_scheme_options, joint_vector
from statadj.paper import THETA0, THETA_D
from statadj.simulate import simulate


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="run one state adjustment and print the final error")
    p.add_argument(
        "--solver", default="e47", help="solver name (default e47; see: statadj solvers)"
    )
    p.add_argument(
        "--preset",
        default="default",
        help="accuracy preset: default, high (1e-9), mid (1e-6), low (1e-3) (default: default)",
    )
    add_scheme_options(p)
    p.add_argument(
        "--theta0",
        type=joint_vector,
        default=THETA0,
        help="initial angles v1,...,v6, rad (default: the paper's θ(0))",
    )
    p.add_argument(
        "--theta-d",
        type=joint_vector,
        default=THETA_D,
        help="desired angles v1,...,v6, rad (default: the paper's θd)",
    )
    p.add_argument("--duration", type=float, default=None, help="simulated time T, s (τ)")
    p.add_argument("--out", default=None, help="write the trajectory as CSV to this path")
    p.set_defaults(run=run)


def run(args) -> int:
    traj = simulate(
        args.theta0,
        args.theta_d,
        lam=args.lam,
        tau=args.tau,
        kappa=args.kappa,
        h=args.h,
        ramp=args.ramp,
        solver=args.solver,
        preset=args.preset,
        duration=args.duration,
    )
    print(
        f"solver {traj.params['solver']} (preset {traj.params['preset']}), T = {traj.t[-1]:g} s, "
        f"{len(traj.theta_dot)} steps"
    )
    print("joint  final error |theta_i(T) - theta_d,i| (rad)")
    for i, e in enumerate(traj.final_error, start=1):
        print(f"{i:>5}  {e:.6e}")
    if args.out:
        print(f"trajectory written to {traj.to_csv(args.out)}")
    return 0
