"""Brute-force mode enumeration by one LP per sign vector: the test oracle and baseline.

This is the exponential method of the paper's related work, kept as the *oracle* every
enumerator is tested against and as the baseline of the benchmarks -- not as an algorithm
to use. It tries every sign vector (``{0,+}`` per normal row for cs-modes, ``{+,0,-}`` per
tangent row for ss-modes) and accepts one when the largest-margin LP of
:func:`~amp_gym.modes.interior.max_margin` exceeds ``INTERIOR_MARGIN``. Sign vectors are
tried depth-first, row by row, and a prefix whose LP is already infeasible prunes all its
completions (they are infeasible too): same answer, far fewer LPs.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from amp_gym.modes.interior import max_margin
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.preprocess import row_space
from amp_gym.tolerances import INTERIOR_MARGIN
from amp_gym.types import FloatArray

__all__ = ["enumerate_cs_brute", "enumerate_ss_brute", "brute_faces"]

_SIGN_VALUE = {"+": 1.0, "-": -1.0}


def brute_faces(
    A: FloatArray,
    allowed: Sequence[str],
    A_eq: FloatArray,
    A_pos: FloatArray,
    margin: float = INTERIOR_MARGIN,
) -> list[tuple[str, FloatArray, int]]:
    """All sign vectors over the rows of A that some v realizes, by pruned search.

    Args:
        A: Rows to classify, shape (m, d).
        allowed: Per row, the sign characters it may take (``"0+"`` for a halfspace,
            ``"+0-"`` for a hyperplane).
        A_eq: Rows every v must satisfy with equality, shape (m_eq, d).
        A_pos: Rows every v must make strictly positive, shape (m_pos, d).
        margin: A face exists when its LP margin exceeds this.

    Returns:
        ``(signs, v, rank)`` per face, in depth-first order: the sign string over A, a
        realizing point, shape (d,), and the face dimension ``d - rank(equalities)``.
    """
    A = np.asarray(A, dtype=np.float64)
    m, d = A.shape
    halfspace = np.array(["-" not in a for a in allowed], dtype=bool)
    out: list[tuple[str, FloatArray, int]] = []

    def feasible(prefix: str) -> tuple[bool, FloatArray]:
        i = len(prefix)
        eq = [A_eq] + [A[j : j + 1] for j, c in enumerate(prefix) if c == "0"]
        pos = [A_pos] + [_SIGN_VALUE[c] * A[j : j + 1] for j, c in enumerate(prefix) if c != "0"]
        ge = A[i:][halfspace[i:]]
        t, v = max_margin(np.vstack(eq), np.vstack(pos), ge)
        return t > margin, v

    def visit(prefix: str) -> None:
        i = len(prefix)
        if i == m:
            ok, v = feasible(prefix)
            if ok:
                eq = np.vstack([A_eq] + [A[j : j + 1] for j, c in enumerate(prefix) if c == "0"])
                out.append((prefix, v, d - row_space(eq).shape[1]))
            return
        for c in allowed[i]:
            if i + 1 < m:
                ok, _ = feasible(prefix + c)
                if not ok:
                    continue
            visit(prefix + c)

    visit("")
    return out


def enumerate_cs_brute(N: FloatArray) -> Lattice:
    """cs-modes by brute force: every ``{0,+}^n`` sign vector tested by LP (oracle).

    Args:
        N: Normal rows, shape (n_contacts, d); ``N v >= 0`` is non-penetration.

    Returns:
        The cs lattice: sign vectors over the rows of N, face dimensions, interior points
        in the coordinates N acts on.
    """
    N = np.asarray(N, dtype=np.float64)
    d = N.shape[1]
    faces = brute_faces(N, ["0+"] * N.shape[0], np.zeros((0, d)), np.zeros((0, d)))
    return _lattice(faces, d)


def enumerate_ss_brute(N: FloatArray, T: FloatArray, cs_mode: str, k: int) -> Lattice:
    """ss-modes of one cs-mode by brute force over ``{+,0,-}`` per tangent row (oracle).

    Args:
        N: Normal rows, shape (n_contacts, d).
        T: Tangent rows, shape (n_contacts * k, d), contact-major.
        cs_mode: The cs-mode string (``'0'`` contacting, ``'+'`` separating).
        k: Tangent rows per contact.

    Returns:
        The ss lattice of the cs-mode: sign vectors over the tangent rows of its
        contacting contacts, face dimensions, interior points (coordinates of N).
    """
    N = np.asarray(N, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    d = N.shape[1]
    contacting = [i for i, c in enumerate(cs_mode) if c == "0"]
    separating = [i for i, c in enumerate(cs_mode) if c == "+"]
    T_c = T[[i * k + j for i in contacting for j in range(k)]].reshape(-1, d)
    faces = brute_faces(T_c, ["+0-"] * T_c.shape[0], N[contacting].reshape(-1, d), N[separating])
    return _lattice(faces, d)


def _lattice(faces: list[tuple[str, FloatArray, int]], d: int) -> Lattice:
    signs = [f[0] for f in faces]
    points = np.array([f[1] for f in faces]).reshape(len(faces), d)
    return Lattice(signs, [f[2] for f in faces], points)
