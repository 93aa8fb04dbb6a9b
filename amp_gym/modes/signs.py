"""Sign vectors: the one function that turns row values into a mode string.

Every enumerator and the brute-force oracle classify through :func:`sign_vector`, so they
cannot disagree on thresholds. Mode strings use ``'0'``, ``'+'``, ``'-'`` (DESIGN.md).
"""

from __future__ import annotations

import numpy as np

from amp_gym.tolerances import SIGN_TOL
from amp_gym.types import FloatArray

__all__ = [
    "sign_vector",
    "sign_leq",
    "sign_array",
    "sign_matrix",
    "row_norms",
    "sign_strings",
    "sign_codes",
    "SIGN_CHARS",
]

#: Character for the sign -1, 0, +1 (index sign + 1).
SIGN_CHARS = "-0+"

_SIGN_BYTES = np.frombuffer(SIGN_CHARS.encode("ascii"), dtype=np.uint8)  # index sign + 1
_CODE_OF_BYTE = np.zeros(256, dtype=np.int8)
_CODE_OF_BYTE[_SIGN_BYTES] = [-1, 0, 1]


def sign_array(
    A: FloatArray,
    v: FloatArray,
    tol: float = SIGN_TOL,
    *,
    values: FloatArray | None = None,
    norms: FloatArray | None = None,
) -> np.ndarray:
    """Signs of ``A v`` as integers -1, 0, +1 (relative tolerance).

    ``|A_i · v| <= tol * ‖A_i‖ * ‖v‖`` counts as 0.

    Args:
        A: Rows, shape (m, d).
        v: Vector, shape (d,).
        tol: Relative tolerance (default :data:`~amp_gym.tolerances.SIGN_TOL`).
        values: ``A @ v``, shape (m,), when the caller has it.
        norms: ``np.linalg.norm(A, axis=1)``, shape (m,), when the caller has it.

    Returns:
        Integer array, shape (m,).
    """
    A = np.asarray(A, dtype=np.float64)
    if A.shape[0] == 0:
        return np.zeros(0, dtype=np.int8)
    if values is None:
        values = A @ v
    if norms is None:
        norms = np.linalg.norm(A, axis=1)
    scale = norms * float(np.linalg.norm(v))
    out = np.sign(values).astype(np.int8)
    out[np.abs(values) <= tol * scale] = 0
    return out


def sign_matrix(
    points: FloatArray,
    A: FloatArray,
    tol: float = SIGN_TOL,
    *,
    values: FloatArray | None = None,
    norms: tuple[FloatArray, FloatArray] | None = None,
) -> np.ndarray:
    """:func:`sign_array` of every point at once: entry (f, i) is the sign of ``A_i · v_f``.

    The same test, ``|A_i · v| <= tol * ‖A_i‖ * ‖v‖`` counts as 0, for n points (or a
    stack: points (G, n, d) against rows (G, m, d) give shape (G, n, m)).

    Args:
        points: Shape (n, d).
        A: Rows, shape (m, d).
        tol: Relative tolerance (default :data:`~amp_gym.tolerances.SIGN_TOL`).
        values: ``points @ A.T``, shape (n, m), when the caller has it.
        norms: ``(‖v_f‖, ‖A_i‖)``, shapes (n,) and (m,), when the caller has them.

    Returns:
        Integer array, shape (n, m).
    """
    points = np.asarray(points, dtype=np.float64)
    A = np.asarray(A, dtype=np.float64)
    if values is None:
        values = points @ np.swapaxes(A, -1, -2)
    if norms is None:
        norms = (row_norms(points), row_norms(A))
    out = np.sign(values).astype(np.int8)
    out[np.abs(values) <= tol * (norms[0][..., :, None] * norms[1][..., None, :])] = 0
    return out


def row_norms(A: FloatArray) -> FloatArray:
    """Euclidean norm of each row, shape (m,) (``np.linalg.norm(A, axis=1)``, faster).

    A stack of matrices, shape (..., m, d), gives shape (..., m).
    """
    return np.sqrt(np.einsum("...ij,...ij->...i", A, A))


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


def sign_strings(S: np.ndarray) -> list[str]:
    """Mode strings of integer sign vectors: shape (n, m), -1/0/+1 -> n strings of length m."""
    S = np.asarray(S)
    n, width = S.shape
    if width == 0:
        return [""] * n
    chars = _SIGN_BYTES[S + 1].tobytes().decode("ascii")
    return [chars[i * width : (i + 1) * width] for i in range(n)]


def sign_codes(signs: list[str], width: int) -> np.ndarray:
    """Integer sign vectors of mode strings (the inverse of :func:`sign_strings`).

    Args:
        signs: n strings of ``'-'``, ``'0'``, ``'+'``, each of length ``width``.
        width: Their length m.

    Returns:
        Shape (n, m), int8, -1/0/+1.
    """
    raw = np.frombuffer("".join(signs).encode("ascii"), dtype=np.uint8)
    return _CODE_OF_BYTE[raw].reshape(len(signs), width)
