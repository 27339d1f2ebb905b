"""``statadj pulses``: run one state adjustment and write the motor pulses per sample (CSV)."""

from __future__ import annotations

from statadj.cli.args import add_command, require_mdpr, run_simulation
from statadj.cli.paths import check_out_file
from statadj.plant.pulses import pulse_schedule
from statadj.runs.options import add_run_options


def add_parser(sub) -> None:
    p = add_command(sub, "pulses", __doc__, run)
    add_run_options(p)
    p.add_argument(
        "--out", required=True, help="CSV path: t, pulses_1, ..., pulses_6, one row per sample"
    )


def run(args) -> int:
    require_mdpr(args.robot, "pulses")
    check_out_file(args.out)  # before the run, not after it
    traj = run_simulation(args)
    schedule = pulse_schedule(traj, args.robot)
    print(f"solver {traj.params['solver']}, {len(schedule.t)} samples of {args.h:g} s")
    print("joint  net pulses")
    for i, total in enumerate(schedule.total, start=1):
        print(f"{i:>5}  {total:d}")
    print(f"pulse schedule written to {schedule.to_csv(args.out)}")
    return 0
