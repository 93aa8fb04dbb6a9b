"""cs-modes by polar convex hull (Alg. 1) against the oracle, and its lattice properties."""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from amp_gym.contact import scene_rows
from amp_gym.modes import Lattice, enumerate_cs_brute, enumerate_cs_modes, sign_leq, sign_vector
from amp_gym.modes.cs_hull import enumerate_cs_hull
from amp_gym.modes.preprocess import row_space
from amp_gym.scene import scene_from_dict
from amp_gym.tolerances import INTERIOR_MARGIN
from tests.modes.conftest import (
    box_in_corner,
    move_scene,
    random_scene_dicts,
    reference_case_params,
    rigid_motions,
    scenes,
)

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True)


def rows_of(scene_dict: dict) -> np.ndarray:
    return scene_rows(scene_from_dict(scene_dict)).N


def hull(N: np.ndarray) -> Lattice:
    """Alg. 1, failing on any RuntimeWarning (it has no fallback to the oracle any more)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        return enumerate_cs_hull(N)


def ranked(lattice: Lattice) -> dict[str, int]:
    return dict(zip(lattice.signs, lattice.ranks.tolist(), strict=True))


def check_lattice(lat: Lattice, N: np.ndarray) -> None:
    """Every structural property a cs lattice must have."""
    n, d = N.shape
    signs = lat.signs
    assert all(len(s) == n and set(s) <= {"0", "+"} for s in signs)
    # ranks are face dimensions: d - rank of the contacting rows
    for s, r in zip(signs, lat.ranks, strict=True):
        zero = N[[i for i, c in enumerate(s) if c == "0"]].reshape(-1, d)
        assert r == d - row_space(zero).shape[1], s
    # interior points realize their sign vectors, with margin on the separating rows
    for s, v in zip(signs, lat.interior_points, strict=True):
        assert sign_vector(N, v) == s
        plus = [i for i, c in enumerate(s) if c == "+"]
        if plus:
            margin = np.min(N[plus] @ v / np.linalg.norm(N[plus], axis=1)) / np.max(np.abs(v))
            assert margin > INTERIOR_MARGIN, (s, margin)
    # graded: every cover goes up exactly one rank (and up/down agree)
    for i, ups in enumerate(lat.up):
        for j in ups:
            assert lat.ranks[j] == lat.ranks[i] + 1
            assert i in lat.down[j]
    # the order (transitive closure of the covers) is the sign-vector order
    for i in range(len(lat)):
        above = set(lat.above(i))
        for j in range(len(lat)):
            if j != i:
                assert (j in above) == sign_leq(signs[i], signs[j]), (signs[i], signs[j])
    # one minimal face (the lineality space, all contacting rows of the cone) and one
    # maximal face (the whole cone)
    assert len(lat.minimal()) == 1 and len(lat.maximal()) == 1
    # Euler characteristic of the cone's face poset
    d_lin = int(lat.ranks.min())
    expected = (-1) ** d_lin if len(lat) == 1 else 0
    assert lat.euler_characteristic() == expected


# --------------------------------------------------------------------------- oracle


@pytest.mark.parametrize("case", reference_case_params())
def test_reproduces_the_reference_cases(case):
    scene = case.scene()
    N = scene_rows(scene).N
    lat = hull(N)
    assert len(lat) == case.expected["n_cs"]
    assert set(lat.signs) == set(case.expected["cs_modes"])
    assert ranked(lat) == ranked(enumerate_cs_brute(N))
    check_lattice(lat, N)
    assert list(enumerate_cs_modes(N, "hull").signs) == sorted(case.expected["cs_modes"])


@SETTINGS
@given(scenes())
def test_equals_brute_force_on_random_scenes(scene):
    N = scene_rows(scene).N
    lat = hull(N)
    assert ranked(lat) == ranked(enumerate_cs_brute(N))
    check_lattice(lat, N)


def test_box_in_three_wall_corner_has_136_modes():
    N = rows_of(box_in_corner(4))
    lat = hull(N)
    assert len(lat) == 136
    assert lat.f_vector() == {0: 1, 1: 9, 2: 30, 3: 47, 4: 36, 5: 12, 6: 1}
    assert ranked(lat) == ranked(enumerate_cs_brute(N))
    check_lattice(lat, N)


# --------------------------------------------------------------------------- degenerate cases


@pytest.mark.parametrize("dim", [2, 3])
def test_single_contact(dim):
    normal = [0.3, 1.0] if dim == 2 else [0.2, -0.1, 1.0]
    lat = enumerate_cs_hull(
        rows_of({"dim": dim, "contacts": [{"point": [0.5] * dim, "normal": normal}]})
    )
    d = 3 if dim == 2 else 6
    assert ranked(lat) == {"+": d, "0": d - 1}
    assert lat.up[lat.index("0")] == (lat.index("+"),)


@pytest.mark.parametrize("dim", [2, 3])
def test_box_pinned_in_every_direction_has_only_all_contacting(dim):
    box = box_faces(dim, faces=list(itertools.product(range(dim), (-1, 1))))
    N = rows_of(box)
    lat = enumerate_cs_hull(N)
    assert ranked(lat) == {"0" * len(box["contacts"]): 0}
    assert np.all(lat.interior_points == 0)
    check_lattice(lat, N)


def test_box_between_two_walls_always_touches_them():
    box = box_faces(3, faces=[(0, -1), (0, 1), (2, -1)])  # walls x = ±h, floor
    N = rows_of(box)
    lat = enumerate_cs_hull(N)
    assert all(s[:8] == "0" * 8 for s in lat.signs)
    assert ranked(lat) == ranked(enumerate_cs_brute(N))
    check_lattice(lat, N)


def test_box_on_table_has_a_lineality_space():
    N = rows_of(box_faces(3, faces=[(2, -1)]))  # four coplanar contacts
    lat = enumerate_cs_hull(N)
    assert len(lat) == 10
    assert lat.rank(lat.index("0000")) == 3  # slides and spins in the plane
    assert lat.euler_characteristic() == 0
    check_lattice(lat, N)


@pytest.mark.parametrize("dim", [2, 3])
def test_duplicate_and_parallel_rows_get_identical_signs(dim):
    up = [0.0] * (dim - 1) + [1.0]
    p = [0.25] * dim
    above = list(p)
    above[-1] += 1.0  # moved along the normal: the same row [n, p × n]
    contacts = [
        {"point": p, "normal": up},
        {"point": p, "normal": up},
        {"point": above, "normal": up},
        {"point": [-0.5] * dim, "normal": up},
    ]
    N = rows_of({"dim": dim, "contacts": contacts})
    lat = enumerate_cs_hull(N)
    assert all(s[0] == s[1] == s[2] for s in lat.signs)
    single = enumerate_cs_hull(N[[0, 3]])
    assert {s[0] + s[3] for s in lat.signs} == set(single.signs)
    assert ranked(lat) == ranked(enumerate_cs_brute(N))
    check_lattice(lat, N)


def test_zero_rows_are_always_contacting():
    N = rows_of(box_in_corner(2))
    with_zero = np.vstack([N[:3], np.zeros((1, 6)), N[3:]])
    lat = enumerate_cs_hull(with_zero)
    assert all(s[3] == "0" for s in lat.signs)
    assert {s[:3] + s[4:] for s in lat.signs} == set(enumerate_cs_hull(N).signs)


def test_no_rows_gives_the_whole_space():
    lat = enumerate_cs_hull(np.zeros((0, 6)))
    assert ranked(lat) == {"": 6}


def test_polar_dimension_one_and_two():
    # d2 = 1: all rows parallel; d2 = 2: a planar wedge (two rays), one redundant row
    one = enumerate_cs_hull(np.array([[1.0, 0, 0], [2.0, 0, 0]]))
    assert ranked(one) == {"++": 3, "00": 2}
    two = enumerate_cs_hull(np.array([[1.0, 0, 0], [0, 1.0, 0], [1.0, 1.0, 0]]))
    assert ranked(two) == {"+++": 3, "0++": 2, "+0+": 2, "000": 1}
    check_lattice(two, np.array([[1.0, 0, 0], [0, 1.0, 0], [1.0, 1.0, 0]]))


def test_redundant_row_inside_a_facet_and_inside_the_cone():
    # the cone over a square (4 rows) plus a row through a facet's interior and one
    # strictly inside the dual cone: both are redundant and lie on fewer faces
    square = [[1, 0, 1], [-1, 0, 1], [0, 1, 1], [0, -1, 1]]
    N = np.array(square + [[1, 1, 2], [0, 0, 1]], dtype=float)
    lat = enumerate_cs_hull(N)
    assert ranked(lat) == ranked(enumerate_cs_brute(N))
    check_lattice(lat, N)


@pytest.mark.parametrize("eps", [1e-9, 1e-7, 1e-6, 3e-6, 1e-5, 1e-2])
def test_noisy_degenerate_scenes_give_self_consistent_lattices(eps):
    # Below the snapping tolerances the degenerate answer stands; inside the band
    # (~1e-6 to 1e-5) no answer is pinned but the lattice must hold together (every face
    # certified by the existence rule, numerical ranks); far above it the perturbed
    # scene's own answer.
    base = box_in_corner(2)
    expected = ranked(hull(rows_of(base)))
    rng = np.random.default_rng(7)
    for _ in range(4):
        noisy = dict(
            base,
            contacts=[
                {
                    "point": (np.asarray(c["point"]) + eps * rng.standard_normal(3)).tolist(),
                    "normal": (np.asarray(c["normal"]) + eps * rng.standard_normal(3)).tolist(),
                }
                for c in base["contacts"]
            ],
        )
        N = rows_of(noisy)
        lat = hull(N)  # no warning, no fallback, at every noise level
        for s, v in zip(lat.signs, lat.interior_points, strict=True):
            assert sign_vector(N, v) == s
        for i, ups in enumerate(lat.up):
            assert all(lat.ranks[j] == lat.ranks[i] + 1 for j in ups)
        if eps <= 1e-7:
            assert ranked(lat) == expected
        if eps >= 1e-2:
            assert ranked(lat) == ranked(enumerate_cs_brute(N))


# --------------------------------------------------------------------------- invariance


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.data())
def test_invariant_under_rigid_motion(data):
    scene = data.draw(random_scene_dicts(move=False))
    moved = move_scene(scene, *data.draw(rigid_motions(scene["dim"])))
    assert ranked(enumerate_cs_hull(rows_of(moved))) == ranked(enumerate_cs_hull(rows_of(scene)))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.data())
def test_invariant_under_contact_reordering(data):
    scene = data.draw(random_scene_dicts(shuffle=False))
    n = len(scene["contacts"])
    perm = data.draw(st.permutations(range(n)))
    shuffled = dict(scene, contacts=[scene["contacts"][i] for i in perm])
    base = ranked(enumerate_cs_hull(rows_of(scene)))
    permuted = {"".join(s[i] for i in perm): r for s, r in base.items()}
    assert ranked(enumerate_cs_hull(rows_of(shuffled))) == permuted


# --------------------------------------------------------------------------- helpers


def box_faces(dim: int, faces: list[tuple[int, int]], half: float = 0.5) -> dict:
    """A box with contacts at the corners of the given faces (axis, side), normals inward."""
    contacts = []
    for axis, side in faces:
        for corner in itertools.product((-half, half), repeat=dim - 1):
            p = list(corner)
            p.insert(axis, side * half)
            n = [0.0] * dim
            n[axis] = -float(side)
            contacts.append({"point": p, "normal": n})
    return {"dim": dim, "contacts": contacts}
