"""The partial hyperplane arrangement ss enumerator (Alg. 3) against the oracle and geometry.

What is checked, for every cs-mode tested:

- the ss-mode set (and ranks, covers) equals ``tests/data/cases/expected`` and the brute force;
- every interior point v realizes exactly its sign vector over ``T_c`` (with margin),
  ``N_c v = 0`` and ``N_s v > 0``;
- the lattice is graded (covers go up one rank; they are exactly the covers of the
  sign-vector order), its order is :func:`~amp_gym.modes.signs.sign_leq`, and its maximal
  elements all have the dimension D of the cs-face;
- **Euler characteristic.** The ss-modes of a cs-mode are the relatively open cells
  ``F ∩ relint(H_cs)`` of the arrangement ``A(T_c)`` inside the relative interior of the
  cs-face ``H_cs = {N_c v = 0, N_s v >= 0}`` (AMP Thm. 3.6.1), and they partition it. The
  Euler characteristic with compact supports is additive over such a partition into
  locally closed pieces, a relatively open polyhedral cone of dimension j is homeomorphic
  to ``R^j`` (``χ_c = (-1)^j``), and ``relint(H_cs)`` is an open convex set of dimension
  ``D = d - rank(N_c)``, homeomorphic to ``R^D``. Hence

      Σ_{ss-modes s} (-1)^{rank(s)} = (-1)^D.

  Checks: one contact, k = 2, at ``'0'`` in 3-D: D = 5; one mode of rank 3 (sticking),
  four of rank 4, four of rank 5: -1 + 4 - 4 = -1. The all-separating mode: one mode of
  rank d. A generic central arrangement of m planes in R^3 (no cs constraints): on the
  sphere V = m(m-1), E = 2m(m-1), F = m(m-1) + 2, so 1 - V + E - F = -1 = (-1)^3.

Random scenes come from :mod:`tests.modes.conftest` (1–8 contacts, 2-D/3-D, k = 1, 2, 3,
coplanar, parallel and repeated contacts, rigid motions). The brute force is exponential,
so it is only asked about cs-modes with at most ``_BRUTE_ROWS`` tangent rows; the larger
ones are checked by the properties above and by invariance under reversing the contact
order (a different insertion order of Alg. 3). The full run is
``pytest tests/modes/test_ss_arrangement.py`` (the ``slow`` variant adds more examples
and the brute force on every cs-mode: ``pytest -m slow tests/modes/test_ss_arrangement.py``).
"""

from __future__ import annotations

import itertools
from math import comb

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from amp_gym.contact import scene_rows
from amp_gym.modes import (
    covers_from_signs,
    enumerate_cs_brute,
    enumerate_modes,
    enumerate_ss_brute,
    enumerate_ss_modes,
    preprocess_rows,
    sign_leq,
    sign_vector,
)
from amp_gym.modes.signs import sign_codes, sign_strings
from amp_gym.modes.ss_arrangement import PartialArrangement, enumerate_ss_arrangement
from amp_gym.scene import scene_from_dict
from tests.modes.conftest import (
    SCENE_SETTINGS,
    box_in_corner,
    check_ss_points,
    combinatorial_ranks,
    partition_rows,
    random_scene_dicts,
    ranks_of,
    reference_case_params,
)

#: Most tangent rows of a cs-mode for which the random tests ask the brute force.
_BRUTE_ROWS = 8
#: Most cs-modes per random scene that get the full property check.
_CS_PER_SCENE = 4


# --------------------------------------------------------------------------- helpers


def _covers(lattice):
    """Covers as a set of (lower sign, upper sign) pairs."""
    return {(lattice.signs[i], lattice.signs[j]) for i, u in enumerate(lattice.up) for j in u}


def check_lattice(N, T, cs, k, lattice, order=True):
    """Interior points, grading, covers, order = sign_leq, maximal ranks, Euler char."""
    N_c, N_s, T_c = partition_rows(N, T, cs, k)
    d = N.shape[1]
    check_ss_points(N, T, cs, k, lattice)
    if not len(lattice):
        return
    # Graded, and the covers are exactly those of the sign-vector order.
    for i, u in enumerate(lattice.up):
        assert all(lattice.rank(j) == lattice.rank(i) + 1 for j in u)
    derived = covers_from_signs(lattice.signs, lattice.ranks)
    assert [sorted(u) for u in derived] == [list(u) for u in lattice.up]
    if order:
        for j in range(len(lattice)):
            below = set(lattice.below(j))
            s_j = lattice.signs[j]
            expect = {i for i, s_i in enumerate(lattice.signs) if i != j and sign_leq(s_i, s_j)}
            assert below == expect
    D = d - (np.linalg.matrix_rank(N_c) if N_c.shape[0] else 0)
    assert {lattice.rank(i) for i in lattice.maximal()} == {D}
    # Σ(-1)^rank = (-1)^D holds for the exact arrangement's faces. Near a degenerate
    # configuration the existence rule drops faces thinner than INTERIOR_MARGIN, as the
    # brute force does (the random tests compare with it): then it need not hold.
    if sorted(lattice.ranks.tolist()) == combinatorial_ranks(N, T, cs, k):
        assert lattice.euler_characteristic() == (-1) ** D


def _reversed(scene_dict):
    out = dict(scene_dict)
    out["contacts"] = list(reversed(scene_dict["contacts"]))
    return out


def _reverse_ss(sign, k):
    """An ss string with its contacts (blocks of k) in reverse order."""
    blocks = [sign[i : i + k] for i in range(0, len(sign), k)]
    return "".join(reversed(blocks))


# --------------------------------------------------------------------------- reference cases


@pytest.mark.parametrize("case", reference_case_params())
def test_reference_cases_match_expected_and_brute(case):
    scene = case.scene()
    rows = scene_rows(scene)
    for cs, expected in case.expected["ss_modes"].items():
        lattice = enumerate_ss_arrangement(rows.N, rows.T, cs, rows.k)
        assert list(lattice.signs) == sorted(expected), cs
        brute = enumerate_ss_brute(rows.N, rows.T, cs, rows.k)
        assert ranks_of(lattice) == ranks_of(brute), cs
        assert _covers(lattice) == _covers(brute), cs


@pytest.mark.parametrize("case", reference_case_params())
def test_reference_cases_lattice_properties(case):
    scene = case.scene()
    rows = scene_rows(scene)
    for cs in case.expected["cs_modes"]:
        lattice = enumerate_ss_arrangement(rows.N, rows.T, cs, rows.k)
        check_lattice(rows.N, rows.T, cs, rows.k, lattice)


@pytest.mark.parametrize("case", reference_case_params())
def test_reference_cases_through_enumerate_modes(case):
    modes = enumerate_modes(case.scene(), cs_method="brute", ss_method="arrangement")
    assert modes.n_cs == case.expected["n_cs"]
    assert modes.n_ss_total == case.expected["n_ss_total"]
    for cs, expected in case.expected["ss_modes"].items():
        assert list(modes.ss[cs].signs) == sorted(expected)


# --------------------------------------------------------------------------- DESIGN.md counts


def test_single_contact_k2_has_9_ss_modes_at_0():
    s = scene_from_dict({"dim": 3, "contacts": [{"point": [0.3, -0.2, 0.1], "normal": [0, 1, 1]}]})
    modes = enumerate_modes(s, cs_method="brute", ss_method="arrangement")
    assert modes.n_cs == 2 and modes.n_ss_total == 10
    lat = modes.ss["0"]
    assert len(lat) == 9
    assert ranks_of(lat) == {
        "00": 3,
        "+0": 4,
        "-0": 4,
        "0+": 4,
        "0-": 4,
        "++": 5,
        "+-": 5,
        "-+": 5,
        "--": 5,
    }
    assert modes.ss["+"].signs == ("",) and modes.ss["+"].rank(0) == 6
    rows = scene_rows(s)
    check_lattice(rows.N, rows.T, "0", 2, enumerate_ss_arrangement(rows.N, rows.T, "0", 2))


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_single_contact_counts_for_k(k):
    # k >= 2 lines through the origin of the 2-D tangent plane: 1 + 2k + 2k faces;
    # one line: the line itself and two half-planes.
    s = scene_from_dict({"dim": 3, "k": k, "contacts": [{"point": [0, 0, 0], "normal": [0, 0, 1]}]})
    rows = scene_rows(s)
    lat = enumerate_ss_arrangement(rows.N, rows.T, "0", k)
    assert lat.f_vector() == ({4: 1, 5: 2} if k == 1 else {3: 1, 4: 2 * k, 5: 2 * k})


def test_no_contacts_and_all_separating():
    s = scene_from_dict({"dim": 3, "contacts": []})
    modes = enumerate_modes(s, cs_method="brute", ss_method="arrangement")
    assert modes.cs.signs == ("",) and modes.ss[""].signs == ("",) and modes.ss[""].rank(0) == 6
    # Box on a table, all separating: the cone N v > 0 is full-dimensional.
    box = scene_from_dict(box_in_corner(per_wall=4))
    rows = scene_rows(box)
    lat = enumerate_ss_arrangement(rows.N, rows.T, "+" * 12, 2)
    assert lat.signs == ("",) and lat.rank(0) == 6
    assert np.all(rows.N @ lat.interior_points[0] > 0)


def test_minimal_element_need_not_be_zero():
    # One contact contacting, one separating: {0} has N_s = 0, so it is no ss-mode; the
    # minimal ss-modes are rays of rank > dim of the lineality.
    s = scene_from_dict(
        {
            "dim": 2,
            "contacts": [
                {"point": [0, -1], "normal": [0, 1]},
                {"point": [-1, 0], "normal": [1, 0]},
            ],
        }
    )
    rows = scene_rows(s)
    lat = enumerate_ss_arrangement(rows.N, rows.T, "0+", 1)
    brute = enumerate_ss_brute(rows.N, rows.T, "0+", 1)
    assert ranks_of(lat) == ranks_of(brute)
    assert "0" not in lat or lat.rank(lat.index("0")) > 0
    check_lattice(rows.N, rows.T, "0+", 1, lat)


def test_not_a_cs_mode_gives_an_empty_lattice():
    # Two opposite contacts at one point: they cannot separate together.
    s = scene_from_dict(
        {
            "dim": 3,
            "contacts": [
                {"point": [0, 0, 0], "normal": [0, 0, 1]},
                {"point": [0, 0, 0], "normal": [0, 0, -1]},
            ],
        }
    )
    rows = scene_rows(s)
    for cs in ("++", "0+", "+0"):
        assert len(enumerate_ss_arrangement(rows.N, rows.T, cs, 2)) == 0
        assert len(enumerate_ss_brute(rows.N, rows.T, cs, 2)) == 0
    lat = enumerate_ss_arrangement(rows.N, rows.T, "00", 2)
    assert ranks_of(lat) == ranks_of(enumerate_ss_brute(rows.N, rows.T, "00", 2))
    check_lattice(rows.N, rows.T, "00", 2, lat)


def test_fully_constrained_object_sticks():
    # Six contacts pinning a box (rank N = 6): Null(N_c) = {0}, one sticking mode of rank 0.
    contacts = [
        {"point": [0.5, 0.2, 0], "normal": [-1, 0, 0]},
        {"point": [-0.5, -0.2, 0], "normal": [1, 0, 0]},
        {"point": [0, 0.5, 0.2], "normal": [0, -1, 0]},
        {"point": [0, -0.5, -0.2], "normal": [0, 1, 0]},
        {"point": [0.2, 0, 0.5], "normal": [0, 0, -1]},
        {"point": [-0.2, 0.3, -0.5], "normal": [0, 0, 1]},
    ]
    rows = scene_rows(scene_from_dict({"dim": 3, "contacts": contacts}))
    assert np.linalg.matrix_rank(rows.N) == 6
    lat = enumerate_ss_arrangement(rows.N, rows.T, "000000", 2)
    assert lat.signs == ("0" * 12,) and lat.rank(0) == 0
    assert ranks_of(lat) == ranks_of(enumerate_ss_brute(rows.N, rows.T, "000000", 2))


def test_dispatch_and_box_in_corner():
    box = scene_from_dict(box_in_corner(per_wall=4))
    rows = scene_rows(box)
    for cs in ("0" * 12, "0000" + "+" * 8, "00" + "+" * 10):
        lat = enumerate_ss_modes(rows.N, rows.T, cs, 2, method="arrangement")
        check_lattice(rows.N, rows.T, cs, 2, lat)
        assert ranks_of(lat) == ranks_of(enumerate_ss_brute(rows.N, rows.T, cs, 2))


# --------------------------------------------------------------------------- the arrangement itself


def _generic_rows(rng, m, r):
    rows = rng.normal(size=(m, r))
    return rows / np.linalg.norm(rows, axis=1, keepdims=True)


@pytest.mark.parametrize("m", [3, 4, 5, 7])
def test_generic_central_arrangement_in_r3(m):
    arr = PartialArrangement(_generic_rows(np.random.default_rng(m), m, 3), np.zeros(m, bool))
    dims = [arr.face_dim[f] for f in arr.active]
    V, E, F = m * (m - 1), 2 * m * (m - 1), m * (m - 1) + 2
    assert [dims.count(j) for j in range(4)] == [1, V, E, F]
    assert sum((-1) ** j for j in dims) == -1
    assert arr.n_inconsistent == 0


@pytest.mark.parametrize("r", [2, 3, 4, 5, 6])
def test_generic_arrangement_region_count(r):
    # Zaslavsky / Buck: m generic central hyperplanes in R^r have 2 Σ_{i<r} C(m-1, i) regions.
    m = r + 3
    arr = PartialArrangement(_generic_rows(np.random.default_rng(r), m, r), np.zeros(m, bool))
    regions = sum(1 for f in arr.active if arr.face_dim[f] == r)
    assert regions == 2 * sum(comb(m - 1, i) for i in range(r))
    assert sum((-1) ** arr.face_dim[f] for f in arr.active) == (-1) ** r


def test_halfspaces_cut_the_arrangement():
    # 2 halfspaces + 3 planes in R^3 against the faces found by sampling sign vectors.
    rng = np.random.default_rng(7)
    rows = _generic_rows(rng, 5, 3)
    sided = np.array([True, True, False, False, False])
    arr = PartialArrangement(rows, sided)
    found = {"".join("-0+"[c + 1] for c in row) for row in arr.sign_matrix(arr.active)}
    assert all(s[0] != "-" and s[1] != "-" for s in found)
    points = rng.normal(size=(20000, 3))
    sampled = {sign_vector(rows, p) for p in points if np.all(rows[:2] @ p > 0)}
    assert sampled <= found  # every region the sampling sees exists
    assert sampled == {s for s in found if "0" not in s}  # and regions are all found


def test_original_sign_strings_matches_reduced_rows_map():
    rng = np.random.default_rng(3)
    base = rng.normal(size=(3, 4))
    A = np.vstack([base, -base[0], 2 * base[1], np.zeros(4), base[2]])
    R = preprocess_rows(A, np.arange(7) < 1)
    S = rng.integers(-1, 2, size=(30, R.rows.shape[0])).astype(np.int8)
    fast = sign_strings(R.original_sign_matrix(S))
    slow = [R.original_signs("".join("-0+"[c + 1] for c in row)) for row in S]
    assert fast == slow
    assert sign_strings(R.original_sign_matrix(S)[:, 2:]) == [s[2:] for s in slow]
    assert np.array_equal(sign_codes(fast, A.shape[0]), R.original_sign_matrix(S))


# --------------------------------------------------------------------------- random scenes


def _check_random_scene(scene_dict, data, brute_rows, cs_per_scene):
    scene = scene_from_dict(scene_dict)
    rows = scene_rows(scene)
    k = rows.k
    cs_lattice = enumerate_cs_brute(rows.N)
    cs_all = list(cs_lattice.signs)
    # The most-contacting cs-mode, plus a few drawn ones.
    top = min(cs_all, key=lambda m: (-m.count("0"), m))
    extra = data.draw(st.lists(st.sampled_from(cs_all), max_size=cs_per_scene - 1, unique=True))
    chosen = list(dict.fromkeys([top, *extra]))
    rev_rows = scene_rows(scene_from_dict(_reversed(scene_dict)))
    for cs in chosen:
        lattice = enumerate_ss_arrangement(rows.N, rows.T, cs, k)
        assert len(lattice) > 0, cs  # every cs-mode has at least one ss-mode
        check_lattice(rows.N, rows.T, cs, k, lattice, order=len(lattice) <= 200)
        # Reversed contact order = a different insertion order; same modes.
        rev = enumerate_ss_arrangement(rev_rows.N, rev_rows.T, cs[::-1], k)
        assert {_reverse_ss(s, k): r for s, r in ranks_of(rev).items()} == ranks_of(lattice), cs
        if cs.count("0") * k <= brute_rows:
            brute = enumerate_ss_brute(rows.N, rows.T, cs, k)
            assert ranks_of(lattice) == ranks_of(brute), cs
            assert _covers(lattice) == _covers(brute), cs


@settings(SCENE_SETTINGS, max_examples=200)
@given(data=st.data())
def test_random_scenes_against_brute_and_properties(data):
    scene_dict = data.draw(random_scene_dicts())
    _check_random_scene(scene_dict, data, _BRUTE_ROWS, _CS_PER_SCENE)


@pytest.mark.slow
@settings(SCENE_SETTINGS, max_examples=500)
@given(data=st.data())
def test_random_scenes_slow_variant(data):
    scene_dict = data.draw(random_scene_dicts(max_contacts=6))
    _check_random_scene(scene_dict, data, 10, 16)


#: A random scene of the slow sweep (3 contacts, k = 3) whose all-contacting cs-mode has 10
#: faces thinner than INTERIOR_MARGIN: Alg. 3 equals brute force (245 modes), the exact
#: arrangement has 255 faces, so Σ(-1)^rank is -3, not (-1)^3.
THIN_FACES_SCENE = {
    "name": "random-random", "dim": 3, "k": 3,
    "contacts": [
        {"point": [0.0, 0.0, -0.345], "normal": [0.128, 0.221, -0.766]},
        {"point": [0.0, 0.943, -0.03], "normal": [-0.25, -0.031, 0.062]},
        {"point": [-0.097, -0.43, 0.097], "normal": [-0.062, 0.219, -0.75]},
    ],
}  # fmt: skip


def test_thin_faces_scene_equals_brute_and_is_not_held_to_euler():
    rows = scene_rows(scene_from_dict(THIN_FACES_SCENE))
    lattice = enumerate_ss_arrangement(rows.N, rows.T, "000", 3)
    assert ranks_of(lattice) == ranks_of(enumerate_ss_brute(rows.N, rows.T, "000", 3))
    assert len(lattice) == 245 and lattice.euler_characteristic() == -3
    assert len(combinatorial_ranks(rows.N, rows.T, "000", 3)) == 255
    check_lattice(rows.N, rows.T, "000", 3, lattice, order=False)


@pytest.mark.slow
@pytest.mark.parametrize("per_wall", [2, 3, 4])
def test_box_in_corner_every_cs_mode_against_brute(per_wall):
    box = scene_from_dict(box_in_corner(per_wall=per_wall))
    rows = scene_rows(box)
    for cs in enumerate_cs_brute(rows.N).signs:
        lat = enumerate_ss_arrangement(rows.N, rows.T, cs, 2)
        assert ranks_of(lat) == ranks_of(enumerate_ss_brute(rows.N, rows.T, cs, 2)), cs
        check_lattice(rows.N, rows.T, cs, 2, lat, order=False)


def test_all_subsets_of_a_tilted_square_table():
    # Every cs-mode of a square on a tilted table (exactly coplanar, parallel normals).
    n = np.array([0.0, 0.6, 0.8])
    t1 = np.array([1.0, 0.0, 0.0])
    t2 = np.cross(n, t1)
    contacts = [
        {"point": (a * t1 + b * t2).tolist(), "normal": n.tolist()}
        for a, b in itertools.product((-0.5, 0.5), repeat=2)
    ]
    rows = scene_rows(scene_from_dict({"dim": 3, "k": 3, "contacts": contacts}))
    for cs in enumerate_cs_brute(rows.N).signs:
        lat = enumerate_ss_arrangement(rows.N, rows.T, cs, 3)
        check_lattice(rows.N, rows.T, cs, 3, lat)
