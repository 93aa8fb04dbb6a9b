"""Env options as typed, frozen dataclasses: the common ones, each task's, and their checks.

``gym.make(id, **options)`` hands its keyword arguments to :func:`resolve_options`, which
checks the names against the task's :attr:`Task.options_class
<amp_gym.envs.task.Task.options_class>` (:class:`CommonOptions` or a subclass adding the
task's own fields), runs each field's check in declaration order and returns the frozen
instance the env and the task read. Each field declares its check with :func:`option`;
a bad value raises :class:`~amp_gym.errors.InvalidOption`, one line naming the option.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from amp_gym.envs.variation import resolve_randomize
from amp_gym.errors import InvalidOption, did_you_mean
from amp_gym.modes import CS_METHODS, SS_METHODS
from amp_gym.validation import finite_number

if TYPE_CHECKING:
    from amp_gym.envs.task import Task

__all__ = [
    "CommonOptions",
    "option",
    "resolve_options",
    "option_defaults",
    "positive",
    "positive_number",
    "nonnegative",
]

#: A field's check: ``(value, option name, task class) -> the value to keep``; raises
#: :class:`~amp_gym.errors.InvalidOption` naming the option.
Check = Callable[[Any, str, "type[Task]"], Any]


def option(default: Any, check: Check | None = None) -> Any:
    """A dataclass field of an options class: its default and its check (None: none)."""
    return field(default=default, metadata={"check": check})


# ----------------------------------------------------------------------- checks


def nonnegative(value: Any, name: str, task_cls: type[Task]) -> float:
    """A finite number >= 0 (frictions)."""
    return finite_number(value, name, minimum=0.0)


def positive(value: Any, name: str, task_cls: type[Task]) -> float:
    """A finite number > 0 (forces, durations, masses)."""
    return finite_number(value, name, minimum=0.0, strict=True)


def positive_number(value: Any, name: str, task_cls: type[Task]) -> Any:
    """A finite int or float > 0, kept as given (the tasks' step sizes and ranges)."""
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not math.isfinite(value)
        or value <= 0
    ):
        raise InvalidOption(f"{name}: expected a positive number, got {value!r}")
    return value


def _optional(check: Check) -> Check:
    """``check``, or None left as None ("the task's / the simulator's value")."""

    def optional(value: Any, name: str, task_cls: type[Task]) -> Any:
        return None if value is None else check(value, name, task_cls)

    return optional


def _table_friction(value: Any, name: str, task_cls: type[Task]) -> float:
    return nonnegative(task_cls.table_friction if value is None else value, name, task_cls)


def _cosine(value: Any, name: str, task_cls: type[Task]) -> float:
    x = finite_number(value, name, minimum=0.0)
    if x >= 1.0:
        raise InvalidOption(f"{name}: expected a cosine in [0, 1), got {x!r}")
    return x


def _one_of(table: Iterable[str]) -> Check:
    names = tuple(table)

    def one_of(value: Any, name: str, task_cls: type[Task]) -> Any:
        if value not in names:
            more = did_you_mean(value, names)
            raise InvalidOption(f"{name}: expected one of {', '.join(names)}, got {value!r}{more}")
        return value

    return one_of


def _integer(minimum: int, what: str) -> Check:
    def integer(value: Any, name: str, task_cls: type[Task]) -> Any:
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
            raise InvalidOption(f"{name}: expected {what}, got {value!r}")
        return value

    return integer


def _flag(value: Any, name: str, task_cls: type[Task]) -> bool:
    return bool(value)


def _randomize(value: Any, name: str, task_cls: type[Task]) -> dict[str, tuple[float, float]]:
    return resolve_randomize(value, task_cls.variation)


# ----------------------------------------------------------------------- options


@dataclass(frozen=True, kw_only=True)
class CommonOptions:
    """Options every env accepts (``gym.make(id, **options)``), resolved.

    The fields are checked in this order. ``None`` means "the task's (or the simulator's)
    value"; a resolved instance holds the task's table friction and the active
    ``randomize`` ranges.

    Attributes:
        object_shape: One of the task's shapes; None: the task's default.
        object_size: ``(x, y, z)`` full extents (m); None: the task's default.
        table_friction: Lateral friction of the table; None (input): the task's default.
        fingertip_friction: Lateral friction of both fingertips.
        fingertip_torsional_friction: m: PyBullet spinning friction of both fingertips
            (0: point fingers). AMP's hand contacts get Bullet's combined value, times the
            object's friction, as their soft-finger ``torsional_friction``.
        object_friction: PyBullet lateral friction of the object.
        min_alignment: A slot's primitive needs cos(ranked twist, motion) > this.
        fingertip_max_force: N: force limit of each fingertip's constraint.
        horizon: s: duration of one primitive's held twist.
        object_mass: kg; None: the task's default.
        model_mass: kg AMP assumes (None: the true mass) -- model-error studies (§8.4).
        model_fingertip_friction: Fingertip friction AMP assumes (None: the true one).
        cs_method: cs-mode enumeration: ``"hull"`` (Alg. 1) or ``"brute"``.
        ss_method: ss-mode enumeration: ``"arrangement"``, ``"zonotope"``, ``"brute"``.
        render_width: Pixels.
        render_height: Pixels.
        render_substeps: Physics steps between frames recorded during a step (0: none).
        randomize: Per-reset variation (input: True, the task's ranges; False; or
            ``{key: range}``); resolved: the active ranges ``{key: (low, high)}``
            (:func:`~amp_gym.envs.variation.resolve_randomize`).
        amp_cache: Reuse AMP results of identical snapped scenes (exact; amp_runner.py).
            The stand-alone check after a primitive (one LP without hand contacts) is
            memoized per snapped scene either way: it is not AMP.
    """

    object_shape: str | None = option(None)
    object_size: tuple[float, float, float] | None = option(None)
    table_friction: float | None = option(None, _table_friction)
    fingertip_friction: float = option(0.8, nonnegative)
    fingertip_torsional_friction: float = option(0.0, nonnegative)
    object_friction: float = option(1.0, nonnegative)
    min_alignment: float = option(0.3, _cosine)
    fingertip_max_force: float = option(20.0, positive)
    horizon: float = option(0.25, positive)
    object_mass: float | None = option(None, _optional(positive))
    model_mass: float | None = option(None, _optional(positive))
    model_fingertip_friction: float | None = option(None, _optional(nonnegative))
    cs_method: str = option("hull", _one_of(CS_METHODS))
    ss_method: str = option("arrangement", _one_of(SS_METHODS))
    render_width: int = option(320, _integer(1, "a positive integer (pixels)"))
    render_height: int = option(240, _integer(1, "a positive integer (pixels)"))
    render_substeps: int = option(10, _integer(0, "an integer >= 0 (physics steps)"))
    randomize: Any = option(True, _randomize)
    amp_cache: bool = option(True, _flag)


def option_defaults(options_class: type[CommonOptions]) -> dict[str, Any]:
    """``{name: default}`` of an options class, declaration order (what ``gym.make`` takes)."""
    return {f.name: f.default for f in fields(options_class)}


def resolve_options(task_cls: type[Task], given: Mapping[str, Any]) -> CommonOptions:
    """The task's options class filled from ``given``: names checked, values checked.

    Args:
        task_cls: The task class (its ``options_class``, ``name``, ``table_friction``,
            ``variation``).
        given: The keyword arguments of ``gym.make``.

    Returns:
        A frozen instance of ``task_cls.options_class``.

    Raises:
        InvalidOption: An unknown name (with a did-you-mean and the list of options) or a
            bad value (the first, in field order), one line naming it.
    """
    cls = task_cls.options_class
    names = [f.name for f in fields(cls)]
    unknown = [k for k in given if k not in names]
    if unknown:
        name = unknown[0]
        raise InvalidOption(
            f"{task_cls.name}: unknown option {name!r}{did_you_mean(name, names)} "
            f"(options: {', '.join(sorted(names))})"
        )
    values = {}
    for f in fields(cls):
        value = given.get(f.name, f.default)
        check = f.metadata["check"]
        values[f.name] = value if check is None else check(value, f.name, task_cls)
    return cls(**values)
