"""Type aliases shared across amp_gym."""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
from numpy.typing import NDArray

#: Float64 array of any shape; docstrings state the shape.
FloatArray: TypeAlias = NDArray[np.float64]

#: An object twist, shape (d,): ``[vx, vy, vz, wx, wy, wz]`` (d = 6) or ``[vx, vy, w]``
#: (d = 3), linear velocity of the object point at the scene origin and angular velocity,
#: both in the scene frame (m/s, rad/s).
Twist: TypeAlias = NDArray[np.float64]

#: A cs-mode (``'0'``/``'+'`` per contact), an ss-mode (``'0'``/``'+'``/``'-'`` per tangent
#: row of the contacting contacts) or a full mode ``"<cs>|<ss>"``.
ModeString: TypeAlias = str

__all__ = ["FloatArray", "Twist", "ModeString"]
