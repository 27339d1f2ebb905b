"""``statadj simulate``: run one state adjustment and print the final error."""

from __future__ import annotations

from statadj.cli.args import add_command, run_simulation
from statadj.cli.paths import check_out_file
from statadj.runs.options import add_options


def add_parser(sub) -> None:
    add_options(add_command(sub, "simulate", __doc__, run))


def run(args) -> int:
    if args.out:
        check_out_file(args.out)  # before the run, not after it
    traj = run_simulation(args)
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
