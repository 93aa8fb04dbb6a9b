"""Small-vector arithmetic without NumPy's per-call overhead.

``np.cross`` and ``np.linalg.norm`` validate axes and broadcast on every call
(tens of microseconds each); the per-contact and per-knot code calls them
thousands of times per env step on single 3-vectors. These helpers compute the
same values for that one case.
"""

from __future__ import annotations

import math

import numpy as np


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors.

    Args:
        a: (3,) vector.
        b: (3,) vector.

    Returns:
        (3,) float array ``a × b``, equal to ``np.cross(a, b)``.
    """
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))


def norm3(a: np.ndarray) -> float:
    """Euclidean norm of a 3-vector, bit for bit ``np.linalg.norm(a)`` (both take ``√(a·a)``)."""
    a = np.asarray(a, dtype=float)
    return math.sqrt(float(a @ a))
