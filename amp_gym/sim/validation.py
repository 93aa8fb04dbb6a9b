"""Argument checks shared by the sim modules; each error names the field, expectation and value."""

from __future__ import annotations

from typing import Any

import numpy as np

from amp_gym.errors import InvalidOption
from amp_gym.types import FloatArray
from amp_gym.validation import finite_number

__all__ = ["check_positive", "check_friction", "check_vector"]


def check_positive(value: Any, where: str, unit: str) -> float:
    """Return ``value`` as a float.

    Raises:
        InvalidOption: ``value`` is not a finite number > 0 (``unit`` is named in the message).
    """
    x = finite_number(value, where)
    if x <= 0.0:
        raise InvalidOption(f"{where}: expected a positive number ({unit}), got {x!r}")
    return x


def check_friction(value: Any, where: str) -> float:
    """Return a friction coefficient as a float.

    Raises:
        InvalidOption: ``value`` is not a finite number >= 0.
    """
    x = finite_number(value, where)
    if x < 0.0:
        raise InvalidOption(f"{where}: expected a friction coefficient >= 0, got {x!r}")
    return x


def check_vector(value: Any, where: str, n: int, unit: str, positive: bool = False) -> FloatArray:
    """Return ``n`` finite numbers as a float64 array of shape (n,).

    Raises:
        InvalidOption: Wrong length, not numbers, NaN/inf, or (``positive``) a value <= 0.
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidOption(f"{where}: expected {n} numbers ({unit}), got {value!r}") from None
    if arr.shape != (n,):
        raise InvalidOption(f"{where}: expected {n} numbers ({unit}), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidOption(f"{where}: expected {n} finite numbers ({unit}), got {arr.tolist()}")
    if positive and not np.all(arr > 0.0):
        raise InvalidOption(f"{where}: expected {n} positive numbers ({unit}), got {arr.tolist()}")
    return arr
