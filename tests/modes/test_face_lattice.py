"""The shared Kaibel–Pfetsch closure against face lattices computed independently."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from amp_gym.bitsets import bits, bits_rows, unbits
from amp_gym.modes.face_lattice import face_lattice_closure

# --------------------------------------------------------------------------- helpers


def facets_of_hull(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of conv(P) and the vertex–facet incidence, triangulated pieces merged.

    Returns:
        ``(V, incidence)``: vertices, shape (n_v, dim), and shape (n_v, n_facets) bool.
    """
    hull = ConvexHull(P)
    V = P[hull.vertices]
    _, first = np.unique(np.round(hull.equations, 6), axis=0, return_index=True)
    eq = hull.equations[np.sort(first)]  # one row per geometric facet
    dist = V @ eq[:, :-1].T + eq[:, -1]
    return V, np.abs(dist) <= 1e-6


def brute_faces(V: np.ndarray, incidence: np.ndarray) -> dict[int, int]:
    """Every face by intersecting facet sets: vertex bitset -> dimension.

    The faces are the empty face, the polytope, and all intersections of facets.
    """
    n_v, n_f = incidence.shape
    points_of = bits_rows(incidence.T)
    closed = {(1 << n_v) - 1}
    frontier = set(points_of)
    while frontier:
        closed |= frontier
        frontier = {a & b for a in frontier for b in points_of} - closed
    out = {}
    for face in closed:
        members = V[unbits([face], n_v)[0]]
        out[face] = -1 if members.shape[0] == 0 else np.linalg.matrix_rank(members[1:] - members[0])
    return out


def check_closure(V: np.ndarray, incidence: np.ndarray) -> None:
    points, facets, levels, covers = face_lattice_closure(incidence)
    expected = brute_faces(V, incidence)
    got = dict(zip(points, (int(x) - 1 for x in levels), strict=True))
    assert got == expected  # same faces, level = dimension + 1
    # each face's facet set is exactly the facets containing its points
    facets_of = bits_rows(incidence)
    for pts, fac in zip(points, facets, strict=True):
        want = (1 << incidence.shape[1]) - 1
        for i in range(incidence.shape[0]):
            if pts >> i & 1:
                want &= facets_of[i]
        assert fac == want
    # covers: one level up, inclusion, and every pair of the order one level apart
    index = {p: i for i, p in enumerate(points)}
    pairs = {(g, h) for g, h in covers}
    for g, h in itertools.product(range(len(points)), repeat=2):
        one_up = levels[h] == levels[g] + 1 and points[g] & ~points[h] == 0
        assert ((g, h) in pairs) == one_up
    assert len(index) == len(points)


# --------------------------------------------------------------------------- fixed polytopes


def test_square():
    # square: 4 vertices, facets = its 4 edges
    M = np.array([[1, 0, 0, 1], [1, 1, 0, 0], [0, 1, 1, 0], [0, 0, 1, 1]], dtype=bool)
    points, facets, levels, covers = face_lattice_closure(M)
    assert np.bincount(levels).tolist() == [1, 4, 4, 1]
    P = unbits(points, 4)
    assert P[levels == 3].all() and not P[levels == 0].any()
    assert len(covers) == 4 + 8 + 4
    for g, h in covers:
        assert levels[h] == levels[g] + 1 and points[g] & ~points[h] == 0
    V = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    check_closure(V, M)


def test_cube():
    V = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    V, incidence = facets_of_hull(V)
    assert incidence.shape == (8, 6)
    _, _, levels, covers = face_lattice_closure(incidence)
    assert np.bincount(levels).tolist() == [1, 8, 12, 6, 1]  # ∅, vertices, edges, squares, cube
    assert len(covers) == 8 + 24 + 24 + 6
    check_closure(V, incidence)


def test_polar_walk_on_the_transposed_incidence():
    # facets as points: the octahedron's lattice, top-down, has the cube's f-vector reversed
    V = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    _, incidence = facets_of_hull(V)
    _, _, levels, _ = face_lattice_closure(incidence.T)
    assert np.bincount(levels).tolist() == [1, 6, 12, 8, 1]


def test_non_vertex_point_lies_on_its_faces_only():
    # a triangle with an extra point in the middle of one edge
    M = np.array([[1, 0, 1], [1, 1, 0], [0, 1, 1], [1, 0, 0]], dtype=bool)
    points, _, levels, _ = face_lattice_closure(M)
    edge = next(p for p, lv in zip(points, levels, strict=True) if lv == 2 and p >> 3 & 1)
    assert edge == bits(np.array([1, 1, 0, 1], dtype=bool))
    assert sum(1 for p in points if p >> 3 & 1) == 2  # that edge and the triangle


def test_bitset_round_trip():
    rng = np.random.default_rng(0)
    M = rng.random((7, 19)) < 0.5
    assert np.array_equal(unbits(bits_rows(M), 19), M)
    assert [bits(row) for row in M] == bits_rows(M)
    assert unbits([], 5).shape == (0, 5)


# --------------------------------------------------------------------------- random polytopes


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.integers(2, 4).flatmap(
        lambda dim: st.lists(
            st.lists(st.integers(-2, 2), min_size=dim, max_size=dim),
            min_size=dim + 1,
            max_size=12,
            unique_by=tuple,
        )
    )
)
def test_random_polytopes_f_vectors_match_facet_intersections(rows):
    # grid points: many non-simplicial facets and points on edges (non-vertices)
    P = np.array(rows, dtype=float)
    if np.linalg.matrix_rank(P[1:] - P[0]) < P.shape[1]:
        return
    V, incidence = facets_of_hull(P)
    check_closure(V, incidence)


@settings(max_examples=20, deadline=None, derandomize=True)
@given(st.integers(3, 4), st.integers(0, 10_000))
def test_random_simplicial_polytopes(dim, seed):
    P = np.random.default_rng(seed).standard_normal((dim + 6, dim))
    V, incidence = facets_of_hull(P)
    assert np.all(incidence.sum(axis=0) == dim)  # simplicial
    check_closure(V, incidence)
