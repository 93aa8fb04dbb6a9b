"""Sliding–sticking modes by the zonotope / Minkowski-sum method (AMP Alg. 2), the baseline.

For one cs-mode the hyperplanes ``H = [N_s; T_c]`` are projected onto ``Null(N_c)`` and
preprocessed (Alg. 6) with *every* row two-sided, as the zonotope method treats them: it
builds the full arrangement ``A(H)`` and filters afterwards (Eq. 22): the iterative
Minkowski sum gives the zonotope's vertices, the Kaibel–Pfetsch closure its face lattice,
whose opposite is the arrangement's (Ziegler Cor. 7.17/7.18); the faces positive on every
row of ``N_s`` are the ss-modes.
How it follows the paper, its departures and its numerics:
docs/algorithms.md#ss-modes-zonotope-baseline-alg-2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from amp_gym.bitsets import bits_rows, unbits
from amp_gym.errors import DegenerateGeometryError
from amp_gym.modes.face_lattice import face_lattice_closure
from amp_gym.modes.interior import certify_faces
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.preprocess import (
    face_dims,
    preprocess_rows,
    project_rows,
    restrict_rows,
    row_space,
    split_rows,
)
from amp_gym.modes.signs import sign_array, sign_codes, sign_strings
from amp_gym.types import FloatArray, ModeString

__all__ = ["Zonotope", "build_zonotope", "zonotope_face_lattice", "enumerate_ss_zonotope"]

# Qhull options of each hull of candidates, by whether the span has more than 4 dimensions:
# scipy's defaults ("Qx" above 4-D, "Qt" always added) plus "Q12", which accepts a wide
# merge instead of failing. Generators within the snapping tolerance of a degenerate set
# (e.g. 1e-9 noise on coplanar contacts) give candidate points that are coplanar up to
# noise, where Qhull otherwise stops with a dupridge error; the merged facets are then
# snapped facets, and the incidences are re-derived from sign vectors in any case.
_QHULL_OPTIONS = {False: "Q12", True: "Qx Q12"}


@dataclass(frozen=True, eq=False)
class Zonotope:
    """The zonotope ``Z(G) = Σ_i [-g_i, g_i]`` of generators G, with its combinatorics.

    Attributes:
        generators: The rows ``g_i``, shape (m, r), spanning the r-dimensional space.
        vertices: Shape (n_vertices, r); vertex ``Σ_i s_i g_i``.
        vertex_signs: Shape (n_vertices, m), int8 in {-1, +1}: the ``s_i`` of each vertex,
            which is also the sign vector of the arrangement cell it stands for.
        facet_normals: Outer unit normals, shape (n_facets, r), one per facet (the rays of
            the arrangement ``A(G)``).
        facet_signs: Shape (n_facets, m), int8 in {-1, 0, +1}: sign vector of each facet
            (of its normal, by :func:`~amp_gym.modes.signs.sign_array`).
        incidence: Shape (n_facets, n_vertices), bool: vertex w lies on facet f, i.e. its
            signs agree with the facet's wherever the facet's are non-zero.
    """

    generators: FloatArray
    vertices: FloatArray
    vertex_signs: np.ndarray
    facet_normals: FloatArray
    facet_signs: np.ndarray
    incidence: np.ndarray

    @property
    def dim(self) -> int:
        """Dimension r of the zonotope (the rank of its generators)."""
        return int(self.generators.shape[1])


def build_zonotope(G: FloatArray) -> Zonotope:
    """GET-ZONOTOPE-VERTICES of Alg. 2: the zonotope of G by iterative Minkowski sums.

    Args:
        G: Generators, shape (m, r), of rank r (e.g. the rows of Alg. 6's output: unit,
            pairwise non-parallel, in coordinates of their row space).

    Returns:
        The :class:`Zonotope`, with its vertex–facet incidences.

    Raises:
        DegenerateGeometryError: G does not have rank r, or Qhull fails on a hull.
    """
    G = np.asarray(G, dtype=np.float64)
    m, r = G.shape
    rank = row_space(G).shape[1]
    if rank != r:
        raise DegenerateGeometryError(
            f"zonotope generators: shape {G.shape} but rank {rank}; "
            "expected rows spanning their coordinate space (project them first)"
        )
    V = np.zeros((1, r))
    S = np.zeros((1, 0), dtype=np.int8)
    hull: ConvexHull | None = None
    Q = np.zeros((r, 0))
    for i in range(m):
        h = G[i]
        # Candidates v + h (sign +) and v - h (sign -) for every vertex v.
        cand = np.vstack([V + h, V - h])  # shape (2 n_vertices, r)
        cand_signs = np.vstack(
            [
                np.hstack([S, np.ones((S.shape[0], 1), dtype=np.int8)]),
                np.hstack([S, -np.ones((S.shape[0], 1), dtype=np.int8)]),
            ]
        )
        Q = row_space(G[: i + 1])  # orthonormal basis of the span so far, shape (r, r_i)
        Y = cand @ Q  # candidates in span coordinates, shape (2 n_vertices, r_i)
        if Q.shape[1] == 1:
            keep = np.array(sorted({int(np.argmin(Y[:, 0])), int(np.argmax(Y[:, 0]))}))
            hull = None
        else:
            try:
                hull = ConvexHull(Y, qhull_options=_QHULL_OPTIONS[Y.shape[1] > 4])
            except QhullError as exc:
                raise DegenerateGeometryError(
                    f"zonotope: Qhull failed on {Y.shape[0]} candidate vertices in "
                    f"dimension {Y.shape[1]} after {i + 1} of {m} generators: "
                    f"{str(exc).splitlines()[0]}"
                ) from None
            keep = np.sort(hull.vertices)
        V, S = cand[keep], cand_signs[keep]
    if r == 0:  # no generators: Z is the point 0, with no facets
        return Zonotope(
            G, V, S, np.zeros((0, 0)), np.zeros((0, 0), dtype=np.int8), np.zeros((0, 1), dtype=bool)
        )
    normals = _facet_normals(hull, Q)
    facet_signs = np.array([sign_array(G, u) for u in normals], dtype=np.int8).reshape(-1, m)
    # The simplices of one zonotope facet share its sign vector: keep one each.
    facet_signs, first = np.unique(facet_signs, axis=0, return_index=True)
    normals = normals[first]
    # Vertex w is on facet f iff s_w agrees with σ_f wherever σ_f != 0, i.e. σ_f · s_w = ‖σ_f‖_1.
    sigma = facet_signs.astype(np.int32)
    incidence = sigma @ S.T.astype(np.int32) == np.abs(sigma).sum(axis=1)[:, None]
    return Zonotope(G, V, S, normals, facet_signs, incidence)


def zonotope_face_lattice(
    Z: Zonotope, ground: str = "auto"
) -> tuple[list[ModeString], np.ndarray, FloatArray, list[tuple[int, int]]]:
    """FACE-LATTICE of Alg. 2: every non-empty face of Z by the Kaibel–Pfetsch closure.

    A face is a pair (vertex set, facet set), each the set of all elements incident to
    every element of the other. :func:`~amp_gym.modes.face_lattice.face_lattice_closure` enumerates such closed sets
    from either side of the vertex–facet incidence: bottom-up over the vertices (from the
    empty face to Z) or over the facets -- the vertices of the polar zonotope, i.e. the
    rays of the arrangement -- from Z down to the vertices. The lattice is the same; the
    work is (number of faces) × (size of the ground set), so by default the smaller side
    is the ground set (facets, for every zonotope of more than a few generators).

    Args:
        Z: The zonotope.
        ground: ``"vertices"``, ``"facets"`` or ``"auto"`` (the smaller of the two).

    Returns:
        ``(signs, dims, interior, covers)``: per face its sign vector over the generators
        (Eq. 20: ``+`` where all its vertices are ``+``, ``-`` where all are ``-``, else
        ``0``), its dimension, and a point in the relative interior of its normal cone,
        shape (n_faces, r) (normalized sum of the facet normals at the face, 0 for Z);
        and the zonotope's covering pairs ``(lower, upper)`` (``dim upper = dim lower + 1``).
        Faces are ordered by the enumeration.

    Raises:
        ValueError: Unknown ``ground``.
    """
    n_facets, n_vertices = Z.incidence.shape
    if ground == "auto":
        ground = "facets" if 0 < n_facets < n_vertices else "vertices"
    if ground == "vertices":
        # Bottom-up from the empty face (no vertex, every facet), which is not kept;
        # without generators, Z (one vertex, no facet) is the closure of nothing.
        vertex_sets, facet_sets, levels, pairs = face_lattice_closure(Z.incidence.T)
        dims = levels - (1 if Z.dim else 0)
        covers = pairs
    elif ground == "facets":
        # Top-down from Z (no facet, every vertex) to the empty face (every facet, no
        # vertex), which is not kept: the polar's faces, as facet sets.
        facet_sets, vertex_sets, levels, pairs = face_lattice_closure(Z.incidence)
        dims = Z.dim - levels
        covers = [(upper, lower) for lower, upper in pairs]
    else:
        raise ValueError(f"ground: expected 'vertices', 'facets' or 'auto', got {ground!r}")
    keep = [i for i, vertices in enumerate(vertex_sets) if vertices]  # drop the empty face
    renumber = {old: new for new, old in enumerate(keep)}
    covers = [(renumber[a], renumber[b]) for a, b in covers if a in renumber and b in renumber]
    # Eq. 20 on bitsets: generator i is '+' on a face when no vertex of it is '-', ...
    plus = bits_rows((Z.vertex_signs > 0).T)
    minus = bits_rows((Z.vertex_signs < 0).T)
    signs = [
        "".join(
            "+" if not vs & mi else "-" if not vs & pl else "0"
            for pl, mi in zip(plus, minus, strict=True)
        )
        for vs in (vertex_sets[i] for i in keep)
    ]
    at_facet = unbits([facet_sets[i] for i in keep], n_facets)  # shape (n_faces, n_facets)
    interior = at_facet.astype(np.float64) @ Z.facet_normals  # shape (n_faces, r)
    norms = np.linalg.norm(interior, axis=1)
    interior[norms > 0] /= norms[norms > 0, None]
    return signs, dims[keep], interior, covers


def enumerate_ss_zonotope(N: FloatArray, T: FloatArray, cs_mode: ModeString, k: int) -> Lattice:
    """ss-modes of one cs-mode by the zonotope / Minkowski-sum method (AMP Alg. 2).

    The ss-modes are the sign vectors over ``T_c`` of the velocities v with ``N_c v = 0``
    and ``N_s v > 0``: the faces of the full arrangement ``A([N_s; T_c])`` in ``Null(N_c)``
    that are ``+`` on every row of ``N_s`` (Eq. 22).

    Args:
        N: Normal rows, shape (n_contacts, d); ``N v >= 0`` is non-penetration.
        T: Tangent rows, shape (n_contacts * k, d), contact-major (row ``i * k + j``).
        cs_mode: One character per contact, ``'0'`` contacting, ``'+'`` separating.
        k: Tangent rows per contact.

    Returns:
        The ss lattice: sign vectors over the original tangent rows of the contacting
        contacts (scene order, k per contact), ranks = face dimension in velocity space
        (``d0 - dim`` of the zonotope face, module docstring), interior points, shape
        (n_modes, d), in the coordinates N acts on, and the covers (the zonotope's,
        reversed).

    Raises:
        DegenerateGeometryError: Qhull fails (the input is too close to degenerate for
            the tolerances).
    """
    N = np.asarray(N, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    d = N.shape[1]
    N_c, N_s, T_c = split_rows(N, T, cs_mode, k)
    n_s = N_s.shape[0]
    proj = project_rows(N_c, N_s, T_c)  # H = [N_s; T_c] in Null(N_c) coordinates
    d0 = proj.B.shape[1]
    # All rows two-sided; a row in the span of N_c (relative to its own norm) is a zero row.
    reduced = preprocess_rows(proj.H, row_scale=proj.norm_A)
    Z = build_zonotope(reduced.rows)
    signs, dims, interior, covers = zonotope_face_lattice(Z)

    velocities = reduced.lift(interior) @ proj.B.T  # interior points, shape (n_faces, d)
    # Eq. 22: the faces with '+' on every row of N_s are the candidates.
    full = reduced.original_sign_matrix(sign_codes(signs, reduced.rows.shape[0]))  # over H
    cand = np.flatnonzero(np.all(full[:, :n_s] == 1, axis=1))
    space = proj.B if N_c.shape[0] else None  # B = I without contacting contacts
    exists, points = certify_faces(proj.A, full[cand], velocities[cand], A_zero=N_c, space=space)
    kept = cand[exists]
    keep = {int(f): i for i, f in enumerate(kept)}
    ss_signs = sign_strings(full[kept, n_s:])
    # Ranks by the one rule (the zero rows' rank on Null(N_c), as the brute force); they
    # are the zonotope's d0 - dim except near a degenerate configuration.
    ranks = face_dims(restrict_rows(proj.A, proj.B), full[kept] == 0)
    points = points[exists].reshape(kept.size, d)
    combinatorial = ranks == d0 - dims[kept]
    up: list[list[int]] | None = None  # None: the order's covers (faces dropped, or ranks)
    if np.all(exists) and np.all(combinatorial):
        # The kept faces form an upper set of the arrangement order, so its covers are
        # exact: zonotope face `lower` ⊂ `upper` is arrangement face `upper` below `lower`.
        up = [[] for _ in ss_signs]
        for lower, upper in covers:
            if upper in keep:
                up[keep[upper]].append(keep[lower])
    return Lattice(ss_signs, ranks, points, up)


def _facet_normals(hull: ConvexHull | None, Q: FloatArray) -> FloatArray:
    """Outer unit facet normals, shape (n, r), of the zonotope the last hull computed."""
    if hull is None:  # a segment (r = 1): its two endpoints are its facets
        return np.array([[1.0], [-1.0]]) @ Q.T
    # scipy's ConvexHull.equations are [normal, offset] with normal · y + offset <= 0
    # inside, normal a unit vector in the span coordinates y = x @ Q: rotate it back.
    # Qhull gives each simplex of a triangulated (Qt) facet the facet's equation, so
    # exact duplicates are dropped here (the facet signs merge any that are left).
    return np.unique(hull.equations[:, :-1], axis=0) @ Q.T
