"""bench.csv's schema: :class:`BenchRow`, one run's row, whose fields are the columns in order.

Each field's type is the type its cell is read back as (:data:`COLUMN_TYPES`; ``X | None``: a
blank cell, a measure the run does not have); what each column means is docs/_gen/columns.md's
table, which the docs build checks against these fields. Times are in microseconds (``_us``) or
seconds (``_s``).
"""

from __future__ import annotations

import dataclasses
import types
import typing

__all__ = ["COLUMNS", "COLUMN_TYPES", "BenchRow"]


@dataclasses.dataclass(frozen=True, kw_only=True)
class BenchRow:
    """One run's row of bench.csv: its key (:class:`~benchmarks.run_keys.RunKey`'s fields), its
    solver's package, whether it succeeded (a failure is the text in ``failure``) and what it
    measured. Built by :func:`benchmarks.measure.run_one` and the runner's failure rows; the
    store (:class:`benchmarks.store.Store`) keeps its :meth:`cells`."""

    solver: str
    preset: str
    scenario: str
    family: str = ""
    robot: str = ""
    n_steps: int
    start: str
    repeat: int = 0
    package: str = ""
    version: str = ""
    warm_starts: bool | None = None
    success: bool = False
    failure: str = ""
    failed_step: int | None = None
    final_error: float | None = None
    final_position_error_m: float | None = None
    final_orientation_error_rad: float | None = None
    max_dev_exact: float | None = None
    max_dev_rel: float | None = None
    accuracy_delta: float | None = None
    accurate: bool | None = None
    max_bound_violation: float | None = None
    max_joint_violation: float | None = None
    step_time_median_us: float | None = None
    step_time_p99_us: float | None = None
    step_time_max_us: float | None = None
    step_time_p999_us: float | None = None
    step_time_hist: str = ""
    slice: str = ""
    final_error_time_s: float | None = None
    solve_time_total_s: float | None = None
    run_time_s: float | None = None
    outside_solve_mean_us: float | None = None
    iterations_mean: float | None = None
    iterations_max: int | None = None
    deadline_misses: int | None = None
    deadline_us: float | None = None
    clock: str = ""
    backend_time_median_us: float | None = None
    backend_time_p99_us: float | None = None
    backend_time_max_us: float | None = None
    backend_time_total_s: float | None = None
    own_clock_flag: str = ""
    floor_median_us: float | None = None
    adapter_overhead_us: float | None = None
    qpsolvers_build_median_us: float | None = None
    qpsolvers_solve_median_us: float | None = None
    replay_repeats: int | None = None
    replay_wall_median_us: float | None = None
    replay_backend_median_us: float | None = None
    replay_failures: int | None = None
    own_primal_residual_max: float | None = None
    own_dual_residual_max: float | None = None
    own_duality_gap_max: float | None = None
    check_dual_residual_max: float | None = None
    check_gap_max: float | None = None
    claimed_but_invalid: bool | None = None
    machine: str = ""
    load_1min: float | None = None
    run_id: str = ""

    def cells(self) -> dict:
        """The row as a dict of column → value (None: blank), in column order."""
        return {c: getattr(self, c) for c in COLUMNS}


def _cell_type(hint) -> type:
    """``str`` for ``str``, ``float`` for ``float | None``: the type a cell is read back as."""
    if isinstance(hint, types.UnionType):
        (kind,) = [t for t in typing.get_args(hint) if t is not type(None)]
        return kind
    return hint


#: bench.csv's columns, in order, with the type each is read back as.
COLUMN_TYPES: dict[str, type] = {
    name: _cell_type(hint) for name, hint in typing.get_type_hints(BenchRow).items()
}
#: bench.csv's columns, in order.
COLUMNS = list(COLUMN_TYPES)
