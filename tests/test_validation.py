"""The one number check (amp_gym.validation) used by scenes, env options and world specs."""

import math

import numpy as np
import pytest

from amp_gym.errors import InvalidOption, SceneError
from amp_gym.validation import describe, finite_number

NAN = float("nan")


@pytest.mark.parametrize("value", [0.0, 1.5, 7, np.float32(2.0), np.int64(3)])
def test_finite_numbers_at_or_above_the_bound_come_back_as_floats(value):
    x = finite_number(value, "x", minimum=0.0)
    assert type(x) is float and x == float(value)
    assert finite_number(value, "x") == float(value)


@pytest.mark.parametrize("value", [-1e-9, NAN, math.inf, -math.inf, "1", None, True, [1.0]])
def test_the_rest_is_refused_naming_the_field(value):
    with pytest.raises(InvalidOption, match=r"^x: expected a"):
        finite_number(value, "x", minimum=0.0)


def test_a_strict_bound_refuses_the_bound_itself():
    assert finite_number(1e-12, "x", minimum=0.0, strict=True) == 1e-12
    with pytest.raises(InvalidOption, match=r"^x: expected a finite number > 0.0, got 0.0$"):
        finite_number(0.0, "x", minimum=0.0, strict=True)


def test_without_a_bound_only_finiteness_is_checked():
    assert finite_number(-1e300, "x") == -1e300
    with pytest.raises(InvalidOption, match=r"^x: expected a finite number, got nan$"):
        finite_number(NAN, "x")
    with pytest.raises(InvalidOption, match=r"^x: expected a finite number, got inf$"):
        finite_number(np.float64(math.inf), "x")  # a NumPy scalar is shown as a float


def test_the_error_class_is_the_callers():
    with pytest.raises(SceneError, match=r"^mass: expected a number, got str 'a'$"):
        finite_number("a", "mass", error=SceneError)
    with pytest.raises(SceneError):
        finite_number(NAN, "mass", minimum=0.0, error=SceneError)


def test_below_the_bound_shows_the_value_as_given():
    with pytest.raises(InvalidOption, match=r"got -2$"):
        finite_number(-2, "model_mass", minimum=0.0, strict=True)


@pytest.mark.parametrize(
    ("value", "text"),
    [
        ("a", "str 'a'"),
        (True, "bool True"),
        ([1, 2, 3], "a list of length 3"),
        ((1,), "a list of length 1"),
        ({"a": 1}, "an object"),
        ("x" * 100, "str '" + "x" * 36 + "..."),  # repr clipped to 37 characters
    ],
)
def test_describe_names_the_type_and_clips_the_repr(value, text):
    assert describe(value) == text
