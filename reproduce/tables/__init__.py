"""The report's tables as numbers: the paper's printed values, statadj's, and what explains the gap.

Each function takes the :class:`~reproduce.runs.Runs` and returns one record: its rows (the paper's
value, statadj's and their difference) and the numbers the report's sentences quote.
:mod:`reproduce.sections` writes them as Markdown. By what they compute: :mod:`.no_ramp`
(Section 4.1: Table II, δ(t), θ̇(0)), :mod:`.ramp` (Section 4.2: Table III, settle times),
:mod:`.section5` (the experiment: final errors, the solver floor, pulses), :mod:`.appendix_a`
(θ̇min+, the trapezoid); :mod:`.entries` holds the rows they share. The package re-exports each
function and the record it returns.
"""

from reproduce.tables.appendix_a import DthetaMin, Trapezoid, dtheta_min, trapezoid_table
from reproduce.tables.entries import Entry
from reproduce.tables.no_ramp import (
    Delta,
    InitialVelocity,
    TableII,
    delta,
    initial_velocity,
    table_ii,
)
from reproduce.tables.ramp import SETTLE_TOLERANCES, Settling, TableIII, settling, table_iii
from reproduce.tables.section5 import (
    Experiment,
    PulseEntry,
    SolverFloor,
    experiment,
    pulses,
    solver_floor,
)

__all__ = [
    "SETTLE_TOLERANCES",
    "Delta",
    "DthetaMin",
    "Entry",
    "Experiment",
    "InitialVelocity",
    "PulseEntry",
    "Settling",
    "SolverFloor",
    "TableII",
    "TableIII",
    "Trapezoid",
    "delta",
    "dtheta_min",
    "experiment",
    "initial_velocity",
    "pulses",
    "settling",
    "solver_floor",
    "table_ii",
    "table_iii",
    "trapezoid_table",
]
