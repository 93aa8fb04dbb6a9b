"""Hyperplane preprocessing (AMP Alg. 6) and the linear-algebra helpers around it.

``preprocess_rows`` projects rows onto their numerical column space, drops zero rows,
normalizes, and merges parallel rows, keeping the map back to the original row indices
and signs. Near-degenerate input is *snapped* here: singular values below
``RANK_TOL * σ_max`` are dropped and rows within ``PARALLEL_TOL`` are merged, which is the
project's answer for noisy degenerate scenes (see :mod:`amp_gym.tolerances`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amp_gym.tolerances import PARALLEL_TOL, RANK_TOL, ZERO_ROW_TOL
from amp_gym.types import FloatArray

__all__ = ["ReducedRows", "preprocess_rows", "row_space", "null_space", "lift_affine"]


def row_space(A: FloatArray, tol: float = RANK_TOL) -> FloatArray:
    """Orthonormal basis of the numerical row space of A.

    Args:
        A: Shape (m, d).
        tol: Singular values ``<= tol * σ_max`` count as zero (relative).

    Returns:
        Shape (d, r), orthonormal columns, r the numerical rank.
    """
    A = np.asarray(A, dtype=np.float64)
    d = A.shape[1]
    if A.shape[0] == 0 or not np.any(A):
        return np.zeros((d, 0))
    _, s, vt = np.linalg.svd(A, full_matrices=False)
    r = int(np.sum(s > tol * s[0]))
    return vt[:r].T.copy()


def null_space(A: FloatArray, tol: float = RANK_TOL) -> FloatArray:
    """Orthonormal basis of the numerical null space of A.

    Args:
        A: Shape (m, d).
        tol: Singular values ``<= tol * σ_max`` count as zero (relative).

    Returns:
        Shape (d, d - r), orthonormal columns.
    """
    A = np.asarray(A, dtype=np.float64)
    d = A.shape[1]
    if A.shape[0] == 0 or not np.any(A):
        return np.eye(d)
    _, s, vt = np.linalg.svd(A, full_matrices=True)
    r = int(np.sum(s > tol * s[0]))
    return vt[r:].T.copy()


def lift_affine(A: FloatArray, z: FloatArray) -> FloatArray:
    """Lift the affine system ``A x >= z`` to the linear ``[A, -z] [x; 1] >= 0``.

    Args:
        A: Shape (m, d).
        z: Offsets, shape (m,).

    Returns:
        Shape (m, d + 1); a point x maps to ``[x, 1]``.
    """
    A = np.asarray(A, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64).reshape(-1)
    if z.shape[0] != A.shape[0]:
        raise ValueError(f"z: shape {z.shape}, expected ({A.shape[0]},)")
    return np.column_stack([A, -z])


@dataclass(frozen=True, eq=False)
class ReducedRows:
    """Rows after Alg. 6, with the map back to the input rows.

    Attributes:
        rows: Distinct unit rows, shape (m_reduced, r), in the coordinates of ``basis``.
        one_sided: Shape (m_reduced,), whether each reduced row is a halfspace
            (``row · x >= 0``) rather than a two-sided hyperplane.
        basis: Orthonormal basis of the input's row space, shape (d, r): a reduced point
            x is the input-space point ``basis @ x``.
        row_map: Shape (m,), the reduced row each input row became, -1 for a zero row.
        row_sign: Shape (m,), +1 / -1 when the input row is a positive / negative multiple
            of its reduced row, 0 for a zero row.
    """

    rows: FloatArray
    one_sided: np.ndarray
    basis: FloatArray
    row_map: np.ndarray
    row_sign: np.ndarray

    @property
    def dim(self) -> int:
        """Effective dimension r (the rank of the input rows)."""
        return int(self.basis.shape[1])

    def lift(self, x: FloatArray) -> FloatArray:
        """Map reduced points, shape (..., r), to input-space points, shape (..., d)."""
        return np.asarray(x) @ self.basis.T

    def original_signs(self, reduced: str) -> str:
        """Sign vector over the input rows from one over the reduced rows.

        Args:
            reduced: Sign string of length m_reduced.

        Returns:
            Sign string of length m (zero rows read ``'0'``, negated rows flip).
        """
        out = []
        for target, sgn in zip(self.row_map, self.row_sign, strict=True):
            if target < 0:
                out.append("0")
                continue
            c = reduced[target]
            out.append(c if sgn > 0 or c == "0" else ("-" if c == "+" else "+"))
        return "".join(out)


def preprocess_rows(
    A: FloatArray,
    one_sided: np.ndarray | None = None,
    *,
    rank_tol: float = RANK_TOL,
    parallel_tol: float = PARALLEL_TOL,
) -> ReducedRows:
    """Alg. 6: column-space projection, zero-row removal, normalization, parallel merge.

    Parallel rows merge (the first occurrence is kept). Anti-parallel rows merge only when
    one of them is two-sided (its sign is then the negation of the other's); two
    anti-parallel halfspaces are different constraints and both stay. A two-sided row that
    merges into a halfspace row leaves the halfspace, so order halfspaces first when that
    matters (Alg. 3 passes ``[N_s; T_c]``).

    Args:
        A: Input rows, shape (m, d).
        one_sided: Shape (m,), which rows are halfspaces; default all two-sided.
        rank_tol: Relative singular-value threshold for the column space.
        parallel_tol: Distance between unit rows below which they are parallel.

    Returns:
        The :class:`ReducedRows`.
    """
    A = np.asarray(A, dtype=np.float64)
    m, d = A.shape
    sided = np.zeros(m, dtype=bool) if one_sided is None else np.asarray(one_sided, dtype=bool)
    basis = row_space(A, rank_tol)
    P = A @ basis
    norms = np.linalg.norm(P, axis=1)
    scale = float(norms.max()) if m else 0.0
    row_map = -np.ones(m, dtype=np.int64)
    row_sign = np.zeros(m, dtype=np.int64)
    nonzero = (norms > ZERO_ROW_TOL * scale) if scale > 0.0 else np.zeros(m, dtype=bool)
    U = np.zeros_like(P)
    U[nonzero] = P[nonzero] / norms[nonzero, None]
    # ‖u - w‖ <= tol  ⟺  u · w >= 1 - tol²/2 for unit rows: one Gram matrix for all pairs.
    G = U @ U.T
    close = 1.0 - 0.5 * parallel_tol**2
    kept: list[np.ndarray] = []
    kept_rows: list[int] = []
    kept_sided: list[bool] = []
    kept_flip: list[float] = []  # -1 once a kept row was flipped onto a halfspace
    for i in np.flatnonzero(nonzero):
        g = G[i, kept_rows] * np.asarray(kept_flip)
        match = -1
        for j, dot in enumerate(g):
            if dot >= close:
                match, sign = j, 1
                break
            if dot <= -close and (not sided[i] or not kept_sided[j]):
                match, sign = j, -1
                break
        if match < 0:
            row_map[i], row_sign[i] = len(kept), 1
            kept.append(U[i].copy())
            kept_rows.append(int(i))
            kept_sided.append(bool(sided[i]))
            kept_flip.append(1.0)
            continue
        row_map[i], row_sign[i] = match, sign
        if sided[i] and not kept_sided[match]:
            # A halfspace merged into a two-sided row: the row becomes that halfspace,
            # flipped first if the halfspace is its negative side.
            if sign < 0:
                kept[match] = -kept[match]
                kept_flip[match] = -kept_flip[match]
                row_sign[row_map == match] *= -1
            kept_sided[match] = True
    rows = np.array(kept).reshape(len(kept), basis.shape[1])
    return ReducedRows(rows, np.array(kept_sided, dtype=bool), basis, row_map, row_sign)
