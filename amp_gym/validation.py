"""The one check for numbers in user input: a finite real (not a bool), the field named.

Scene files (:mod:`amp_gym.scene`, :class:`~amp_gym.errors.SceneError`), env options
(:mod:`amp_gym.envs.options`) and world specs (:mod:`amp_gym.sim.validation`,
:class:`~amp_gym.errors.InvalidOption`) all check their numbers here, so one bad value
reads the same everywhere: ``"<field>: expected a number, got str 'a'"``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from amp_gym.errors import AmpGymError, InvalidOption

__all__ = ["describe", "finite_number"]


def describe(value: Any) -> str:
    """Short description of a value for an error message: its type and a clipped repr."""
    if isinstance(value, (list, tuple)):
        return f"a list of length {len(value)}"
    if isinstance(value, Mapping):
        return "an object"
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) < 40 else text[:37] + '...'}"


def finite_number(
    value: Any,
    where: str,
    *,
    minimum: float | None = None,
    strict: bool = False,
    error: type[AmpGymError] = InvalidOption,
) -> float:
    """``value`` as a float, if it is a finite real number (``>= minimum``, or ``>`` if ``strict``).

    Args:
        value: Python or NumPy int or float (a bool is not a number here).
        where: The field's name, the start of the message.
        minimum: Lower bound, or None for none.
        strict: The bound excludes ``minimum``.
        error: The exception class to raise (:class:`~amp_gym.errors.SceneError` for scenes).

    Raises:
        error: Not a number, NaN, inf, or below the bound; the message names ``where``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise error(f"{where}: expected a number, got {describe(value)}")
    x = float(value)
    shown = value if type(value) in (int, float) else x  # NumPy scalars shown as floats
    if minimum is None:
        if not math.isfinite(x):
            raise error(f"{where}: expected a finite number, got {shown!r}")
    elif not math.isfinite(x) or x < minimum or (strict and x <= minimum):
        bound = f"> {minimum}" if strict else f">= {minimum}"
        raise error(f"{where}: expected a finite number {bound}, got {shown!r}")
    return x
