"""Hyperplane preprocessing (AMP Alg. 6) and the linear-algebra helpers around it.

``preprocess_rows`` projects rows onto their numerical column space, drops zero rows,
normalizes and merges parallel rows (snapping near-degenerate input at ``RANK_TOL`` and
``PARALLEL_TOL``), keeping the map back to the original rows; :func:`zero_noise_rows`,
:func:`split_rows`, :func:`project_rows` and :func:`face_dims` are the helpers every
enumerator shares (docs/algorithms.md#modes-preprocess).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from amp_gym.tolerances import PARALLEL_TOL, RANK_TOL, ZERO_ROW_TOL
from amp_gym.types import FloatArray

__all__ = [
    "ReducedRows",
    "preprocess_rows",
    "preprocess_rows_all",
    "zero_noise_rows",
    "row_space",
    "null_space",
    "row_spaces",
    "null_spaces",
    "lift_affine",
    "face_dims",
    "restrict_rows",
    "unit_rows",
    "split_rows",
    "ProjectedRows",
    "project_rows",
    "project_rows_all",
]


def row_space(A: FloatArray, tol: float = RANK_TOL) -> FloatArray:
    """Orthonormal basis of the numerical row space of A.

    Args:
        A: Shape (m, d).
        tol: Singular values ``<= tol * σ_max`` count as zero (relative).

    Returns:
        Shape (d, r), orthonormal columns, r the numerical rank.
    """
    return row_spaces([A], tol)[0]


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
    return null_spaces([A], tol, absolute=absolute)[0]


def _ranked_svd(
    mats: list[FloatArray], full: bool, tol: float, absolute: bool
) -> list[tuple[int, FloatArray] | None]:
    """Numerical rank and ``vt`` of every matrix, one batched SVD call per shape.

    The rank counts singular values ``> tol * σ_max`` (``> tol`` with ``absolute``).
    LAPACK factors each matrix of a stack on its own, so every result is bitwise the one
    a single call gives (``tests/modes/test_preprocess.py`` checks it).

    Returns:
        Per matrix ``(rank, vt)``, or None for a matrix without a non-zero entry.
    """
    out: list[tuple[int, FloatArray] | None] = [None] * len(mats)
    groups: dict[tuple[int, ...], list[int]] = {}
    for i, A in enumerate(mats):
        if A.shape[0]:
            groups.setdefault(A.shape, []).append(i)
    for members in groups.values():
        stack = np.stack([mats[i] for i in members])
        live = stack.reshape(len(members), -1).any(axis=1)
        if not live.all():
            members = [members[j] for j in np.flatnonzero(live).tolist()]
            stack = stack[live]
        if not members:
            continue
        _, s, vt = np.linalg.svd(stack, full_matrices=full)
        ranks = np.sum(s > (tol if absolute else tol * s[:, :1]), axis=1).tolist()
        for j, i in enumerate(members):
            out[i] = (ranks[j], vt[j])
    return out


def row_spaces(mats: list[FloatArray], tol: float = RANK_TOL) -> list[FloatArray]:
    """:func:`row_space` of many matrices (batched by shape; bitwise the same results).

    Args:
        mats: Matrices, each of shape (m_i, d_i).
        tol: Relative singular-value threshold.

    Returns:
        One basis per matrix, shape (d_i, r_i).
    """
    mats = [np.asarray(A, dtype=np.float64) for A in mats]
    out = []
    for A, found in zip(mats, _ranked_svd(mats, False, tol, False), strict=True):
        out.append(np.zeros((A.shape[1], 0)) if found is None else found[1][: found[0]].T.copy())
    return out


def null_spaces(
    mats: list[FloatArray], tol: float = RANK_TOL, *, absolute: bool = False
) -> list[FloatArray]:
    """:func:`null_space` of many matrices (batched by shape; bitwise the same results).

    Args:
        mats: Matrices, each of shape (m_i, d_i).
        tol: Singular-value threshold, relative to ``σ_max`` or, with ``absolute``, not.
        absolute: Whether tol is absolute.

    Returns:
        One orthonormal basis per matrix, shape (d_i, d_i - r_i).
    """
    mats = [np.asarray(A, dtype=np.float64) for A in mats]
    out = []
    for A, found in zip(mats, _ranked_svd(mats, True, tol, absolute), strict=True):
        out.append(np.eye(A.shape[1]) if found is None else found[1][found[0] :].T.copy())
    return out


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
    R[np.linalg.norm(R, axis=-1) <= tol * np.linalg.norm(A, axis=-1)] = 0.0
    return R


def unit_rows(A: FloatArray) -> FloatArray:
    """The rows of A scaled to unit length (zero rows stay zero), shape (m, d).

    Which hyperplanes are independent does not depend on how their rows are scaled, so
    rank decisions on a face's zero rows (:func:`face_dims`, the existence LP of
    :func:`~amp_gym.modes.interior.max_margin`) are taken on unit rows, as Alg. 6 merges
    parallel rows after normalizing them.
    """
    A = np.asarray(A, dtype=np.float64)
    norms = np.linalg.norm(A, axis=-1, keepdims=True)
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
    return _projected(N_s, T_c, null_space(N_c))


def _projected(N_s: FloatArray, T_c: FloatArray, B: FloatArray) -> ProjectedRows:
    A = np.vstack([N_s, T_c]).reshape(-1, B.shape[0])
    return ProjectedRows(A, B, A @ B, np.linalg.norm(A, axis=1))


def project_rows_all(
    N: FloatArray, T: FloatArray, cs_modes: list[str], k: int
) -> list[tuple[FloatArray, int, ProjectedRows]]:
    """:func:`split_rows` and :func:`project_rows` for every cs-mode of a scene at once.

    The rows are gathered and projected for all cs-modes with the same number of
    contacting contacts at once, and the null spaces of the ``N_c`` taken in one batched
    SVD per shape (:func:`null_spaces`), so every result is the one the single calls give.

    Args:
        N: Normal rows, shape (n_contacts, d).
        T: Tangent rows, shape (n_contacts * k, d), contact-major.
        cs_modes: cs-mode strings, one ``'0'``/``'+'`` per contact.
        k: Tangent rows per contact.

    Returns:
        Per cs-mode ``(N_c, n_s, projected)``: its contacting normal rows, shape (n_c, d),
        its number of separating rows, and its :class:`ProjectedRows`.
    """
    n, d = N.shape
    out: list[tuple[FloatArray, int, ProjectedRows] | None] = [None] * len(cs_modes)
    contacting = [[i for i, c in enumerate(mode) if c == "0"] for mode in cs_modes]
    groups: dict[int, list[int]] = {}
    for j, rows in enumerate(contacting):
        groups.setdefault(len(rows), []).append(j)
    for n_c, members in groups.items():
        # One gather per number of contacting contacts: the same rows split_rows takes.
        G = len(members)
        C = np.array([contacting[j] for j in members], dtype=np.intp).reshape(G, n_c)
        S = np.array(
            [[i for i, c in enumerate(cs_modes[j]) if c == "+"] for j in members], dtype=np.intp
        ).reshape(G, n - n_c)
        N_c = N[C].reshape(G, n_c, d)
        tangent = (C[:, :, None] * k + np.arange(k)).reshape(G, n_c * k)
        A = np.concatenate([N[S].reshape(G, n - n_c, d), T[tangent].reshape(G, -1, d)], axis=1)
        norm_A = np.sqrt(np.add.reduce(A * A, axis=2))  # np.linalg.norm(A_i, axis=1), bitwise
        bases = null_spaces(list(N_c))
        widths: dict[int, list[int]] = {}
        for g, B in enumerate(bases):
            widths.setdefault(B.shape[1], []).append(g)
        for same in widths.values():
            # matmul multiplies each matrix of a stack on its own: bitwise A_i @ B_i
            H = np.matmul(A[same], np.stack([bases[g] for g in same]))
            for h, g in enumerate(same):
                proj = ProjectedRows(A[g], bases[g], H[h], norm_A[g])
                out[members[g]] = (N_c[g], n - n_c, proj)
    return out  # type: ignore[return-value]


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
    return preprocess_rows_all(
        [A],
        [one_sided],
        rank_tol=rank_tol,
        parallel_tol=parallel_tol,
        row_scales=None if row_scale is None else [row_scale],
    )[0]


def preprocess_rows_all(
    mats: list[FloatArray],
    one_sided: list[np.ndarray | None],
    *,
    rank_tol: float = RANK_TOL,
    parallel_tol: float = PARALLEL_TOL,
    row_scales: list[FloatArray] | None = None,
) -> list[ReducedRows]:
    """:func:`preprocess_rows` of many row sets (e.g. every cs-mode of a scene) at once.

    The column spaces are taken in one batched SVD per shape (:func:`row_spaces`); every
    result is the one :func:`preprocess_rows` gives for that row set alone.

    Args:
        mats: Row sets, each of shape (m_i, d_i).
        one_sided: Per row set, shape (m_i,) or None (as for :func:`preprocess_rows`).
        rank_tol: Relative singular-value threshold for the column spaces.
        parallel_tol: Distance between unit rows below which they are parallel.
        row_scales: Per row set, shape (m_i,): the row norms before the caller's
            projection (as ``row_scale`` of :func:`preprocess_rows`), or None.

    Returns:
        One :class:`ReducedRows` per row set.
    """
    mats = [np.asarray(A, dtype=np.float64) for A in mats]
    if row_scales is not None:
        # Zeroed before the column space is taken: noise rows must not span anything.
        mats = _zero_projected_noise(mats, row_scales, rank_tol)
    bases = row_spaces(mats, rank_tol)
    sided = [
        np.zeros(A.shape[0], dtype=bool) if o is None else np.asarray(o, dtype=bool)
        for A, o in zip(mats, one_sided, strict=True)
    ]
    out: list[ReducedRows | None] = [None] * len(mats)
    groups: dict[tuple[tuple[int, ...], tuple[int, ...]], list[int]] = {}
    for i, (A, basis) in enumerate(zip(mats, bases, strict=True)):
        groups.setdefault((A.shape, basis.shape), []).append(i)
    for members in groups.values():
        merged = _merge_rows(mats, sided, bases, members, parallel_tol)
        for i, R in zip(members, merged, strict=True):
            out[i] = R
    return out  # type: ignore[return-value]


def _zero_projected_noise(
    mats: list[FloatArray], row_scales: list[FloatArray], rank_tol: float
) -> list[FloatArray]:
    """Rows of norm ``<= rank_tol`` times their ``row_scale`` set to 0 (stacked by shape).

    The row norms of a stack are those of each matrix alone, bitwise (the reduction runs
    along each row), so this is :func:`preprocess_rows`'s test one row set at a time.
    """
    out = list(mats)
    groups: dict[tuple[int, ...], list[int]] = {}
    for i, A in enumerate(mats):
        groups.setdefault(A.shape, []).append(i)
    for members in groups.values():
        A = np.stack([mats[i] for i in members])  # (n_sets, m, d)
        scale = np.stack([np.asarray(row_scales[i], dtype=np.float64).reshape(-1) for i in members])
        norms = np.sqrt(np.add.reduce(A * A, axis=2))  # np.linalg.norm(A_i, axis=1), bitwise
        Z = np.where((norms <= rank_tol * scale)[:, :, None], 0.0, A)
        for j, i in enumerate(members):
            out[i] = Z[j]
    return out


def _merge_rows(
    mats: list[FloatArray],
    sided: list[np.ndarray],
    bases: list[FloatArray],
    members: list[int],
    parallel_tol: float,
) -> list[ReducedRows]:
    """Alg. 6 after the column space: zero rows, normalization, parallel merge.

    For the row sets ``members`` of ``mats`` (one shape, bases of one shape): the
    projections, norms and Gram matrices are stacked (matmul and the reductions treat each
    matrix of a stack on its own: bitwise the results of one matrix at a time), and only
    a row set with a parallel pair goes through the merge loop.
    """
    A = np.stack([mats[i] for i in members])  # (n_sets, m, d)
    n_sets, m = A.shape[:2]
    if m == 0:
        return [
            ReducedRows(
                np.zeros((0, bases[i].shape[1])),
                np.zeros(0, dtype=bool),
                bases[i],
                np.zeros(0, dtype=np.int64),
                np.zeros(0, dtype=np.int64),
            )
            for i in members
        ]
    P = np.matmul(A, np.stack([bases[i] for i in members]))  # (n_sets, m, r)
    norms = np.sqrt(np.add.reduce(P * P, axis=2))  # np.linalg.norm(P_i, axis=1), bitwise
    scale = norms.max(axis=1)
    nonzero = (norms > ZERO_ROW_TOL * scale[:, None]) & (scale > 0.0)[:, None]
    U = np.zeros_like(P)
    U[nonzero] = P[nonzero] / norms[nonzero][:, None]
    # ‖u - w‖ <= tol  ⟺  u · w >= 1 - tol²/2 for unit rows: one Gram matrix for all pairs.
    G = np.matmul(U, U.transpose(0, 2, 1))
    close = 1.0 - 0.5 * parallel_tol**2
    pairs = (np.abs(G) >= close) & nonzero[:, :, None] & nonzero[:, None, :]
    pairs[:, np.arange(m), np.arange(m)] = False
    any_pair = pairs.any(axis=(1, 2)).tolist()
    out = []
    for j, i in enumerate(members):
        live = np.flatnonzero(nonzero[j])
        if any_pair[j]:
            out.append(_merge_parallel(U[j], G[j], pairs[j], live, sided[i], bases[i], close))
            continue
        # nothing merges: every non-zero row is its own reduced row
        row_map = -np.ones(m, dtype=np.int64)
        row_map[live] = np.arange(live.size)
        rows = U[j][live].reshape(live.size, bases[i].shape[1])
        out.append(
            ReducedRows(rows, sided[i][live].copy(), bases[i], row_map, nonzero[j].astype(np.int64))
        )
    return out


def _merge_parallel(
    U: FloatArray,
    G: FloatArray,
    pairs: np.ndarray,
    live: np.ndarray,
    sided: np.ndarray,
    basis: FloatArray,
    close: float,
) -> ReducedRows:
    """The parallel merge of one row set: unit rows U (zero rows 0), Gram matrix G.

    Row i merges into the first kept row q with ``±G[i, q] >= close`` (parallel, or
    anti-parallel when one of them is two-sided); only the rows ``pairs`` marks for i
    can pass that test (``|G[i, q]| >= close``), so only they are tried, in kept order.

    Args:
        U: Unit projected rows, shape (m, r); zero rows are 0.
        G: ``U Uᵀ``, shape (m, m).
        pairs: Shape (m, m), bool: ``|G| >= close`` between non-zero rows, diagonal False.
        live: Indices of the non-zero rows.
        sided: Shape (m,), which rows are halfspaces.
        basis: The column-space basis, shape (d, r).
        close: ``|u · w| >= close`` is parallel.
    """
    m = U.shape[0]
    row_map_l = [-1] * m
    row_sign_l = [0] * m
    sided_l = sided.tolist()
    partners: list[list[int]] = [[] for _ in range(m)]
    for i, q in np.argwhere(pairs).tolist():  # row-major: each row's partners ascending
        if q < i:
            partners[i].append(q)
    kept_rows: list[int] = []
    kept_sided: list[bool] = []
    kept_flip: list[float] = []  # -1 once a kept row was flipped onto a halfspace
    kept_of = [-1] * m  # row -> its index among the kept rows
    for i in live.tolist():
        match = -1
        sign = 0
        for q in partners[i]:  # kept rows are ascending, so this is the kept order
            j = kept_of[q]
            if j < 0:
                continue
            dot = float(G[i, q]) * kept_flip[j]
            if dot >= close:
                match, sign = j, 1
                break
            if dot <= -close and (not sided_l[i] or not kept_sided[j]):
                match, sign = j, -1
                break
        if match < 0:
            row_map_l[i], row_sign_l[i] = len(kept_rows), 1
            kept_of[i] = len(kept_rows)
            kept_rows.append(i)
            kept_sided.append(sided_l[i])
            kept_flip.append(1.0)
            continue
        row_map_l[i], row_sign_l[i] = match, sign
        if sided_l[i] and not kept_sided[match]:
            # A halfspace merged into a two-sided row: the row becomes that halfspace,
            # flipped first if the halfspace is its negative side.
            if sign < 0:
                kept_flip[match] = -kept_flip[match]
                for t in range(m):
                    if row_map_l[t] == match:
                        row_sign_l[t] = -row_sign_l[t]
            kept_sided[match] = True
    rows = U[kept_rows] * np.asarray(kept_flip)[:, None]
    rows = rows.reshape(len(kept_rows), basis.shape[1])
    return ReducedRows(
        rows,
        np.array(kept_sided, dtype=bool),
        basis,
        np.array(row_map_l, dtype=np.int64),
        np.array(row_sign_l, dtype=np.int64),
    )
