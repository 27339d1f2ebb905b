"""The independent check of every answer: its measures and its verdicts."""

import numpy as np
import pytest

from statadj import BoundQP, SolverError
from statadj.qp.check import OPTIMALITY_SLACK, Residuals, measure, validate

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
