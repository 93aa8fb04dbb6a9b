"""Sign vectors: the one function that turns row values into a mode string.

Every enumerator and the brute-force oracle classify through :func:`sign_vector`, so they
cannot disagree on thresholds. Mode strings use ``'0'``, ``'+'``, ``'-'`` (DESIGN.md).
"""

from __future__ import annotations

import numpy as np

from amp_gym.tolerances import SIGN_TOL
from amp_gym.types import FloatArray

__all__ = ["sign_vector", "sign_leq", "sign_array", "SIGN_CHARS"]

#: Character for the sign -1, 0, +1 (index sign + 1).
SIGN_CHARS = "-0+"


def sign_array(A: FloatArray, v: FloatArray, tol: float = SIGN_TOL) -> np.ndarray:
    """Signs of ``A v`` as integers -1, 0, +1 (relative tolerance).

    ``|A_i · v| <= tol * ‖A_i‖ * ‖v‖`` counts as 0.

    Args:
        A: Rows, shape (m, d).
        v: Vector, shape (d,).
        tol: Relative tolerance (default :data:`~amp_gym.tolerances.SIGN_TOL`).

    Returns:
        Integer array, shape (m,).
    """
    A = np.asarray(A, dtype=np.float64)
    if A.shape[0] == 0:
        return np.zeros(0, dtype=np.int8)
    values = A @ v
    scale = np.linalg.norm(A, axis=1) * float(np.linalg.norm(v))
    out = np.sign(values).astype(np.int8)
    out[np.abs(values) <= tol * scale] = 0
    return out


def sign_vector(A: FloatArray, v: FloatArray, tol: float = SIGN_TOL) -> str:
    """Mode string of ``A v``: one character ``'0'``/``'+'``/``'-'`` per row.

    Args:
        A: Rows, shape (m, d).
        v: Vector, shape (d,).
        tol: Relative tolerance, as in :func:`sign_array`.

    Returns:
        A string of length m.
    """
    return "".join(SIGN_CHARS[s + 1] for s in sign_array(A, v, tol))


def sign_leq(a: str, b: str) -> bool:
    """The face order on sign vectors: ``a <= b`` iff each ``a_i`` is ``'0'`` or ``b_i``.

    (``0 < +``, ``0 < -``, ``+`` and ``-`` incomparable; AMP §3.7.)

    Args:
        a: Sign vector.
        b: Sign vector of the same length.

    Returns:
        Whether the face of ``a`` lies in the closure of the face of ``b``.
    """
    if len(a) != len(b):
        raise ValueError(f"sign vectors of different lengths: {a!r} and {b!r}")
    return all(x == "0" or x == y for x, y in zip(a, b, strict=True))
