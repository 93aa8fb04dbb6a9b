"""Hyperplane preprocessing (AMP Alg. 6) and the linear-algebra helpers around it.

``preprocess_rows`` projects rows onto their numerical column space, drops zero rows,
normalizes, and merges parallel rows, keeping the map back to the original row indices
and signs. Near-degenerate input is *snapped* here: singular values below
``RANK_TOL * σ_max`` are dropped and rows within ``PARALLEL_TOL`` are merged, which is the
project's answer for noisy degenerate scenes (see :mod:`amp_gym.tolerances`).

Rows given directly (the row-level API of :mod:`amp_gym.modes.enumerate`: multi-body or
Jacobian input) can carry rows that are numerical noise: e.g. two rows, exact negatives
of each other, some 1e14 times shorter than the others (GJK output on box-on-box): every
later decision is relative to a row's own norm, so such a row would read as a real
constraint. :func:`zero_noise_rows` makes them exact zero rows first (Alg. 6's zero-row
removal, relative to the matrix's scale), for every method alike.

Also here, shared by every enumerator: :func:`split_rows` (a cs-mode's ``N_c``, ``N_s``,
``T_c``), :func:`project_rows` (the ss enumerators' rows ``[N_s; T_c]`` on ``Null(N_c)``)
and :func:`face_dims` (the dimension of a face from its zero rows, the lattice rank).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amp_gym.tolerances import PARALLEL_TOL, RANK_TOL, ZERO_ROW_TOL
from amp_gym.types import FloatArray

__all__ = [
    "ReducedRows",
    "preprocess_rows",
    "zero_noise_rows",
    "row_space",
    "null_space",
    "lift_affine",
    "face_dims",
    "restrict_rows",
    "unit_rows",
    "split_rows",
    "ProjectedRows",
    "project_rows",
]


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


def null_space(A: FloatArray, tol: float = RANK_TOL, *, absolute: bool = False) -> FloatArray:
    """Orthonormal basis of the numerical null space of A.

    Args:
        A: Shape (m, d).
        tol: Singular values ``<= tol * σ_max`` count as zero (relative), or ``<= tol``
            with ``absolute`` (for unit rows, as :func:`face_dims` decides).
        absolute: Whether tol is absolute.

    Returns:
        Shape (d, d - r), orthonormal columns.
    """
    A = np.asarray(A, dtype=np.float64)
    d = A.shape[1]
    if A.shape[0] == 0 or not np.any(A):
        return np.eye(d)
    _, s, vt = np.linalg.svd(A, full_matrices=True)
    r = int(np.sum(s > (tol if absolute else tol * s[0])))
    return vt[r:].T.copy()


def restrict_rows(A: FloatArray, B: FloatArray | None, tol: float = RANK_TOL) -> FloatArray:
    """Rows in coordinates of a subspace: ``A @ B``, with the rows that vanish there zeroed.

    A row whose restriction has norm ``<= tol`` times its own norm lies in the span the
    subspace leaves out (e.g. a tangent row of a wall equal to the floor's normal row, on
    ``Null(N_c)``): it is zero on the subspace, as Alg. 6 decides with ``row_scale``.

    Args:
        A: Rows, shape (m, d).
        B: Orthonormal basis of the subspace, shape (d, d0), or None for ``R^d``.
        tol: Relative threshold.

    Returns:
        Shape (m, d0) (A itself when B is None).
    """
    A = np.asarray(A, dtype=np.float64)
    if B is None:
        return A
    R = A @ B
    R[np.linalg.norm(R, axis=1) <= tol * np.linalg.norm(A, axis=1)] = 0.0
    return R


def unit_rows(A: FloatArray) -> FloatArray:
    """The rows of A scaled to unit length (zero rows stay zero), shape (m, d).

    Which hyperplanes are independent does not depend on how their rows are scaled, so
    rank decisions on a face's zero rows (:func:`face_dims`, the existence LP of
    :func:`~amp_gym.modes.interior.max_margin`) are taken on unit rows, as Alg. 6 merges
    parallel rows after normalizing them.
    """
    A = np.asarray(A, dtype=np.float64)
    norms = np.linalg.norm(A, axis=1, keepdims=True)
    return np.divide(A, norms, out=np.zeros_like(A), where=norms > 0.0)


def face_dims(A: FloatArray, zero: np.ndarray, tol: float = RANK_TOL) -> np.ndarray:
    """Dimension of each face from its zero rows: ``d - rank(A[zero])`` (the lattice rank).

    The numerical rank counts singular values ``σ > tol`` of each face's zero rows
    scaled to unit length (:func:`unit_rows`; ``σ_max >= 1`` for unit rows, so this is
    ``RANK_TOL`` relative to a scale of 1, and unlike a test relative to ``σ_max`` it is
    monotone: more zero rows never give a smaller rank, by interlacing). They are taken
    as the square roots of the eigenvalues of the Gram matrices ``Âᵀ Â`` (one batched
    call for all faces), so the test is ``λ > tol²``.

    Args:
        A: Rows, shape (m, d).
        zero: Shape (n_faces, m), bool: the rows each face keeps at 0.
        tol: Relative singular-value threshold.

    Returns:
        Shape (n_faces,), int64.
    """
    A = np.asarray(A, dtype=np.float64)
    zero = np.asarray(zero, dtype=bool)
    zero = zero.reshape(zero.shape[0] if zero.ndim else 0, A.shape[0])
    d = A.shape[1]
    if zero.shape[0] == 0 or zero.shape[1] == 0 or d == 0:
        return np.full(zero.shape[0], d, dtype=np.int64)
    Z = zero[:, :, None] * unit_rows(A)[None, :, :]  # (n_faces, m, d)
    lam = np.linalg.eigvalsh(np.swapaxes(Z, 1, 2) @ Z)  # ascending, (n_faces, d)
    rank = np.sum(lam > tol**2, axis=1)
    return (d - rank).astype(np.int64)


def split_rows(
    N: FloatArray, T: FloatArray, cs_mode: str, k: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """A cs-mode's rows: contacting normals, separating normals, contacting tangents.

    Args:
        N: Normal rows, shape (n_contacts, d).
        T: Tangent rows, shape (n_contacts * k, d), contact-major (row ``i * k + j``).
        cs_mode: One character per contact, ``'0'`` contacting, ``'+'`` separating.
        k: Tangent rows per contact.

    Returns:
        ``(N_c, N_s, T_c)``: shapes (n_c, d), (n_s, d) and (n_c * k, d), scene order
        (T_c contact-major).
    """
    d = N.shape[1]
    contacting = [i for i, c in enumerate(cs_mode) if c == "0"]
    separating = [i for i, c in enumerate(cs_mode) if c == "+"]
    T_c = T[[i * k + j for i in contacting for j in range(k)]].reshape(-1, d)
    return N[contacting].reshape(-1, d), N[separating].reshape(-1, d), T_c


@dataclass(frozen=True, eq=False)
class ProjectedRows:
    """The rows ``A = [N_s; T_c]`` of a cs-mode on ``Null(N_c)``, before Alg. 6.

    Attributes:
        A: The input rows ``[N_s; T_c]``, shape (n_s + n_t, d).
        B: Orthonormal basis of ``Null(N_c)``, shape (d, d0) (``I`` without ``N_c``).
        H: ``A @ B``, shape (n_s + n_t, d0): the rows in ``Null(N_c)`` coordinates.
        norm_A: Norms of the input rows, shape (n_s + n_t,) (the row scale of Alg. 6).
    """

    A: FloatArray
    B: FloatArray
    H: FloatArray
    norm_A: FloatArray


def project_rows(N_c: FloatArray, N_s: FloatArray, T_c: FloatArray) -> ProjectedRows:
    """Stack ``[N_s; T_c]`` and express it in coordinates of ``Null(N_c)`` (Alg. 3 line 3).

    Args:
        N_c: Contacting normal rows, shape (n_c, d).
        N_s: Separating normal rows, shape (n_s, d).
        T_c: Contacting tangent rows, shape (n_t, d).

    Returns:
        The :class:`ProjectedRows`.
    """
    d = N_s.shape[1]
    B = null_space(N_c) if N_c.shape[0] else np.eye(d)
    A = np.vstack([N_s, T_c]).reshape(-1, d)
    return ProjectedRows(A, B, A @ B, np.linalg.norm(A, axis=1))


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

    def original_sign_matrix(self, S: np.ndarray) -> np.ndarray:
        """Sign vectors over the input rows from sign vectors over the reduced rows.

        The vectorized form of :meth:`original_signs` (zero rows read 0, rows merged with
        sign -1 flip), for many faces at once.

        Args:
            S: Signs over the reduced rows, -1/0/+1, shape (n_faces, m_reduced).

        Returns:
            Signs over the input rows, -1/0/+1, shape (n_faces, m), int8.
        """
        S = np.asarray(S, dtype=np.int8)
        # Column -1 of the padded matrix is a zero column: zero input rows read 0.
        padded = np.hstack([S, np.zeros((S.shape[0], 1), dtype=np.int8)])
        return padded[:, self.row_map] * self.row_sign[None, :].astype(np.int8)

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


def zero_noise_rows(A: FloatArray, tol: float = ZERO_ROW_TOL) -> FloatArray:
    """Rows that are noise relative to the matrix's scale, set to exact zero rows.

    Args:
        A: Rows, shape (m, d).
        tol: A row with norm ``<= tol * max_i ‖A_i‖`` is a zero row (relative).

    Returns:
        Shape (m, d): A itself when no row is noise, else a copy with those rows zeroed.
    """
    A = np.asarray(A, dtype=np.float64)
    if A.shape[0] == 0:
        return A
    norms = np.linalg.norm(A, axis=1)
    noise = norms <= tol * float(norms.max())
    if not np.any(noise & (norms > 0.0)):
        return A
    return np.where(noise[:, None], 0.0, A)


def preprocess_rows(
    A: FloatArray,
    one_sided: np.ndarray | None = None,
    *,
    rank_tol: float = RANK_TOL,
    parallel_tol: float = PARALLEL_TOL,
    row_scale: FloatArray | None = None,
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
        row_scale: Shape (m,), the norm of each row before the caller projected it (e.g.
            onto ``Null(N_c)``), or None. With it, a row whose projected norm is
            ``<= rank_tol`` times its ``row_scale`` is a zero row: it lies in the span the
            caller projected out. Without it, zero rows are decided relative to the
            largest row (``ZERO_ROW_TOL``), which fails when *every* row was projected to
            noise (then the largest row is noise too).

    Returns:
        The :class:`ReducedRows`.
    """
    A = np.asarray(A, dtype=np.float64)
    m, d = A.shape
    sided = np.zeros(m, dtype=bool) if one_sided is None else np.asarray(one_sided, dtype=bool)
    if row_scale is not None:
        scale_in = np.asarray(row_scale, dtype=np.float64).reshape(m)
        # Zeroed before the column space is taken: noise rows must not span anything.
        A = np.where((np.linalg.norm(A, axis=1) <= rank_tol * scale_in)[:, None], 0.0, A)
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
