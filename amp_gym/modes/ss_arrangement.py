"""Sliding–sticking modes by incremental partial hyperplane arrangement (AMP Alg. 3).

For a cs-mode the ss-modes are the faces of ``Null(N_c) ∩ H(N_s, 0) ∩ A(T_c)`` whose
separating rows are strictly positive (AMP Thm. 3.6.1, Eq. 25). The rows ``[N_s; T_c]`` are
projected onto ``Null(N_c)`` and preprocessed (Alg. 6), which makes the arrangement
*essential*: every face but the minimal one, ``{0}``, is a pointed polyhedral cone and is
determined by its extreme rays. The face poset is then built the way Edelsbrunner's
incremental algorithm builds an arrangement (Edelsbrunner 2005, Procedures 7.3–7.5) on its
incidence graph, with rays in the role of vertices (the arrangement cut by the unit sphere)
and 2-faces in the role of edges:

- **Initialise** from ``d_eff`` linearly independent rows, halfspaces (``N_s``) first: in
  their coordinates the partial arrangement is the set of ``2^{d_s} 3^{d_eff - d_s}``
  orthant faces (the paper's mixed initialisation). When ``rank(N_s) = d_eff`` the paper
  builds the cone ``H(N_s, 0)`` with a polar convex hull instead; here the remaining ``N_s``
  rows are inserted first, as halfspaces, which yields the same face lattice of that cone
  before any tangent row is added (a documented departure: one code path, no Qhull).
- **Insert** every remaining row ``h``: colour the rays by the sign of ``h · r``
  (:func:`~amp_gym.modes.signs.sign_array`); a face is *red* (cut) when it has rays
  strictly on both sides. A red 2-face, whose two rays ``r₁ (+)`` and ``r₂ (-)`` span it,
  gives the new ray ``(h · r₁) r₂ - (h · r₂) r₁`` on ``h``; a red face ``f`` splits into
  ``f⁺``, ``f⁻`` and ``g = f ∩ h`` with the covers Edelsbrunner's update prescribes (``g``
  under ``f⁺`` and ``f⁻``; ``f⁺`` over the ``+`` facets, the ``+`` parts of the red facets
  and ``g``; ``g`` over the ``h``-parts of the red facets and the faces of ``f`` that lie
  in ``h``). A halfspace row drops every face on its negative side. Only red faces are
  rebuilt; the others get one bitset test and their new sign.
- **Read off** the faces whose ``N_s`` signs are all ``+``: their sign vectors over the
  original ``T_c`` rows (Alg. 6's map undone), dimensions (plus the lineality of the reduced
  rows), interior points (the sum of the unit extreme rays, lifted back to twists) and
  covers.

Numerics. The colouring tolerance of a reduced row is ``SIGN_TOL`` relative to the *input*
row it came from (a row that ``Null(N_c)`` shortens gets a proportionally larger one), so
the arrangement and :func:`~amp_gym.modes.signs.sign_vector` on the input rows agree.
Near-degenerate input snaps in Alg. 6 (rank, parallel rows) and in the colouring (a ray
within the tolerance of ``h`` lies on it). Sign vectors are tracked combinatorially (a new
face inherits its parent's signs), never re-derived numerically, so every face's sign
vector is consistent with the incidences. A face is reported when its interior point
reads exactly its sign vector and has the oracle's margin (``INTERIOR_MARGIN``, as
:mod:`~amp_gym.modes.brute` decides existence); the rare face whose ray sum does not (a
sliver) gets one largest-margin LP, and is dropped when it is thinner than that margin.

Ray sets and sign vectors are Python ``int`` bitsets; ray coordinates live in one numpy array.
"""

from __future__ import annotations

import warnings

import numpy as np

from amp_gym.modes.interior import max_margin
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.preprocess import ReducedRows, null_space, preprocess_rows
from amp_gym.modes.signs import SIGN_CHARS, sign_array
from amp_gym.tolerances import INTERIOR_MARGIN, RANK_TOL, SIGN_TOL
from amp_gym.types import FloatArray

__all__ = ["enumerate_ss_arrangement", "PartialArrangement"]

_SIGN_BYTES = np.frombuffer(SIGN_CHARS.encode("ascii"), dtype=np.uint8)  # index sign + 1
_RED = 2  # colour of a face cut by the inserted hyperplane (the others are -1, 0, +1)


def enumerate_ss_arrangement(
    N: FloatArray, T: FloatArray, cs_mode: str, k: int, tol: float = SIGN_TOL
) -> Lattice:
    """ss-modes of one cs-mode by the partial hyperplane arrangement (AMP Alg. 3).

    Args:
        N: Normal rows, shape (n_contacts, d); ``N v >= 0`` is non-penetration.
        T: Tangent rows, shape (n_contacts * k, d), contact-major (row ``i * k + j``).
        cs_mode: One character per contact, ``'0'`` contacting, ``'+'`` separating.
        k: Tangent rows per contact.
        tol: Relative sign tolerance, as for :func:`~amp_gym.modes.signs.sign_vector` on the
            input rows: a twist v is on the hyperplane of row a when
            ``|a · v| <= tol ‖a‖ ‖v‖``.

    Returns:
        The ss lattice of ``cs_mode``: sign vectors over the tangent rows of its contacting
        contacts (scene order, k per contact), ranks = face dimensions in the d-dimensional
        twist space, interior points, shape (n_modes, d), in the coordinates N acts on
        (each with ``N_c v = 0``, ``N_s v > 0`` and exactly its sign vector), and covers.
        Empty when no velocity keeps ``N_c v = 0`` with ``N_s v > 0`` (not a cs-mode).
    """
    N = np.asarray(N, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    d = N.shape[1]
    contacting = [i for i, c in enumerate(cs_mode) if c == "0"]
    separating = [i for i, c in enumerate(cs_mode) if c == "+"]
    N_c = N[contacting].reshape(-1, d)
    N_s = N[separating].reshape(-1, d)
    T_c = T[[i * k + j for i in contacting for j in range(k)]].reshape(-1, d)
    n_s, m = N_s.shape[0], T_c.shape[0]

    # Alg. 3 line 3: coordinates of Null(N_c); B has shape (d, d0).
    B = null_space(N_c) if N_c.shape[0] else np.eye(d)
    A = np.vstack([N_s, T_c])  # (n_s + m, d)
    H = A @ B  # (n_s + m, d0)
    norm_A = np.linalg.norm(A, axis=1)
    norm_H = np.linalg.norm(H, axis=1)
    # A row in the span of N_c (relative to its own norm) vanishes on Null(N_c).
    H[norm_H <= RANK_TOL * norm_A] = 0.0
    # Alg. 3 line 4: Alg. 6, halfspaces (N_s) first so that T_c rows merge into them.
    one_sided = np.arange(n_s + m) < n_s
    R = preprocess_rows(H, one_sided)
    if np.any(R.row_map[:n_s] < 0):
        # A separating row vanishes on Null(N_c): N_s v > 0 is impossible.
        return _empty(d)
    arrangement = PartialArrangement(
        R.rows, R.one_sided, tol=_reduced_tolerances(R, norm_A, norm_H, tol)
    )
    if arrangement.n_inconsistent:
        warnings.warn(
            f"ss arrangement of cs-mode {cs_mode!r}: {arrangement.n_inconsistent} row "
            "insertion(s) coloured the arrangement inconsistently (input within the sign "
            "tolerance of a degeneracy); the ss lattice may miss or merge faces",
            stacklevel=2,
        )
    return arrangement.ss_lattice(R, B, A, N_c, n_s)


def _reduced_tolerances(
    R: ReducedRows, norm_A: FloatArray, norm_H: FloatArray, tol: float
) -> FloatArray:
    """Per reduced row, the tolerance that matches ``tol`` relative to the input rows.

    For an input row ``a`` with projection ``h = B^T a`` onto ``Null(N_c)`` and a twist
    ``v = B R.basis x`` (orthonormal bases, so ``‖v‖ = ‖x‖``), ``a · v = ‖h‖ ĥ · x``. So
    :func:`~amp_gym.modes.signs.sign_vector`'s test ``|a · v| <= tol ‖a‖ ‖v‖`` on the input
    row is ``|ĥ · x| <= tol (‖a‖ / ‖h‖) ‖x‖`` on the unit reduced row ``ĥ``: rows that
    Null(N_c) shortens get a proportionally larger tolerance (the largest ratio over the
    input rows merged into one reduced row).

    Args:
        R: The preprocessing of the projected rows.
        norm_A: Input row norms, shape (m,).
        norm_H: Projected row norms, shape (m,).
        tol: Relative tolerance on the input rows.

    Returns:
        Shape (m_reduced,).
    """
    out = np.full(R.rows.shape[0], tol)
    kept = R.row_map >= 0
    ratio = norm_A[kept] / norm_H[kept]
    np.maximum.at(out, R.row_map[kept], tol * ratio)
    return out


class PartialArrangement:
    """Face poset of a central partial hyperplane arrangement, built incrementally.

    The faces of ``{x : a_i · x >= 0, i one-sided} ∩ A(rows)`` in ``R^r``, for unit rows
    spanning ``R^r`` (an essential arrangement, as Alg. 6 leaves it). Every face is stored
    as the bitset of its extreme rays (the minimal face ``{0}`` has none), its dimension,
    its sign vector (two bitsets over the rows) and its facets (``down``).

    Args:
        rows: Unit rows, shape (m_rows, r), spanning ``R^r``.
        one_sided: Shape (m_rows,), which rows are halfspaces ``row · x >= 0``.
        tol: Relative sign tolerance for colouring rays against each row, a scalar or
            shape (m_rows,).

    Raises:
        ValueError: The rows do not have rank r.
    """

    def __init__(
        self, rows: FloatArray, one_sided: np.ndarray, tol: float | FloatArray = SIGN_TOL
    ) -> None:
        self.rows = np.asarray(rows, dtype=np.float64)
        self.one_sided = np.asarray(one_sided, dtype=bool)
        m_rows, r = self.rows.shape
        self.tol = np.broadcast_to(np.asarray(tol, dtype=np.float64), (m_rows,))
        self.dim_space = r
        #: Ray coordinates, shape (capacity, r); the first ``n_rays`` are used.
        self._X = np.zeros((max(4 * r, 8), r))
        self.n_rays = 0
        # Per face: ray bitset, dimension, '+' rows bitset, '-' rows bitset, facets.
        self.face_rays: list[int] = []
        self.face_dim: list[int] = []
        self.face_pos: list[int] = []
        self.face_neg: list[int] = []
        self.face_down: list[list[int]] = []
        #: Ids of the faces of the current arrangement.
        self.active: list[int] = []
        #: Insertions whose colouring no arrangement realizes (a cut face with a facet in
        #: the new hyperplane, or a cut 2-face with more than two rays): the input is
        #: within the tolerance of a degeneracy in a way the snapping did not resolve.
        #: 0 on every input the tests cover; the enumerator warns when it is not.
        self.n_inconsistent = 0
        basis = _independent_rows(self.rows, self.one_sided, r)
        if len(basis) != r:
            raise ValueError(f"rows: rank {len(basis)} < {r} columns; preprocess them first")
        self._init_orthants(basis)
        chosen = set(basis)
        rest = [i for i in range(m_rows) if i not in chosen]
        for j in sorted(rest, key=lambda i: not self.one_sided[i]):  # halfspaces first
            self.insert(j)

    # ------------------------------------------------------------------ construction
    @property
    def rays(self) -> FloatArray:
        """Unit ray coordinates, shape (n_rays, r) (rays of dropped faces included)."""
        return self._X[: self.n_rays]

    def _new_ray(self, x: FloatArray) -> int:
        if self.n_rays == self._X.shape[0]:
            self._X = np.vstack([self._X, np.zeros_like(self._X)])
        self._X[self.n_rays] = x / np.sqrt(x @ x)
        self.n_rays += 1
        return self.n_rays - 1

    def _new_face(self, rays: int, dim: int, pos: int, neg: int, down: list[int]) -> int:
        self.face_rays.append(rays)
        self.face_dim.append(dim)
        self.face_pos.append(pos)
        self.face_neg.append(neg)
        self.face_down.append(down)
        return len(self.face_rays) - 1

    def _init_orthants(self, basis: list[int]) -> None:
        """The partial arrangement of r independent rows: all orthant faces (mixed init).

        In the coordinates ``y = A0 x`` of the basis rows the faces are the sign vectors
        ``s`` (``{0, +}`` on a halfspace, ``{0, +, -}`` on a hyperplane); the rays of ``s``
        are the signed coordinate directions of its non-zero entries. Faces are numbered
        in mixed radix (digit 0, 1, 2 = sign 0, +, -; the last coordinate fastest), so
        the face with digit i cleared is ``index - digit_i * stride_i``.
        """
        r = self.dim_space
        # Column i of inv(A0) is the direction with A0 x = e_i: on every basis row but i.
        C = np.linalg.inv(self.rows[basis]) if r else np.zeros((0, 0))
        C = C / np.linalg.norm(C, axis=0)[None, :] if r else C
        radix = [2 if self.one_sided[j] else 3 for j in basis]
        ray_bit: list[tuple[int, int, int]] = []  # per coordinate: 0, bit of +ray, bit of -ray
        for i in range(r):
            plus = self._new_ray(C[:, i])
            minus = self._new_ray(-C[:, i]) if radix[i] == 3 else -1
            ray_bit.append((0, 1 << plus, 1 << minus if minus >= 0 else 0))
        stride = [1] * r
        for i in range(r - 2, -1, -1):
            stride[i] = stride[i + 1] * radix[i + 1]
        total = stride[0] * radix[0] if r else 1
        rays, dim, pos, neg, down = (
            self.face_rays,
            self.face_dim,
            self.face_pos,
            self.face_neg,
            self.face_down,
        )
        assert not rays, "the orthants initialise an empty arrangement"
        self._new_face(0, 0, 0, 0, [])
        for index in range(1, total):
            # The innermost non-zero digit: clearing it gives a face built before.
            i = r - 1
            while (index // stride[i]) % radix[i] == 0:
                i -= 1
            digit = (index // stride[i]) % radix[i]
            shift = digit * stride[i]
            parent = index - shift
            row_bit = 1 << basis[i]
            self._new_face(
                rays[parent] | ray_bit[i][digit],
                dim[parent] + 1,
                pos[parent] | (row_bit if digit == 1 else 0),
                neg[parent] | (row_bit if digit == 2 else 0),
                [parent] + [q + shift for q in down[parent]],
            )
        self.active = list(range(total))

    def insert(self, j: int) -> None:
        """Insert row j (Edelsbrunner's update; a halfspace drops its negative side).

        Args:
            j: Index of the row in ``rows``.
        """
        h = self.rows[j]
        sided = bool(self.one_sided[j])
        X = self.rays
        values = X @ h
        s = sign_array(X, h, float(self.tol[j]))
        P = _mask(s > 0)
        M = _mask(s < 0)
        bit = 1 << j
        rays, dim, pos, neg, down = (
            self.face_rays,
            self.face_dim,
            self.face_pos,
            self.face_neg,
            self.face_down,
        )
        col = [0] * len(rays)
        red: list[int] = []
        keep: list[int] = []
        for f in self.active:
            rf = rays[f]
            if rf & P:
                if rf & M:
                    col[f] = _RED
                    red.append(f)
                else:
                    col[f] = 1
                    pos[f] |= bit
                keep.append(f)
            elif rf & M:
                col[f] = -1
                neg[f] |= bit
                if not sided:
                    keep.append(f)
            else:
                keep.append(f)
        if not red:
            self.active = keep
            return
        red.sort(key=dim.__getitem__)  # facets before the faces they bound
        inconsistent = False
        new_rays: dict[int, int] = {}
        for f in red:
            if dim[f] == 2:
                a = rays[f]
                i1 = (a & P).bit_length() - 1
                i2 = (a & M).bit_length() - 1
                if a != (1 << i1) | (1 << i2):
                    inconsistent = True  # a 2-face is spanned by exactly two rays
                x = values[i1] * self._X[i2] - values[i2] * self._X[i1]
                new_rays[f] = 1 << self._new_ray(x)
            else:
                nr = 0
                for F in down[f]:
                    if col[F] == _RED:
                        nr |= new_rays[F]
                new_rays[f] = nr
        minus_id: dict[int, int] = {}
        cut_id: dict[int, int] = {}
        added: list[int] = []
        for f in red:
            rf, nr = rays[f], new_rays[f]
            g = self._new_face((rf & ~(P | M)) | nr, dim[f] - 1, pos[f], neg[f], [])
            cut_id[f] = g
            added.append(g)
            if not sided:
                minus_id[f] = self._new_face((rf & ~P) | nr, dim[f], pos[f], neg[f] | bit, [])
                added.append(minus_id[f])
        for f in red:
            g = cut_id[f]
            plus_down: list[int] = []
            minus_down: list[int] = []
            cut_down: list[int] = []
            in_h: dict[int, None] = {}
            for F in down[f]:
                c = col[F]
                if c == _RED:
                    plus_down.append(F)
                    if not sided:
                        minus_down.append(minus_id[F])
                    cut_down.append(cut_id[F])
                    continue
                if c == 1:
                    plus_down.append(F)
                elif c == -1:
                    minus_down.append(F)
                else:
                    inconsistent = True  # a facet of a cut face cannot lie in h
                for z in down[F]:
                    if col[z] == 0:
                        in_h[z] = None
            cut_down.extend(in_h)
            plus_down.append(g)
            down[g] = cut_down
            down[f] = plus_down
            rays[f] = (rays[f] & ~M) | new_rays[f]
            pos[f] |= bit
            if not sided:
                minus_down.append(g)
                down[minus_id[f]] = minus_down
        self.n_inconsistent += inconsistent
        self.active = keep + added

    # ------------------------------------------------------------------ read-out
    def sign_matrix(self, faces: list[int]) -> np.ndarray:
        """Sign vectors of faces over the rows, as integers, shape (n_faces, m_rows)."""
        m_rows = self.rows.shape[0]
        return _bits([self.face_pos[f] for f in faces], m_rows).astype(np.int8) - _bits(
            [self.face_neg[f] for f in faces], m_rows
        ).astype(np.int8)

    def interior_points(self, faces: list[int]) -> FloatArray:
        """Normalized sum of each face's unit rays, shape (n_faces, r) (``{0}``: zero)."""
        incidence = _bits([self.face_rays[f] for f in faces], self.n_rays)
        x = incidence @ self.rays
        norms = np.linalg.norm(x, axis=1)
        norms[norms == 0.0] = 1.0
        return x / norms[:, None]

    def ss_lattice(
        self, R: ReducedRows, B: FloatArray, A: FloatArray, N_c: FloatArray, n_s: int
    ) -> Lattice:
        """The faces with every halfspace row ``+``, as an ss lattice in twist space.

        A face is reported when it is realized with margin, by the oracle's criterion
        (:data:`~amp_gym.tolerances.INTERIOR_MARGIN`, :func:`~amp_gym.modes.interior.max_margin`):
        some twist in it has ``s_i a_i · v >= t ‖a_i‖`` on its non-zero rows with
        ``t > INTERIOR_MARGIN ‖v‖_∞``, and reads exactly its sign vector by
        :func:`~amp_gym.modes.signs.sign_array`. The sum of the face's unit rays is tried
        first (it suffices for all but slivers); a face it does not certify gets one LP,
        the largest-margin point with the face's *reduced* zero rows as equalities, and is
        dropped when that margin is not above ``INTERIOR_MARGIN`` either: such a face is
        thinner than the tolerances (noise around a degenerate configuration, or a sliver
        of a generic one) and is not a mode (see :mod:`amp_gym.tolerances`).

        Args:
            R: The preprocessing these rows came from (for the map to the input rows).
            B: Basis of ``Null(N_c)``, shape (d, d0), that ``R`` was computed in.
            A: The input rows ``[N_s; T_c]``, shape (n_s + m, d).
            N_c: Contacting normal rows, shape (n_c, d).
            n_s: Number of leading input rows that are separating normals.

        Returns:
            Sign vectors over the input rows after the first ``n_s``, ranks, interior
            points (shape (n_modes, d)) and covers.
        """
        d, d0 = B.shape
        halfspaces = _mask(self.one_sided)
        faces = [f for f in self.active if self.face_pos[f] & halfspaces == halfspaces]
        if not faces:
            return _empty(d)
        S = self.sign_matrix(faces)  # (n_faces, m_reduced)
        signs = _original_signs(R, S)  # (n_faces, n_s + m)
        lift = R.basis.T @ B.T  # (r, d): reduced point -> twist
        points = self.interior_points(faces) @ lift  # (n_faces, d)
        ok = _realizes(points, signs, A, N_c) & (_margins(points, signs, A) > INTERIOR_MARGIN)
        for i in np.flatnonzero(~ok):
            v = _max_margin_point(signs[i], A, N_c, self.rows[S[i] == 0] @ lift)
            if v is not None:
                points[i] = v
                ok[i] = True
        if not np.all(ok):
            faces = [f for f, keep in zip(faces, ok, strict=True) if keep]
            signs, points = signs[ok], points[ok]
        index = {f: i for i, f in enumerate(faces)}
        lineality = d0 - self.dim_space
        ranks = [self.face_dim[f] + lineality for f in faces]
        up: list[list[int]] = [[] for _ in faces]
        for i, f in enumerate(faces):
            for F in self.face_down[f]:
                if F in index:
                    up[index[F]].append(i)
        return Lattice(_sign_strings(signs[:, n_s:]), ranks, points, up)


def _original_signs(R: ReducedRows, S: np.ndarray) -> np.ndarray:
    """Sign vectors over the input rows from sign vectors over the reduced rows.

    The vectorized form of :meth:`ReducedRows.original_signs` (zero rows read ``0``,
    rows merged with sign -1 flip), for many faces at once.

    Args:
        R: The preprocessing.
        S: Signs over the reduced rows, -1/0/+1, shape (n_faces, m_reduced).

    Returns:
        Signs over the input rows, -1/0/+1, shape (n_faces, m), int8.
    """
    # Column -1 of the padded matrix is a zero column: zero input rows read 0.
    padded = np.hstack([S.astype(np.int8), np.zeros((S.shape[0], 1), dtype=np.int8)])
    return padded[:, R.row_map] * R.row_sign[None, :].astype(np.int8)


def _sign_strings(S: np.ndarray) -> list[str]:
    """Mode strings of integer sign vectors, shape (n, m) -> n strings of length m."""
    n, width = S.shape
    if width == 0:
        return [""] * n
    chars = _SIGN_BYTES[S + 1].tobytes().decode("ascii")
    return [chars[i * width : (i + 1) * width] for i in range(n)]


def _realizes(points: FloatArray, signs: np.ndarray, A: FloatArray, N_c: FloatArray) -> np.ndarray:
    """Which points have exactly their signs on A and are 0 on N_c (the one sign function).

    ``sign_array(points, a)`` classifies every point against row ``a`` with the same
    relative test ``|a · v| <= tol ‖a‖ ‖v‖`` as ``sign_array(a, v)``. Only the rows where
    some face has sign 0 (and the rows of N_c) are classified: a non-zero sign is implied
    by the margin test the caller also applies, because ``t > INTERIOR_MARGIN`` gives
    ``|a · v| >= t ‖a‖ ‖v‖_∞ >= (t / √d) ‖a‖ ‖v‖ > SIGN_TOL ‖a‖ ‖v‖`` whenever
    ``INTERIOR_MARGIN > √d SIGN_TOL`` (d < 100 with the project's values; all rows are
    classified otherwise).

    Args:
        points: Shape (n_faces, d).
        signs: Expected signs over A, shape (n_faces, m).
        A: Rows, shape (m, d).
        N_c: Rows that must read 0, shape (n_c, d).

    Returns:
        Boolean mask, shape (n_faces,).
    """
    ok = np.ones(points.shape[0], dtype=bool)
    implied = INTERIOR_MARGIN > np.sqrt(points.shape[1]) * SIGN_TOL
    for i in range(A.shape[0]):
        if implied and np.all(signs[:, i] != 0):
            continue
        ok &= sign_array(points, A[i]) == signs[:, i]
    for a in N_c:
        ok &= sign_array(points, a) == 0
    return ok


def _margins(points: FloatArray, signs: np.ndarray, A: FloatArray) -> FloatArray:
    """The oracle's margin of each point: ``min_i s_i a_i · v / (‖a_i‖ ‖v‖_∞)``, non-zero i.

    Args:
        points: Shape (n_faces, d).
        signs: Signs over A, shape (n_faces, m).
        A: Rows, shape (m, d).

    Returns:
        Shape (n_faces,); ``inf`` for a face with no non-zero row (nothing to separate).
    """
    if A.shape[0] == 0:
        return np.full(points.shape[0], np.inf)
    scaled = (points @ A.T) / np.linalg.norm(A, axis=1)[None, :]  # (n_faces, m)
    signed = np.where(signs != 0, signs * scaled, np.inf)
    size = np.max(np.abs(points), axis=1)
    size[size == 0.0] = 1.0
    return np.min(signed, axis=1) / size


def _max_margin_point(
    signs: np.ndarray, A: FloatArray, N_c: FloatArray, zero_rows: FloatArray
) -> FloatArray | None:
    """The largest-margin twist of one face, or None when the face is thinner than that.

    Args:
        signs: The face's signs over A, shape (m,).
        A: Rows, shape (m, d).
        N_c: Rows that vanish, shape (n_c, d).
        zero_rows: The face's zero rows after preprocessing, lifted to twists, shape
            (n_zero, d) (merged near-parallel rows count once).

    Returns:
        A twist, shape (d,), with margin above ``INTERIOR_MARGIN`` that reads exactly
        ``signs`` on A and 0 on N_c; None when there is none.
    """
    nonzero = signs != 0
    t, v = max_margin(np.vstack([N_c, zero_rows]), signs[nonzero, None] * A[nonzero])
    if t <= INTERIOR_MARGIN:
        return None
    if np.any(sign_array(A, v) != signs) or np.any(sign_array(N_c, v) != 0):
        return None
    return v


def _empty(d: int) -> Lattice:
    return Lattice([], [], np.zeros((0, d)))


def _mask(flags: np.ndarray) -> int:
    """Bitset of the True entries of a boolean vector (bit i = entry i)."""
    return int.from_bytes(np.packbits(flags, bitorder="little").tobytes(), "little")


def _bits(sets: list[int], n_bits: int) -> np.ndarray:
    """Boolean matrix of bitsets, shape (len(sets), n_bits)."""
    n_bytes = max(1, (n_bits + 7) // 8)
    buf = b"".join(x.to_bytes(n_bytes, "little") for x in sets)
    flat = np.frombuffer(buf, dtype=np.uint8).reshape(len(sets), n_bytes)
    return np.unpackbits(flat, axis=1, count=n_bits, bitorder="little").astype(bool)


def _independent_rows(rows: FloatArray, one_sided: np.ndarray, r: int) -> list[int]:
    """The r basis rows of the mixed initialisation, halfspaces first (pivoted Gram–Schmidt).

    Each step takes the row with the largest residual against the rows taken so far:
    among the halfspaces while one has a residual above ``RANK_TOL`` (they are the
    paper's ``d_s`` independent one-sided rows), then among all rows until r are taken
    (the rows span ``R^r``, so the largest residual is positive).

    Args:
        rows: Unit rows, shape (m_rows, r).
        one_sided: Shape (m_rows,), which rows are halfspaces.
        r: Dimension.

    Returns:
        Row indices, at most r (fewer only when the rows do not span ``R^r``).
    """
    W = np.array(rows, dtype=np.float64)
    free = np.ones(rows.shape[0], dtype=bool)
    chosen: list[int] = []
    for pool, floor in ((np.asarray(one_sided, dtype=bool), RANK_TOL), (free, 0.0)):
        while len(chosen) < r:
            cand = np.flatnonzero(pool & free)
            if cand.size == 0:
                break
            res = np.sqrt(np.einsum("ij,ij->i", W[cand], W[cand]))
            best = int(np.argmax(res))
            if res[best] <= floor:
                break
            i = int(cand[best])
            q = W[i] / res[best]
            W -= np.outer(W @ q, q)
            free[i] = False
            chosen.append(i)
    return chosen
