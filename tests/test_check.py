"""The independent check of every answer: its measures and its verdicts."""

import re

import numpy as np
import pytest

from statadj import BoundQP, QPResult, SolverError, Status
from statadj.qp.check import OPTIMALITY_SLACK, Residuals, check_answer, measure, validate

#: min ½‖x‖² + zᵀx on [-1, 1]³ with z = (0.5, -3, 2): x* = (-0.5, 1, -1), the last two on a bound.
QP = BoundQP(np.eye(3), np.array([0.5, -3.0, 2.0]), -np.ones(3), np.ones(3))
X_STAR = np.array([-0.5, 1.0, -1.0])


def test_the_optimum_passes_with_zero_residuals():
    found = measure(QP, X_STAR, 1e-9)
    assert isinstance(found, Residuals) and found.passes(1e-9)
    assert found.violation == 0.0 and found.dual == 0.0 and found.gap == 0.0
    assert found.distance == 0.0 and found.limit == pytest.approx(OPTIMALITY_SLACK * 1e-9 * 3.0)


@pytest.mark.parametrize(
    "x,field,message",
    [
        (X_STAR + [0, 1e-6, 0], "violation", "violates its bounds"),
        (X_STAR + [1e-3, 0, 0], "gap", "complementarity gap"),  # a free coordinate off
        (X_STAR + [0, -1e-3, 0], "gap", "complementarity gap"),  # off a bound that binds
        (np.array([np.nan, 0.0, 0.0]), "violation", "non-finite"),
    ],
)
def test_wrong_answers_fail_and_say_why(x, field, message):
    found = measure(QP, x, 1e-9)
    assert not found.passes(1e-9) and getattr(found, field) > 0
    with pytest.raises(SolverError, match=message) as info:
        validate(QP, x, 1e-9, solver="test", step=3)
    assert info.value.step == 3 and info.value.details["tolerance"] == 1e-9


def test_an_unbounded_direction_is_a_dual_residual():
    qp = BoundQP(np.eye(1), np.array([-2.0]), np.array([-np.inf]), np.array([np.inf]))
    found = measure(qp, np.array([0.0]), 1e-9)
    assert found.dual == 2.0 and not found.passes(1e-9)


def test_distance_is_only_reported_for_a_diagonal_w():
    W = np.array([[2.0, 0.5], [0.5, 1.0]])
    qp = BoundQP(W, np.zeros(2), -np.ones(2), np.ones(2))
    assert measure(qp, np.zeros(2), 1e-9).distance == -1.0


def test_check_answer_is_solve_timeds_checks_of_an_answer_given():
    qp = BoundQP(np.eye(2), np.array([0.5, -3.0]), -np.ones(2), np.ones(2))
    good = QPResult(np.array([-0.5, 1.0]), 1, Status.SOLVED, 1e-6)
    assert check_answer(good, qp, 1e-6, solver="s", step=3) is good
    bad = [
        (None, "returned NoneType, not a QPResult"),
        (QPResult(np.zeros(2), 1, Status.FAILED, 1e-6), "returned status 'failed'"),
        (QPResult(np.array([-0.5, 1.0]), 1, Status.SOLVED, -1.0), "solve_time"),
        (QPResult(np.zeros(3), 1, Status.SOLVED, 1e-6), "not a float64 array of shape (2,)"),
        (QPResult(np.zeros(2), 1, Status.SOLVED, 1e-6), "step 3"),
    ]
    for result, message in bad:
        with pytest.raises(SolverError, match=re.escape(message)):
            check_answer(result, qp, 1e-6, solver="s", step=3)
