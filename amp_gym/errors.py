"""Set of error classes for amp_gym.

Every error the library raises on purpose derives from :class:`AmpGymError`, so a caller
can catch the library's complaints without catching its bugs. The command line turns an
``AmpGymError`` into one line on stderr and exit status 2.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "did_you_mean",
    "AmpGymError",
    "SceneError",
    "DegenerateGeometryError",
    "SolverError",
    "SimulationError",
    "DependencyNotInstalled",
    "InvalidOption",
]


class AmpGymError(Exception):
    """Base class of every error amp_gym raises on purpose."""


class SceneError(AmpGymError, ValueError):
    """A scene (file, dict or arrays) is malformed; the message names the field."""


class DegenerateGeometryError(AmpGymError, ValueError):
    """Geometry the algorithms cannot handle: a zero normal, or rows of the wrong shape."""


class SolverError(AmpGymError, RuntimeError):
    """HiGHS returned a status other than optimal or infeasible; the status is named."""


class SimulationError(AmpGymError, RuntimeError):
    """The physics diverged (NaN, deep penetration) or PyBullet refused a request."""


class InvalidOption(AmpGymError, ValueError):
    """An unknown or out-of-range option (env keyword, method name, CLI flag value)."""


class DependencyNotInstalled(AmpGymError, ImportError):
    """An optional dependency is missing; the message gives the install command."""


def did_you_mean(name: object, choices: Iterable[object]) -> str:
    """The suggestion every "unknown name" message ends with: ``'; did you mean "x"?'``.

    Args:
        name: What was given.
        choices: The valid names.

    Returns:
        The suggestion of the closest valid name (difflib), or ``""`` when none is close.
    """
    hint = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1)
    return f'; did you mean "{hint[0]}"?' if hint else ""
