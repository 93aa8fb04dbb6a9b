"""The zonotope / Minkowski-sum ss enumerator (Alg. 2) against the oracle and its own geometry."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from amp_gym.contact import scene_rows
from amp_gym.modes import (
    covers_from_signs,
    enumerate_cs_brute,
    enumerate_modes,
    enumerate_ss_brute,
    enumerate_ss_modes,
    sign_vector,
)
from amp_gym.modes.preprocess import null_space
from amp_gym.modes.ss_zonotope import (
    build_zonotope,
    enumerate_ss_zonotope,
    zonotope_face_lattice,
)
from amp_gym.scene import scene_from_dict
from tests.modes.conftest import (
    SCENE_SETTINGS,
    check_ss_points,
    combinatorial_ranks,
    partition_rows,
    random_scene_dicts,
    ranks_of,
)

# --------------------------------------------------------------------------- helpers


def check_lattice(N, T, cs, k, lattice):
    """Interior points realize their modes (with margin), covers, grading, Euler char."""
    N_c, N_s, T_c = partition_rows(N, T, cs, k)
    d0 = null_space(N_c).shape[1]
    check_ss_points(N, T, cs, k, lattice)
    if not len(lattice):
        return
    # The covers the zonotope reports are exactly those of the sign-vector order.
    derived = covers_from_signs(lattice.signs, lattice.ranks)
    assert [sorted(u) for u in derived] == [list(u) for u in lattice.up]
    # Graded (every cell has dimension d0, every other face is covered) and a partition
    # of the open cone N_s v > 0 of Null(N_c) (d0 dims): χ_c = (-1)^d0 -- when the modes
    # are the exact arrangement's faces. Near a degenerate configuration (the tolerance
    # band) the existence rule drops faces thinner than INTERIOR_MARGIN and decides
    # dimensions numerically, as the brute force does: that mode set equals brute force's
    # but is not a whole partition, so neither need hold.
    if sorted(lattice.ranks.tolist()) != combinatorial_ranks(N, T, cs, k):
        return
    for i in range(len(lattice)):
        if lattice.rank(i) == d0:
            assert not lattice.up[i]
        else:
            assert lattice.up[i]
    assert lattice.euler_characteristic() == (-1) ** d0


#: A 5-contact random scene whose points carry ~1e-6 m of noise (3-decimal grid plus
#: noise): in the tolerance band. At cs-mode 00000 (d0 = 1) the zonotope equals brute
#: force, but faces thinner than INTERIOR_MARGIN are not modes, so Σ(-1)^rank is 1, not
#: -1 (the slow sweep's `assert 2 == (-1 ** 4)` was such a scene: pytest prints
#: ``(-1) ** d0`` as ``(-1 ** 4)``, whose value is 1; the formula was right, the band not
#: excluded).
BAND_SCENE = {
    "name": "random-random", "dim": 3, "k": 3,
    "contacts": [
        {"point": [1e-07, 0.8879999, 0.3290006], "normal": [0.0, 0.286, 0.249], "mu": 1.0},
        {"point": [1e-07, 0.3999995, 0.0740004], "normal": [0.0, -0.243, -0.906]},
        {"point": [1.3e-06, 9e-07, -7e-07], "normal": [-0.0, 0.82, 0.0], "mu": 1.0},
        {"point": [-0.1920013, -6e-07, 0.0], "normal": [-0.885, 0.0, 0.0], "mu": 1.0},
        {"point": [-0.7130023, 0.0079998, -1.2e-06], "normal": [-0.239, -0.752, 0.02]},
    ],
}  # fmt: skip


def test_tolerance_band_scene_equals_brute_and_is_not_held_to_euler():
    rows = scene_rows(scene_from_dict(BAND_SCENE))
    cs = "00000"
    assert cs in enumerate_cs_brute(rows.N).signs
    zono = enumerate_ss_zonotope(rows.N, rows.T, cs, rows.k)
    assert ranks_of(zono) == ranks_of(enumerate_ss_brute(rows.N, rows.T, cs, rows.k))
    d0 = null_space(partition_rows(rows.N, rows.T, cs, rows.k)[0]).shape[1]
    assert d0 == 1 and zono.euler_characteristic() == 1  # not (-1) ** d0: faces dropped
    assert sorted(zono.ranks.tolist()) != combinatorial_ranks(rows.N, rows.T, cs, rows.k)
    for every in enumerate_cs_brute(rows.N).signs:  # and every cs-mode passes the checks
        check_lattice(
            rows.N, rows.T, every, rows.k, enumerate_ss_zonotope(rows.N, rows.T, every, rows.k)
        )


def test_combinatorial_ranks_are_the_lattice_far_from_the_tolerances():
    # the grid box on a table: exact, so the lattice is every combinatorial face
    scene = scene_from_dict(
        {"dim": 3, "contacts": [
            {"point": [x, y, -0.5], "normal": [0, 0, 1]} for x in (-0.5, 0.5) for y in (-0.5, 0.5)
        ]}
    )  # fmt: skip
    rows = scene_rows(scene)
    for cs in enumerate_cs_brute(rows.N).signs:
        zono = enumerate_ss_zonotope(rows.N, rows.T, cs, rows.k)
        assert sorted(zono.ranks.tolist()) == combinatorial_ranks(rows.N, rows.T, cs, rows.k)


# --------------------------------------------------------------------------- reference cases


def test_reference_cases_match_expected_and_brute(reference_case):
    scene, expected = reference_case
    modes = enumerate_modes(scene, cs_method="brute", ss_method="zonotope")
    assert modes.n_ss_total == expected["n_ss_total"]
    assert modes.to_dict()["ss_modes"] == {
        cs: sorted(ss) for cs, ss in expected["ss_modes"].items()
    }
    rows = scene_rows(scene)
    for cs in expected["ss_modes"]:
        zono = enumerate_ss_zonotope(rows.N, rows.T, cs, rows.k)
        assert ranks_of(zono) == ranks_of(enumerate_ss_brute(rows.N, rows.T, cs, rows.k)), cs
        check_lattice(rows.N, rows.T, cs, rows.k, zono)


def test_dispatch_by_name(reference_case):
    scene, expected = reference_case
    rows = scene_rows(scene)
    cs = max(expected["ss_modes"], key=lambda m: len(expected["ss_modes"][m]))
    lat = enumerate_ss_modes(rows.N, rows.T, cs, rows.k, method="zonotope")
    assert list(lat.signs) == sorted(expected["ss_modes"][cs])


def test_single_contact_k2_has_nine_ssranks_of():
    s = scene_from_dict({"dim": 3, "contacts": [{"point": [0, 0, 0], "normal": [0, 0, 1]}]})
    modes = enumerate_modes(s, cs_method="brute", ss_method="zonotope")
    assert modes.n_cs == 2 and modes.n_ss_total == 10 and len(modes.ss["0"]) == 9
    assert sorted(modes.ss["0"].f_vector().items()) == [(3, 1), (4, 4), (5, 4)]


def test_no_contacting_contact_has_the_one_empty_mode():
    s = scene_from_dict({"dim": 2, "contacts": [{"point": [0, -1], "normal": [0, 1]}]})
    rows = scene_rows(s)
    lat = enumerate_ss_zonotope(rows.N, rows.T, "+", rows.k)
    assert lat.signs == ("",) and lat.rank(0) == 3
    assert sign_vector(rows.N, lat.interior_points[0]) == "+"
    empty = enumerate_ss_zonotope(np.zeros((0, 3)), np.zeros((0, 3)), "", 1)
    assert empty.signs == ("",) and empty.rank(0) == 3


def test_impossible_cs_mode_gives_noranks_of():
    # Two opposite walls: the object cannot leave both, so "++" has no ss-mode.
    N = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    T = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    assert len(enumerate_ss_zonotope(N, T, "++", 1)) == 0
    assert len(enumerate_ss_brute(N, T, "++", 1)) == 0


# --------------------------------------------------------------------------- the zonotope


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.integers(1, 4).flatmap(
        lambda r: st.lists(
            st.lists(st.integers(-3, 3), min_size=r, max_size=r),
            min_size=r,
            max_size=8,
        )
    )
)
def test_minkowski_sum_vertices_are_the_hull_of_all_sign_sums(rows):
    G = np.array(rows, dtype=np.float64)
    G = G[np.linalg.norm(G, axis=1) > 0]
    r = G.shape[1]
    if G.shape[0] == 0 or np.linalg.matrix_rank(G) < r:
        return
    Z = build_zonotope(G)
    # Independent answer: the vertices of the hull of all 2^m points Σ s_i g_i.
    S = np.array(list(itertools.product((1, -1), repeat=G.shape[0])))
    P = S @ G
    hull_vertices = (
        {int(np.argmax(P[:, 0])), int(np.argmin(P[:, 0]))}
        if r == 1
        else set(ConvexHull(P).vertices)
    )
    want = {tuple(S[i]) for i in hull_vertices}
    assert {tuple(int(x) for x in s) for s in Z.vertex_signs} == want
    np.testing.assert_allclose(Z.vertices, Z.vertex_signs @ G, atol=1e-9)
    # Face lattice: Euler's relation Σ_j (-1)^j f_j = 1 (Z itself included), graded covers.
    signs, dims, interior, covers = zonotope_face_lattice(Z)
    # Kaibel–Pfetsch over the vertices (bottom-up) and over the facets (top-down) agree.
    for ground in ("vertices", "facets"):
        other = zonotope_face_lattice(Z, ground)
        assert dict(zip(other[0], other[1].tolist(), strict=True)) == dict(
            zip(signs, dims.tolist(), strict=True)
        )
        assert {(other[0][a], other[0][b]) for a, b in other[3]} == {
            (signs[a], signs[b]) for a, b in covers
        }
    assert sum((-1) ** int(j) for j in dims) == 1
    assert int(dims.max()) == r and list(dims).count(r) == 1
    assert all(dims[hi] == dims[lo] + 1 for lo, hi in covers)
    assert len(set(signs)) == len(signs)
    # Ziegler 7.17: the zonotope face with sign vector s is the arrangement face s.
    for s, c in zip(signs, interior, strict=True):
        assert sign_vector(G, c) == s


# --------------------------------------------------------------------------- random scenes
# Scenes from the shared strategy: 1–6 contacts, 2D/3D, k = 1, 2, 3, of the kinds random,
# box faces (coplanar, parallel, opposite), parallel normals and repeated contacts.


@settings(SCENE_SETTINGS, max_examples=200)
@given(random_scene_dicts(max_contacts=6), st.data())
def test_random_scenes_zonotope_equals_brute(scene_dict, data):
    rows = scene_rows(scene_from_dict(scene_dict))
    cs = data.draw(st.sampled_from(enumerate_cs_brute(rows.N).signs), label="cs_mode")
    zono = enumerate_ss_zonotope(rows.N, rows.T, cs, rows.k)
    assert ranks_of(zono) == ranks_of(enumerate_ss_brute(rows.N, rows.T, cs, rows.k))
    check_lattice(rows.N, rows.T, cs, rows.k, zono)


@settings(SCENE_SETTINGS, max_examples=60)
@given(random_scene_dicts(max_contacts=4))
def test_random_scenes_lattice_properties_at_every_cs_mode(scene_dict):
    rows = scene_rows(scene_from_dict(scene_dict))
    for cs in enumerate_cs_brute(rows.N).signs:
        check_lattice(rows.N, rows.T, cs, rows.k, enumerate_ss_zonotope(rows.N, rows.T, cs, rows.k))


@pytest.mark.slow
@settings(SCENE_SETTINGS, max_examples=300)
@given(random_scene_dicts(max_contacts=6))
def test_random_scenes_every_cs_mode_equals_brute_slow(scene_dict):
    rows = scene_rows(scene_from_dict(scene_dict))
    for cs in enumerate_cs_brute(rows.N).signs:
        zono = enumerate_ss_zonotope(rows.N, rows.T, cs, rows.k)
        assert ranks_of(zono) == ranks_of(enumerate_ss_brute(rows.N, rows.T, cs, rows.k)), cs
        check_lattice(rows.N, rows.T, cs, rows.k, zono)
