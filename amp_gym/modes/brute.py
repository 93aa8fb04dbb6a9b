"""Brute-force mode enumeration by one LP per sign vector: the test oracle and baseline.

The exponential method of the paper's related work, kept as the oracle every enumerator is
tested against and as the benchmarks' baseline: it tries every sign vector depth-first, row
by row, accepting one by :func:`~amp_gym.modes.interior.realizing_point` and pruning a
prefix whose largest margin is already not above ``INTERIOR_MARGIN`` (sound, same answer,
far fewer LPs); ranks are :func:`~amp_gym.modes.preprocess.face_dims` of the zero rows
(docs/algorithms.md#modes-brute).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from amp_gym.modes.interior import max_margin, realizing_point
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.preprocess import face_dims, null_space, restrict_rows, split_rows
from amp_gym.modes.signs import row_norms
from amp_gym.tolerances import INTERIOR_MARGIN, SIGN_TOL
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
        realizing point, shape (d,), and the face dimension: ``dim Null(A_eq)`` minus the
        rank of the face's zero rows of A on ``Null(A_eq)``
        (:func:`~amp_gym.modes.preprocess.face_dims`; ``d - rank`` without ``A_eq``).
    """
    A = np.asarray(A, dtype=np.float64)
    m, d = A.shape
    A_eq = np.asarray(A_eq, dtype=np.float64).reshape(-1, d)
    A_pos = np.asarray(A_pos, dtype=np.float64).reshape(-1, d)
    # First stage of the elimination: every face lies in Null(A_eq) (as for the
    # enumerators, which work in Null(N_c)); the LPs eliminate a face's zero rows there.
    space = null_space(A_eq) if np.any(A_eq) else None
    slack = SIGN_TOL * np.sqrt(d)
    halfspace = np.array(["-" not in a for a in allowed], dtype=bool)
    # A row equal to an earlier one (a repeated contact) reads the same sign at every v.
    same = [next((i for i in range(j) if np.array_equal(A[i], A[j])), -1) for j in range(m)]
    found: list[tuple[str, FloatArray]] = []

    def rows_of(prefix: str) -> tuple[FloatArray, FloatArray]:
        eq = [np.zeros((0, d))] + [A[j : j + 1] for j, c in enumerate(prefix) if c == "0"]
        pos = [A_pos] + [_SIGN_VALUE[c] * A[j : j + 1] for j, c in enumerate(prefix) if c != "0"]
        return np.vstack(eq), np.vstack(pos)

    def promising(prefix: str, witness: FloatArray | None) -> FloatArray | None:
        # A relaxation of every completion's LP, so pruning is sound: an accepted face's
        # twist (‖v‖_∞ <= 1) reads 0 on its zero rows, |a · v| <= SIGN_TOL ‖a‖ ‖v‖ <=
        # SIGN_TOL √d ‖a‖, and >= 0 on the rest; the leaves eliminate their zero rows
        # with snapping, which is not monotone in the rows, so the prefixes do not.
        # Returns a point whose margin in this relaxation exceeds ``margin`` (the parent
        # prefix's point when it already is one: the relaxation then needs no LP), or None.
        eq, pos = rows_of(prefix)
        ge = np.vstack([eq, -eq, A[len(prefix) :][halfspace[len(prefix) :]]])
        if witness is not None and _relaxed_margin(witness, pos, ge, slack) > margin:
            return witness
        t, v = max_margin(np.zeros((0, d)), pos, ge, space=space, ge_slack=slack)
        return v if t > margin else None

    def visit(prefix: str, witness: FloatArray | None) -> None:
        if len(prefix) == m:
            v = realizing_point(*rows_of(prefix), margin=margin, space=space, A_fixed=A_eq)
            if v is not None:
                found.append((prefix, v))
            return
        i = len(prefix)
        for c in allowed[i] if same[i] < 0 else prefix[same[i]]:
            point = witness
            if i + 1 < m:
                point = promising(prefix + c, witness)
                if point is None:
                    continue
            visit(prefix + c, point)

    visit("", None)
    zero = np.zeros((len(found), m), dtype=bool)
    for f, (s, _) in enumerate(found):
        zero[f] = [c == "0" for c in s]
    dims = face_dims(restrict_rows(A, space), zero)  # dimension inside Null(A_eq)
    return [(s, v, int(r)) for (s, v), r in zip(found, dims, strict=True)]


def _relaxed_margin(v: FloatArray, pos: FloatArray, ge: FloatArray, slack: float) -> float:
    """The margin a point has in a prefix's relaxed LP, or ``-inf`` where it is not feasible.

    Margin of ``v`` scaled to ``‖v‖_∞ <= 1`` on the strict rows (relative to their norms);
    ``-inf`` when a non-negative row is below ``-slack`` times its norm.

    Args:
        v: The point, shape (d,).
        pos: Strict rows, shape (m_pos, d).
        ge: Non-negative rows, shape (m_ge, d).
        slack: The relaxation's slack on ``ge`` (absolute, v bounded by 1).
    """
    size = float(np.max(np.abs(v), initial=0.0))
    pos_norms = row_norms(pos)
    if size == 0.0 or pos.shape[0] == 0 or not np.all(pos_norms > 0.0):
        return -np.inf  # a zero row is never strictly positive
    u = v / max(size, 1.0)
    if np.any(ge @ u < -slack * row_norms(ge)):
        return -np.inf
    return float(np.min(pos @ u / pos_norms))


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
    N_c, N_s, T_c = split_rows(N, T, cs_mode, k)
    faces = brute_faces(T_c, ["+0-"] * T_c.shape[0], N_c, N_s)
    return _lattice(faces, N.shape[1])


def _lattice(faces: list[tuple[str, FloatArray, int]], d: int) -> Lattice:
    signs = [f[0] for f in faces]
    points = np.array([f[1] for f in faces]).reshape(len(faces), d)
    return Lattice(signs, [f[2] for f in faces], points)
