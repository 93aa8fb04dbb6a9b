"""Boxes flush against planes: every enumerator against the oracle (the RetrieveBottle crash).

``amp_gym/RetrieveBottle-v1`` put a carton flush against a wall and an obstacle on a table;
PyBullet reported 12 contacts whose shared bottom edges are 1–2e-5 m apart, and Alg. 1 raised
``Lattice: cover '00+++++0++00' -> '00++++++++00' goes from rank 2 to 2``: two extreme rays
of its hull a few margins apart read different signs on rows that nearly vanish, and the
hull's level (not the numerical rank of the contacting rows) ranked their join. Every
method now decides existence and rank by the same rule (:mod:`amp_gym.modes.interior`,
:func:`~amp_gym.modes.preprocess.face_dims`), and so:

- that scene, and the exact boxes ``box_against_planes`` builds against two and three
  planes (adjacent and opposite), exact and with 1e-9 relative noise, give the brute
  force's cs-modes (hull) and, at every cs-mode, its ss-modes (arrangement, zonotope);
- random boxes touching planes on a subset of their faces (1–4 contacts per face), the
  family of that scene, give the brute force's cs-modes;
- with a simulator's offsets (ten to a thousand margins) the methods can still disagree
  on faces thinner than the tolerances make well defined, but every lattice holds together:
  no method raises, every interior point reads its mode, ranks are the numerical ones.

Also here: the thin faces the zonotope used to report (margins of a few ``SIGN_TOL``, which
the brute force rejects) are rejected by every method.
"""

from __future__ import annotations

import warnings
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from amp_gym.contact import scene_rows
from amp_gym.modes import (
    Lattice,
    enumerate_cs_brute,
    enumerate_cs_hull,
    enumerate_ss_arrangement,
    enumerate_ss_brute,
    enumerate_ss_zonotope,
    sign_vector,
)
from amp_gym.modes.preprocess import face_dims, null_space, restrict_rows, split_rows
from amp_gym.scene import Scene, scene_from_dict
from tests.modes.conftest import (
    SCENE_SETTINGS,
    box_like_scene_dicts,
    flush_box,
    retrieve_bottle_scene,
)

SS_METHODS = {"arrangement": enumerate_ss_arrangement, "zonotope": enumerate_ss_zonotope}

#: (faces, relative noise) of the exact flush boxes; the box in the three-plane corner is
#: slow for the zonotope (the full arrangement of 12 tangent rows) and runs with -m slow.
VARIANTS = [
    pytest.param(faces, eps, id=f"{''.join(faces)}-{eps:g}", marks=marks)
    for faces, marks in [
        (("-z", "+x"), ()),  # table and wall: two adjacent planes
        (("+x", "-x"), ()),  # between two opposite walls
        (("-z", "+x", "-x"), ()),  # on a table between opposite walls
        (("-z", "+x", "+y"), (pytest.mark.slow,)),  # the corner: wall and adjacent obstacle
    ]
    for eps in (0.0, 1e-9)
]


def zero_masks(signs: tuple[str, ...], width: int) -> np.ndarray:
    """Which rows each sign vector has at '0', shape (len(signs), width)."""
    out = np.zeros((len(signs), width), dtype=bool)
    for i, s in enumerate(signs):
        out[i] = [c == "0" for c in s]
    return out


def ranked(lattice: Lattice) -> dict[str, int]:
    return dict(zip(lattice.signs, lattice.ranks.tolist(), strict=True))


def hull(N: np.ndarray) -> Lattice:
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        return enumerate_cs_hull(N)


def check_cs(lattice: Lattice, N: np.ndarray) -> None:
    """Interior points read their modes, ranks are the numerical ones, covers go up one."""
    for s, v in zip(lattice.signs, lattice.interior_points, strict=True):
        assert sign_vector(N, v) == s
    assert lattice.ranks.tolist() == face_dims(N, zero_masks(lattice.signs, N.shape[0])).tolist()
    for i, ups in enumerate(lattice.up):
        assert all(lattice.ranks[j] == lattice.ranks[i] + 1 for j in ups)


def check_ss(lattice: Lattice, N: np.ndarray, T: np.ndarray, cs: str, k: int) -> None:
    """Interior points read the cs-mode and their ss-mode; ranks are the numerical ones."""
    N_c, _, T_c = split_rows(N, T, cs, k)
    for s, v in zip(lattice.signs, lattice.interior_points, strict=True):
        assert sign_vector(N, v) == cs
        assert sign_vector(T_c, v) == s
    B = null_space(N_c) if np.any(N_c) else None
    zero = zero_masks(lattice.signs, T_c.shape[0])
    assert lattice.ranks.tolist() == face_dims(restrict_rows(T_c, B), zero).tolist()
    for i, ups in enumerate(lattice.up):
        assert all(lattice.ranks[j] == lattice.ranks[i] + 1 for j in ups)


@cache
def _brute(name: str, scene: Scene) -> tuple[Lattice, dict[str, Lattice]]:
    rows = scene_rows(scene)
    cs = enumerate_cs_brute(rows.N)
    return cs, {m: enumerate_ss_brute(rows.N, rows.T, m, rows.k) for m in cs.signs}


_SCENES: dict[str, Scene] = {}


def scene_named(name: str) -> Scene:
    if name not in _SCENES:
        if name == "retrieve_bottle":
            _SCENES[name] = scene_from_dict(retrieve_bottle_scene())
        else:
            faces, eps = name.split("|")
            _SCENES[name] = flush_box(tuple(faces.split(",")), float(eps))
    return _SCENES[name]


def brute(name: str) -> tuple[Lattice, dict[str, Lattice]]:
    return _brute(name, scene_named(name))


# --------------------------------------------------------------------------- the env's scene


def test_retrieve_bottle_scene_hull_equals_brute():
    rows = scene_rows(scene_named("retrieve_bottle"))
    lat = hull(rows.N)  # raised ValueError (a cover within one rank) before the fix
    cs, _ = brute("retrieve_bottle")
    assert ranked(lat) == ranked(cs)
    assert len(lat) == 183
    assert [list(u) for u in lat.up] == [list(u) for u in cs.up]
    check_cs(lat, rows.N)


@pytest.mark.parametrize("method", sorted(SS_METHODS))
def test_retrieve_bottle_scene_ss_methods_equal_brute(method):
    rows = scene_rows(scene_named("retrieve_bottle"))
    cs, ss = brute("retrieve_bottle")
    for m in cs.signs:
        lat = SS_METHODS[method](rows.N, rows.T, m, rows.k)
        assert ranked(lat) == ranked(ss[m]), m
        check_ss(lat, rows.N, rows.T, m, rows.k)
    assert sum(len(lat) for lat in ss.values()) == 411


# --------------------------------------------------------------------------- exact boxes


@pytest.mark.parametrize(("faces", "eps"), VARIANTS)
def test_flush_boxes_hull_equals_brute(faces, eps):
    name = f"{','.join(faces)}|{eps}"
    rows = scene_rows(scene_named(name))
    lat = hull(rows.N)
    cs, _ = brute(name)
    assert ranked(lat) == ranked(cs)
    assert ranked(lat) == ranked(hull(scene_rows(scene_named(f"{','.join(faces)}|0.0")).N))
    check_cs(lat, rows.N)


@pytest.mark.parametrize("method", sorted(SS_METHODS))
@pytest.mark.parametrize(("faces", "eps"), VARIANTS)
def test_flush_boxes_ss_methods_equal_brute(faces, eps, method):
    name = f"{','.join(faces)}|{eps}"
    rows = scene_rows(scene_named(name))
    cs, ss = brute(name)
    for m in cs.signs:
        lat = SS_METHODS[method](rows.N, rows.T, m, rows.k)
        assert ranked(lat) == ranked(ss[m]), m
        check_ss(lat, rows.N, rows.T, m, rows.k)


def test_flush_box_counts():
    # the exact boxes' counts: corner 136 (DESIGN.md), table and wall 46, two opposite
    # walls pin the box in x (only '0' on them), and on a table too
    assert len(brute("-z,+x,+y|0.0")[0]) == 136
    assert len(brute("-z,+x|0.0")[0]) == 46
    assert brute("+x,-x|0.0")[0].signs == ("0" * 8,)
    assert all(s[4:] == "0" * 8 for s in brute("-z,+x,-x|0.0")[0].signs)


# --------------------------------------------------------------------------- random boxes


@settings(SCENE_SETTINGS, max_examples=150)
@given(box_like_scene_dicts(offsets=(0.0, 1e-9)))
def test_random_flush_boxes_hull_equals_brute(scene_dict):
    N = scene_rows(scene_from_dict(scene_dict)).N
    lat = hull(N)
    assert ranked(lat) == ranked(enumerate_cs_brute(N))
    check_cs(lat, N)


@pytest.mark.slow
@settings(SCENE_SETTINGS, max_examples=100)
@given(box_like_scene_dicts(max_contacts=8, offsets=(0.0, 1e-9)), st.data())
def test_random_flush_boxes_every_method_equals_brute(scene_dict, data):
    rows = scene_rows(scene_from_dict(scene_dict))
    cs = enumerate_cs_brute(rows.N)
    assert ranked(hull(rows.N)) == ranked(cs)
    m = data.draw(st.sampled_from(cs.signs), label="cs_mode")
    want = ranked(enumerate_ss_brute(rows.N, rows.T, m, rows.k))
    for method in SS_METHODS.values():
        assert ranked(method(rows.N, rows.T, m, rows.k)) == want, m


@settings(SCENE_SETTINGS, max_examples=60)
@given(box_like_scene_dicts(max_contacts=10, offsets=(1e-5, 1e-4, 1e-3)), st.data())
def test_simulator_offsets_give_self_consistent_lattices(scene_dict, data):
    # Ten to a thousand margins off a degenerate box: no pinned answer, but no method
    # raises and every lattice holds together.
    rows = scene_rows(scene_from_dict(scene_dict))
    with warnings.catch_warnings():
        # the arrangement's colouring warning is a failure (tests/modes/test_ss_colouring.py)
        warnings.filterwarnings("error", message=".*coloured the arrangement inconsistently")
        lat = enumerate_cs_hull(rows.N)
        check_cs(lat, rows.N)
        for m in data.draw(st.lists(st.sampled_from(lat.signs), min_size=1, max_size=3)):
            for method in SS_METHODS.values():
                check_ss(method(rows.N, rows.T, m, rows.k), rows.N, rows.T, m, rows.k)


# --------------------------------------------------------------------------- thin faces

#: A generic scene whose cs-mode '+++00' has slivers: the zonotope used to report five
#: faces with margins between 4.6e-6 and 7.5e-6, below INTERIOR_MARGIN, that the brute
#: force rejects.
THIN = {
    "dim": 3,
    "k": 3,
    "contacts": [
        {"point": p, "normal": n}
        for p, n in zip(
            [
                [0.7, 0.5, -0.9],
                [0.3, 0.6, 0.3],
                [-0.6, 1, -1],
                [-0.9, -0.2, -0.3],
                [-0.8, 0.9, -0.9],
            ],
            [
                [1.2, -0.8, 1.5],
                [-1.5, -0.6, 1.8],
                [1, 0, -2.2],
                [-1.3, 0.4, -0.6],
                [-0.5, 0.9, 1.5],
            ],
            strict=True,
        )
    ],
}
THIN_FACES = ("--+++-", "--+++0", "--++--", "--++0-", "--0++-")


@pytest.mark.parametrize("method", sorted(SS_METHODS))
def test_thin_faces_are_rejected_by_every_method(method):
    rows = scene_rows(scene_from_dict(THIN))
    want = enumerate_ss_brute(rows.N, rows.T, "+++00", rows.k)
    got = SS_METHODS[method](rows.N, rows.T, "+++00", rows.k)
    assert ranked(got) == ranked(want)
    assert len(got) == 56 and not set(THIN_FACES) & set(got.signs)
    check_ss(got, rows.N, rows.T, "+++00", rows.k)
    assert ranked(hull(rows.N)) == ranked(enumerate_cs_brute(rows.N))
