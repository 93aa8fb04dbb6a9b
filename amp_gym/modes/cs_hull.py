"""Contacting–separating modes by polar convex hull and face lattice (AMP Alg. 1).

The cs-modes are the faces of the cone ``C = {v : N v >= 0}``. Alg. 1 finds a point ``r``
in its relative interior by LP, splits the rows into the always-contacting ``N_c``
(zero at ``r``: the cone's implicit equalities) and the rest, works in ``Null(N_c)``,
removes the lineality space and merges parallel rows (Alg. 6), and takes the polar: with
``K = {y : U y >= 0}`` pointed and full-dimensional and ``z = U r > 0``, the points
``p_i = U_i / z_i`` lie on the hyperplane ``{y : r · y = 1}`` and span the polytope
``P* = conv(p_i)`` (a cross-section of the dual cone ``K* = cone(U_i)``). A face of
``P*`` with point set ``G`` is the cs-mode whose contacting rows are ``G`` (plus
``N_c``); the empty face is the whole cone, ``P*`` itself the lineality space.
The face lattice of ``P*`` comes from its point–facet incidences by the closure
algorithm of Kaibel and Pfetsch (2002), rank by rank.

Departures from the paper's text, fixed by DESIGN.md's "Reading the paper right":

- The paper writes ``z = -N̂ r`` (its constraints read ``N v <= 0``); with DESIGN.md's
  ``N v >= 0`` the offsets are ``z = U r > 0``.
- The incidences are not Qhull's: each Qhull facet of ``P*`` is turned into its extreme
  ray ``ρ`` of ``K`` (``ρ · p = 0`` on the facet, ``>= 0`` on ``P*``), and which rows lie
  on the facet is decided by :func:`~amp_gym.modes.signs.sign_array` of the *input* rows
  at ``ρ``. So the triangulated pieces of a non-simplicial facet merge (same zero set),
  non-vertex points (redundant contacts) are placed on exactly the faces they lie on,
  duplicate contacts share one reduced row and hence one sign, and '0' is decided by
  the same function and tolerance as everywhere else (:data:`SIGN_TOL`).
- An element's interior point is the sum of the unit extreme rays of its face, lifted
  back to the coordinates of ``N`` and scaled to ``‖v‖_∞ = 1``; the lineality space
  (all rows contacting) gets the twist 0, as the oracle gives it. Each is checked with
  the sign function. On input inside the band between the snapping tolerances and the
  margins (relative noise between ``SIGN_TOL`` and ``INTERIOR_MARGIN`` on a degenerate
  scene, where the project pins no answer) a sum of rays can miss its sign vector: it
  is then repaired (projected onto the contacting rows' null space, else the face's
  largest-margin LP), and if no twist realizes the face, the function warns
  (``RuntimeWarning``) and returns the brute-force oracle's lattice: the result is
  always self-consistent.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from amp_gym.errors import DegenerateGeometryError
from amp_gym.modes.brute import enumerate_cs_brute
from amp_gym.modes.interior import max_margin, relative_interior_point
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.preprocess import null_space, preprocess_rows, row_space
from amp_gym.modes.signs import sign_array, sign_vector
from amp_gym.types import FloatArray

__all__ = ["enumerate_cs_hull", "polar_points", "face_lattice_closure"]

_ZERO, _PLUS = ord("0"), ord("+")


def enumerate_cs_hull(N: FloatArray) -> Lattice:
    """cs-modes as the face lattice of the cone ``{v : N v >= 0}`` (AMP Alg. 1).

    Args:
        N: Normal rows, shape (n_contacts, d); ``N v >= 0`` is non-penetration. Any
            coordinates (``enumerate_modes`` passes length-scaled rows).

    Returns:
        The cs lattice: one element per face, its sign string over the rows of N
        (``'0'`` contacting, ``'+'`` separating), its dimension in velocity space (rank),
        an interior twist, shape (n_modes, d), in the coordinates N acts on, and the
        covering relations.

    Raises:
        DegenerateGeometryError: N is not a 2-D array, or the polar hull is numerically
            degenerate beyond what Alg. 6 snaps (Qhull refuses it).

    Warns:
        RuntimeWarning: N is within the tolerance band of a degenerate configuration and
            some face of the hull has no realizing twist; the brute-force lattice is
            returned instead.
    """
    N = np.asarray(N, dtype=np.float64)
    if N.ndim != 2:
        raise DegenerateGeometryError(f"N: expected a 2-D array of rows, got shape {N.shape}")
    n, d = N.shape

    # 1. Relative-interior point; rows never positive are the implicit equalities N_c.
    r, positive = relative_interior_point(N)
    if not np.any(positive):
        return _all_contacting(N)
    sep = np.flatnonzero(positive)
    con = np.flatnonzero(~positive)

    # 2. Work in Null(N_c): x-coordinates with v = B x.
    B = null_space(N[con]) if con.size else np.eye(d)  # (d, d1)
    d1 = B.shape[1]

    # 3. Alg. 6 on the separable rows (all halfspaces): drops the lineality space
    #    (column-space projection) and merges parallel (duplicate) rows.
    reduced = preprocess_rows(N[sep] @ B, np.ones(sep.size, dtype=bool))
    U = reduced.rows  # (m, d2), unit rows; y-coordinates with v = lift @ y
    m, d2 = U.shape
    if d2 == 0 or m == 0 or np.any(reduced.row_map < 0):
        raise DegenerateGeometryError(
            "N: rows positive at the interior point vanish on Null(N_c); the cone is "
            "numerically degenerate"
        )
    lift = B @ reduced.basis  # (d, d2), orthonormal columns
    # One input row represents each reduced row: signs are decided on input rows.
    rep = sep[np.unique(reduced.row_map, return_index=True)[1]]  # (m,)

    # 4. Polar: the interior point in y-coordinates, offsets z = U r > 0.
    r_y = lift.T @ r
    if np.any(sign_array(U, r_y) <= 0):  # projection onto Null(N_c) lost strictness
        r_y, strict = relative_interior_point(U)
        if not np.all(strict):
            raise DegenerateGeometryError(
                "N: no interior point of the reduced cone; the cone is numerically degenerate"
            )

    # 5. Convex hull of the polar points -> extreme rays of K (one per facet of P*).
    rays_y = _extreme_rays(polar_points(U, r_y), r_y)  # (n_fac, d2)
    rays = rays_y @ lift.T  # (n_fac, d), unit rows
    incidence, rays = _facet_incidence(N[rep], rays)  # (m, n_fac) bool

    # 6. Face lattice of P* by Kaibel–Pfetsch closure.
    face_pts, face_fac, levels, covers = face_lattice_closure(incidence)

    # 7. Map polar faces to cone faces: contacting rows, rank, interior point, covers.
    k_faces = face_pts.shape[0]
    contacting = np.zeros((k_faces, n), dtype=bool)
    contacting[:, con] = True
    contacting[:, sep] = face_pts[:, reduced.row_map]
    ranks = d1 - levels  # polar face of dim (level - 1) <-> cone face of dim d1 - level
    points = face_fac.astype(np.float64) @ rays  # (k_faces, d): sum of the face's rays
    scale = np.max(np.abs(points), axis=1)
    points[scale > 0] /= scale[scale > 0, None]
    # Every interior point must realize its sign vector (the one sign function, called per
    # row over all faces: its test is symmetric in row and point). It does unless N lies
    # in the band between the snapping tolerances and the margins (relative noise between
    # SIGN_TOL and INTERIOR_MARGIN on a degenerate scene); there, repair it or fall back.
    realized = np.array([sign_array(points, row) for row in N]).reshape(n, k_faces).T
    for i in np.flatnonzero(np.any(realized != np.where(contacting, 0, 1), axis=1)):
        v = _repaired_point(N, contacting[i], points[i])
        if v is None:
            mode = _mode_strings(contacting[i : i + 1])[0]
            warnings.warn(
                f"enumerate_cs_hull: N is within the snapping tolerances of a degenerate "
                f"configuration and no twist realizes the hull's face {mode!r} "
                f"(interior point reads {sign_vector(N, points[i])!r}); falling back to "
                f"the brute-force oracle",
                RuntimeWarning,
                stacklevel=2,
            )
            return enumerate_cs_brute(N)
        points[i] = v
    signs = _mode_strings(contacting)
    # Polar cover G ⊂ H (H one level up) is the cone cover H < G: up[H] ∋ G.
    up: list[list[int]] = [[] for _ in range(k_faces)]
    for low, high in covers:
        up[high].append(low)
    return Lattice(signs, ranks, points, up)


def polar_points(U: FloatArray, r: FloatArray) -> FloatArray:
    """The polar points ``p_i = U_i / (U_i · r)`` of the cone ``{y : U y >= 0}``.

    They lie on the hyperplane ``{y : r · y = 1}``; their convex hull is the cross-section
    of the dual cone ``cone(U_i)`` there, whose faces are the cone's faces, reversed.

    Args:
        U: Rows, shape (m, d2), each strictly positive at r.
        r: Interior point of the cone, shape (d2,).

    Returns:
        Shape (m, d2).
    """
    z = U @ r
    return U / z[:, None]


def face_lattice_closure(
    incidence: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[tuple[int, int]]]:
    """All faces of a polytope from its point–facet incidences (Kaibel–Pfetsch closure).

    A face is a closed set ``cl(S) = ∩ {facets ⊇ S}`` of points (the whole point set when
    no facet contains S). Faces are generated level by level from ``cl(∅)``: the covers
    of a face H are the inclusion-minimal sets ``cl(H ∪ {v})``, v ∉ H, and
    ``cl(H ∪ {v})`` is minimal exactly when every one of its points outside H generates
    it (the counting test of Kaibel and Pfetsch, 2002). Points need not be vertices:
    a non-vertex point lies on exactly the faces that contain it. Point and facet sets
    are Python int bitsets.

    Args:
        incidence: Shape (n_points, n_facets), bool: point i lies on facet f.

    Returns:
        ``(points, facets, levels, covers)``: per face, its point set, shape
        (n_faces, n_points) bool, the facets containing it, shape (n_faces, n_facets)
        bool, and its level, shape (n_faces,) (0 for ``cl(∅)``, the empty face; a face of
        dimension k has level k + 1); ``covers`` are the pairs ``(g, h)`` of face indices
        with h covering g (level + 1).
    """
    M = np.asarray(incidence, dtype=bool)
    n_pts, n_fac = M.shape
    facets_of = _pack(M)  # per point: the facets containing it
    points_of = _pack(M.T)  # per facet: the points on it
    all_pts = (1 << n_pts) - 1

    def closure(facets: int) -> int:
        pts = all_pts
        while facets:
            low = facets & -facets
            pts &= points_of[low.bit_length() - 1]
            facets ^= low
        return pts

    all_fac = (1 << n_fac) - 1
    face_pts, face_fac, levels = [closure(all_fac)], [all_fac], [0]
    index = {face_pts[0]: 0}
    covers: list[tuple[int, int]] = []
    current = [0]
    while current:
        following = []
        for h in current:
            H, phi_H = face_pts[h], face_fac[h]
            candidates: dict[int, list[int]] = {}  # cl(H ∪ {v}) -> [n generators, facets]
            outside = all_pts & ~H
            while outside:
                low = outside & -outside
                outside ^= low
                phi = phi_H & facets_of[low.bit_length() - 1]
                c = closure(phi)
                entry = candidates.get(c)
                if entry is None:
                    candidates[c] = [1, phi]
                else:
                    entry[0] += 1
            size_H = H.bit_count()
            for c, (count, phi) in candidates.items():
                if count != c.bit_count() - size_H:
                    continue  # not minimal: some point of c \ H generates a smaller face
                g = index.get(c)
                if g is None:
                    g = index[c] = len(face_pts)
                    face_pts.append(c)
                    face_fac.append(phi)
                    levels.append(levels[h] + 1)
                    following.append(g)
                covers.append((h, g))
        current = following
    return (
        _unpack(face_pts, n_pts),
        _unpack(face_fac, n_fac),
        np.array(levels, dtype=np.int64),
        covers,
    )


# --------------------------------------------------------------------------- helpers


def _pack(rows: np.ndarray) -> list[int]:
    """Bool rows, shape (k, w), as int bitsets (bit j = column j)."""
    packed = np.packbits(rows, axis=1, bitorder="little")
    return [int.from_bytes(row.tobytes(), "little") for row in packed]


def _unpack(masks: list[int], width: int) -> np.ndarray:
    """Int bitsets as bool rows, shape (len(masks), width)."""
    n_bytes = max(1, (width + 7) // 8)
    buf = b"".join(m.to_bytes(n_bytes, "little") for m in masks)
    bits = np.unpackbits(
        np.frombuffer(buf, dtype=np.uint8).reshape(len(masks), n_bytes), axis=1, bitorder="little"
    )
    return bits[:, :width].astype(bool)


def _mode_strings(contacting: np.ndarray) -> list[str]:
    """cs-mode strings of contacting masks, shape (n_modes, n_contacts): '0' contacting."""
    n = contacting.shape[1]
    raw = np.where(contacting, _ZERO, _PLUS).astype(np.uint8).tobytes().decode("ascii")
    return [raw[i * n : (i + 1) * n] for i in range(contacting.shape[0])]


def _all_contacting(N: FloatArray) -> Lattice:
    """The cone is a linear subspace: one mode, every contact contacting."""
    n, d = N.shape
    rank = row_space(N).shape[1] if n else 0
    return Lattice(["0" * n], [d - rank], np.zeros((1, d)))


def _extreme_rays(p: FloatArray, r: FloatArray) -> FloatArray:
    """Extreme rays of ``{y : U y >= 0}``, one per facet of the polar polytope ``conv(p)``.

    The points lie on ``{y : r · y = 1}``; in an orthonormal basis W of ``r^⊥`` they are
    ``q = p W`` (shape (m, e), e = d2 - 1) and span it affinely. A facet
    ``a · q + b = 0`` (inside ``<= 0``) is the linear form ``y ↦ -(W a + b r) · y``,
    zero on the facet's points and positive on the others: its extreme ray.

    Args:
        p: Polar points, shape (m, d2).
        r: Interior point, shape (d2,).

    Returns:
        Unit rays, shape (n_facets, d2) (triangulated pieces of one facet repeat).

    Raises:
        DegenerateGeometryError: Qhull refuses the points.
    """
    d2 = r.shape[0]
    if d2 == 1:  # P* is one point; its only facet is the empty face, its ray is r itself
        return np.sign(r).reshape(1, 1)
    W = _orthogonal_complement(r)  # (d2, e)
    q = p @ W
    e = W.shape[1]
    if e == 1:  # a segment: facets are its two ends (scipy's Qhull needs >= 2-D)
        t = q[:, 0]
        equations = np.array([[-1.0, t.min()], [1.0, -t.max()]])
    else:
        try:
            # Qhull convention: equations are [normal, offset], normal · q + offset <= 0
            # inside; scipy triangulates ("Qt"), so a non-simplicial facet comes in pieces.
            equations = ConvexHull(q).equations
        except QhullError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "QhullError"
            raise DegenerateGeometryError(
                f"N: the polar points of the cone are degenerate for Qhull ({first})"
            ) from None
    rays = -(equations[:, :e] @ W.T + equations[:, e:] * r[None, :])
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


def _repaired_point(N: FloatArray, contacting: np.ndarray, v: FloatArray) -> FloatArray | None:
    """A twist realizing a face's sign vector when the sum of its rays does not.

    First v projected onto the null space of the contacting rows, then the face's
    largest-margin LP; None when neither realizes it.

    Args:
        N: Rows, shape (n, d).
        contacting: Shape (n,), the face's contacting rows.
        v: The sum of the face's rays, shape (d,).

    Returns:
        A twist, shape (d,), with ``‖v‖_∞ = 1`` (or 0 when every row contacts), or None.
    """
    target = np.where(contacting, 0, 1)
    Z, P = N[contacting], N[~contacting]
    candidates = []
    if Z.shape[0]:
        W = null_space(Z)
        candidates.append(W @ (W.T @ v))
    candidates.append(max_margin(Z, P)[1])
    for w in candidates:
        scale = np.max(np.abs(w))
        w = w / scale if scale > 0 else w
        if np.array_equal(sign_array(N, w), target):
            return w
    return None


def _orthogonal_complement(r: FloatArray) -> FloatArray:
    """Orthonormal basis of ``r^⊥``, shape (d2, d2 - 1), by one Householder reflection."""
    u = r / np.linalg.norm(r)
    u[0] += 1.0 if u[0] >= 0 else -1.0  # reflect r onto ∓e_0; no cancellation
    H = np.eye(r.shape[0]) - np.outer(u, u) * (2.0 / (u @ u))
    return H[:, 1:]


def _facet_incidence(A: FloatArray, rays: FloatArray) -> tuple[np.ndarray, FloatArray]:
    """Which rows vanish on which extreme ray, decided by the one sign function.

    Duplicate zero sets (pieces of one triangulated facet) merge; a zero set contained in
    another one is not a facet (noise below the snapping level) and is dropped.

    Args:
        A: One input row per reduced row, shape (m, d).
        rays: Candidate extreme rays in the coordinates of A, shape (n_cand, d).

    Returns:
        ``(incidence, rays)``: shape (m, n_facets) bool, and one ray per facet,
        shape (n_facets, d), in first-seen order.
    """
    m, n_cand = A.shape[0], rays.shape[0]
    # |A_i · ρ| <= SIGN_TOL ‖A_i‖ ‖ρ‖ is symmetric in (A_i, ρ): loop over the shorter side.
    if m <= n_cand:
        signs = np.array([sign_array(rays, a) for a in A]).reshape(m, n_cand)
    else:
        signs = np.array([sign_array(A, ray) for ray in rays]).reshape(n_cand, m).T
    assert np.all(signs >= 0), "cs_hull: an extreme ray violates N v >= 0"
    zero = signs == 0  # (m, n_cand)
    first: dict[int, int] = {}  # zero set (bitset over rows) -> first candidate with it
    for f, key in enumerate(_pack(zero.T)):
        first.setdefault(key, f)
    keep = [f for key, f in first.items() if not any(o != key and key & o == key for o in first)]
    return zero[:, keep], rays[keep]
