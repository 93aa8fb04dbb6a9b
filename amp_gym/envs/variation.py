"""Per-episode variation of a task's world: documented ranges, the ``randomize`` option, draws.

Every task declares one :class:`Range` per quantity drawn at ``reset(seed=...)`` (factors of
an option's nominal value, or absolute start-pose and task quantities), drawn uniformly from
the env's ``np_random`` in a fixed order before the world is built; the ``randomize`` option
(``True``, ``False`` or a dict of ranges) says which vary (docs/simulation.md#envs-variation).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from amp_gym.errors import InvalidOption, did_you_mean
from amp_gym.sim import ObjectSpec

__all__ = [
    "Range",
    "OBJECT_KEYS",
    "object_variation",
    "resolve_randomize",
    "draw_parameters",
    "nominal_parameters",
    "scaled_object",
]

#: The factors every task's variation has, in draw order.
OBJECT_KEYS = (
    "mass",
    "size_x",
    "size_y",
    "size_z",
    "object_friction",
    "table_friction",
    "fingertip_friction",
)
_FACTOR_UNIT = "x nominal"
# What a factor multiplies (the option or the task default it scales).
_FACTOR_DOCS = {
    "mass": "object mass",
    "size_x": "object extent along its x axis",
    "size_y": "object extent along its y axis",
    "size_z": "object extent along its z axis",
    "object_friction": "object lateral friction",
    "table_friction": "table lateral friction",
    "fingertip_friction": "fingertip lateral friction (both fingertips)",
}
# A factor override must stay within (0, this]: a physical world, not an extreme one.
_MAX_FACTOR = 3.0


@dataclass(frozen=True)
class Range:
    """One quantity drawn per episode.

    Attributes:
        low: Lower end of the documented range (in ``unit``).
        high: Upper end (``>= low``).
        unit: ``"x nominal"`` for a factor, else ``"m"``, ``"rad"``, ...
        doc: What the quantity is (one line).
        nominal: Its value when it does not vary (1 for a factor); it need not lie in
            ``[low, high]`` (a range may keep clear of the nominal world's edge case).
        limits: Overrides of the range must lie in ``[limits[0], limits[1]]`` (the
            problem stays solvable and inside the table).
        relative: Whether it is a factor of an option's value.
    """

    low: float
    high: float
    unit: str
    doc: str
    nominal: float = 1.0
    limits: tuple[float, float] = (-math.inf, math.inf)
    relative: bool = False

    def __post_init__(self) -> None:
        lo, hi = self.limits
        if not (lo <= self.low <= self.high <= hi and lo <= self.nominal <= hi):
            raise ValueError(
                f"Range {self.doc!r}: expected limits[0] <= low <= high <= limits[1] and the "
                f"nominal within the limits, got {self.limits}, {self.low}, {self.high}, "
                f"{self.nominal}"
            )


def object_variation(**ranges: tuple[float, float]) -> dict[str, Range]:
    """The seven factor ranges of :data:`OBJECT_KEYS` (all must be given), draw order.

    Args:
        **ranges: ``key=(low, high)`` per key of :data:`OBJECT_KEYS`, factors of the
            nominal value (so ``low <= 1 <= high``).

    Returns:
        ``{key: Range}`` in :data:`OBJECT_KEYS` order.
    """
    if set(ranges) != set(OBJECT_KEYS):
        raise ValueError(f"object_variation: expected the keys {OBJECT_KEYS}, got {sorted(ranges)}")
    # frictions may go to 0 (ice); a mass or a size must stay positive
    floor = {"object_friction": 0.0, "table_friction": 0.0, "fingertip_friction": 0.0}
    return {
        key: Range(
            low=float(ranges[key][0]),
            high=float(ranges[key][1]),
            unit=_FACTOR_UNIT,
            doc=_FACTOR_DOCS[key],
            limits=(floor.get(key, 1e-3), _MAX_FACTOR),
            relative=True,
        )
        for key in OBJECT_KEYS
    }


def resolve_randomize(value: Any, variation: Mapping[str, Range]) -> dict[str, tuple[float, float]]:
    """The active ranges of a ``randomize`` option value.

    Args:
        value: ``True``, ``False`` or a dict (see the module docstring).
        variation: The task's declared ranges.

    Returns:
        ``{key: (low, high)}`` of the quantities that vary, in the declaration order.

    Raises:
        InvalidOption: A value that is not a bool or a dict, an unknown key (named, with
            a suggestion), a range that is not two finite numbers with ``low <= high``
            inside the quantity's limits, a spread outside [0, 1).
    """
    if isinstance(value, bool):
        return {k: (r.low, r.high) for k, r in variation.items()} if value else {}
    if not isinstance(value, Mapping):
        raise InvalidOption(
            f"randomize: expected True, False or a dict {{key: (low, high)}}, got {value!r}"
        )
    for key in value:
        if key not in variation:
            more = did_you_mean(key, variation)
            raise InvalidOption(
                f"randomize: unknown key {key!r}{more} (keys: {', '.join(variation)})"
            )
    return {k: _range(k, value[k], r) for k, r in variation.items() if k in value}


def _range(key: str, value: Any, spec: Range) -> tuple[float, float]:
    where = f"randomize[{key!r}]"
    if value is True:
        return spec.low, spec.high
    if _is_number(value):
        if not spec.relative:
            raise InvalidOption(f"{where}: expected (low, high) in {spec.unit}, got {value!r}")
        r = float(value)
        if not 0.0 <= r < 1.0:
            raise InvalidOption(f"{where}: expected a spread in [0, 1), got {value!r}")
        low, high = 1.0 - r, 1.0 + r
    elif (
        isinstance(value, Sequence)
        and not isinstance(value, str)
        and len(value) == 2
        and all(_is_number(x) for x in value)
    ):
        low, high = float(value[0]), float(value[1])
    else:
        raise InvalidOption(
            f"{where}: expected (low, high) in {spec.unit}, True"
            f"{' or a spread in [0, 1)' if spec.relative else ''}, got {value!r}"
        )
    lo_lim, hi_lim = spec.limits
    if not (math.isfinite(low) and math.isfinite(high)) or not lo_lim <= low <= high <= hi_lim:
        raise InvalidOption(
            f"{where}: expected {lo_lim:g} <= low <= high <= {hi_lim:g} ({spec.unit}), "
            f"got {(low, high)!r}"
        )
    return low, high


def _is_number(x: Any) -> bool:
    return not isinstance(x, bool) and isinstance(x, (int, float, np.integer, np.floating))


def nominal_parameters(variation: Mapping[str, Range]) -> dict[str, float]:
    """Every quantity at its nominal value, declaration order."""
    return {k: float(r.nominal) for k, r in variation.items()}


def draw_parameters(
    variation: Mapping[str, Range],
    active: Mapping[str, tuple[float, float]],
    rng: np.random.Generator,
) -> dict[str, float]:
    """One episode's quantities: uniform on the active ranges, nominal elsewhere.

    Draws one ``rng.uniform`` per active key with ``low < high``, in the declaration
    order of ``variation`` (so a seed gives the same world whatever the dict's order).

    Args:
        variation: The task's declared ranges.
        active: :func:`resolve_randomize`'s result.
        rng: The env's ``np_random``.

    Returns:
        ``{key: value}`` for every key of ``variation``, in its order.
    """
    values = nominal_parameters(variation)
    for key in variation:
        if key in active:
            low, high = active[key]
            values[key] = float(rng.uniform(low, high)) if high > low else float(low)
    return values


def scaled_object(nominal: ObjectSpec, parameters: Mapping[str, float]) -> ObjectSpec:
    """The episode's object: the nominal one with the factors of :data:`OBJECT_KEYS`.

    A cylinder's diameter (its x and y extents) takes the ``size_x`` factor.
    """
    assert nominal.size is not None and nominal.mass is not None
    fx, fy, fz = (parameters[k] for k in ("size_x", "size_y", "size_z"))
    if nominal.shape == "cylinder":
        fy = fx
    sx, sy, sz = nominal.size
    return ObjectSpec(
        shape=nominal.shape,
        size=(sx * fx, sy * fy, sz * fz),
        mass=nominal.mass * parameters["mass"],
        lateral_friction=nominal.lateral_friction * parameters["object_friction"],
        lean=nominal.lean,
    )
