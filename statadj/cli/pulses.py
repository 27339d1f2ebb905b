"""``statadj pulses``: one adjustment run turned into the pulses per motor and 10 ms sample."""

from __future__ import annotations

from statadj.cli.args import add_scheme_options, joint_vector
from statadj.paper import THETA0, THETA_D
from statadj.pulses import pulse_schedule
from statadj.simulate import simulate


def add_parser(sub) -> None:
    p = sub.add_parser(
        "pulses", help="run one state adjustment and write the motor pulses per sample (CSV)"
    )
    p.add_argument("--solver", default="e47", help="solver name (default e47)")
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
    p.add_argument(
        "--out", required=True, help="CSV path: t, pulses_1, ..., pulses_6, one row per sample"
    )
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
    )
    schedule = pulse_schedule(traj)
    print(f"solver {traj.params['solver']}, {len(schedule.t)} samples of {args.h:g} s")
    print("joint  net pulses")
    for i, total in enumerate(schedule.total, start=1):
        print(f"{i:>5}  {total:d}")
    print(f"pulse schedule written to {schedule.to_csv(args.out)}")
    return 0
