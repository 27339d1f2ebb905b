"""statadj.validation: the checks every entry point runs on its arguments."""

import numpy as np
import pytest

from statadj import InputError
from statadj.validation import one_of


@pytest.mark.parametrize("value", ["summary", None, False])
def test_one_of_returns_an_allowed_value(value):
    assert one_of("x", value, ("summary", None, False)) is value


def test_one_of_takes_a_numpy_bool_as_a_bool():
    assert one_of("compiled", np.True_, (None, True, False)) is True


@pytest.mark.parametrize(
    ("value", "allowed", "message"),
    [
        ("all", ("trajectory", "summary"), "keep must be 'trajectory' or 'summary', got 'all'"),
        (1, (None, True, False), "keep must be None, True or False, got 1"),
        (np.float64(0.0), (None, True, False), "got np.float64\\(0.0\\)"),
        ("b", ("a",), "keep must be 'a', got 'b'"),
    ],
)
def test_one_of_names_the_argument_and_what_is_allowed(value, allowed, message):
    with pytest.raises(InputError, match=message):
        one_of("keep", value, allowed)
