"""Stubs for the env names that moved: a module ``__getattr__`` that names the new spelling."""

from __future__ import annotations

from collections.abc import Callable
from typing import NoReturn

__all__ = ["MOVED", "moved_names"]

_OPTIONS = (
    "amp_gym.envs.CommonOptions (a frozen dataclass; the task's own: PushBoxOptions, ...; "
    "their defaults: amp_gym.envs.option_defaults)"
)
_RUNNER = "amp_gym.envs.amp_runner"
_OBSERVATION = "amp_gym.envs.observation"

#: Module -> {old name: what to use instead}.
MOVED: dict[str, dict[str, str]] = {
    "amp_gym.envs": {"COMMON_OPTIONS": _OPTIONS},
    "amp_gym.envs.base": {
        "COMMON_OPTIONS": _OPTIONS,
        "SLOT_ROWS": f"{_OBSERVATION}.SLOT_ROWS",
        "REWARD": "amp_gym.envs.reward.REWARD (a RewardTerms: attributes, not keys)",
    },
    "amp_gym.envs.slots": {name: f"{_RUNNER}.{name}" for name in ("AmpRunner", "snap_gravity")},
    "amp_gym.envs.task": {
        name: f"{_OBSERVATION}.{name}"
        for name in ("ObservationRow", "face_contact_flags", "FACE_NAMES")
    },
}


def moved_names(module: str) -> Callable[[str], NoReturn]:
    """A module ``__getattr__`` for its names that moved (STYLE.md §3: they fail loudly).

    Args:
        module: The module's ``__name__`` (a key of :data:`MOVED`).

    Returns:
        ``__getattr__(name)``: raises ImportError naming the replacement of a moved name,
        AttributeError for any other.
    """
    table = MOVED[module]

    def __getattr__(name: str) -> NoReturn:
        if name in table:
            raise ImportError(f"{module}.{name} is gone: use {table[name]}")
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__
