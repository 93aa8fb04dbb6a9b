"""Alg. 1 against the oracle on boxes with a simulator's noise (1e-5 to 1e-3 of the box).

On boxes whose contact points are offset by 1e-5 to 1e-3 of the box and whose normals carry
noise of that size (:func:`~tests.modes.conftest.noisy_box_scene_dicts`), the hull used to
report fewer cs-modes than the brute force on 54 of 300 scenes (never more, never another
rank). The brute force was right: each face it alone reported has a twist, found by an
independent LP (scipy, zero rows as equalities and by elimination), that reads its sign
vector with margins of 1.02e-5 to 1.8e-1, and every hull face is a brute face. The causes,
the first three fixed in :mod:`amp_gym.modes.cs_hull`:

1. A facet whose zero set lay inside another's was dropped as noise. On
   ``noisy_box_in_corner`` two extreme rays 0.015 rad apart read ``{2,3,7,8,9}`` and
   ``{2,3,4,7,8,9}`` as zero (row 2 at 1.5e-7 of the second ray is below ``SIGN_TOL``); the
   first, ``'++00+++000'``, has margin 1.1e-2 and was lost. Nested sets are now kept.
2. Alg. 6 snaps the lineality space of *all* rows: on ``noisy_box_opposite_walls`` the five
   unit rows have singular values down to 3.1e-7 (< ``RANK_TOL``; the product of a 2.3e-4
   gap between the opposite walls and a 1.7e-3 offset), so the hull worked in a 4-D space
   and lost ``'0+000'``, whose own zero rows have a gap of 2.1e-4 and whose largest margin is
   1.7e-3 (1.74e-3 with the zero rows as LP equalities too). The existence rule snaps every
   face's zero rows on its own. Whenever the hull's lattice is not certified exactly, the
   sign vectors one row group away from its faces are now tried by the rule, repeatedly.
3. Implicit equalities are decided by LPs that maximize a sum of margins; a row whose own
   largest margin was 1.02e-5 to 1.13e-5 stayed an equality and its faces were lost. Such
   rows are now searched too.
4. What the search cannot reach (19 of the 300 scenes, 41 faces): faces that exist *only*
   through the rule's snap of their own zero rows -- a singular value of their unit zero
   rows lies in ``(0, RANK_TOL]``, seen ``(2.3e-7, 1e-6]`` and once 4e-9, so that their null
   space is larger than the exact one (in exact arithmetic most are not faces at all) --
   and that differ from every face found in two or more row groups: rays of no polytope
   near the input.
5. Also residual, seen once in the slow sweep (margin 1.02e-5), kept as an allowance:
   thin faces, whose largest margin is within a factor of two of ``INTERIOR_MARGIN``, two or
   more row groups from every face found (slivers between nearly opposite walls, whose rows
   are within ``SIGN_TOL`` of zero at the hull's extreme rays).

:func:`test_noisy_boxes_hull_is_sound_and_misses_only_snapped_faces` pins exactly this:
the hull reports no face the brute force rejects (and the same rank for each), and every
brute face it misses is of kind 4 or 5.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings

from amp_gym.contact import scene_rows
from amp_gym.modes import Lattice, enumerate_cs_brute, enumerate_cs_hull, sign_vector
from amp_gym.modes.interior import max_margin
from amp_gym.modes.preprocess import unit_rows
from amp_gym.scene import load_scene, scene_from_dict
from amp_gym.tolerances import INTERIOR_MARGIN, RANK_TOL
from tests.modes.conftest import SCENE_SETTINGS, has_margin, noisy_box_scene_dicts

DATA = Path(__file__).parent / "data"

#: Singular values of unit rows below this are round-off of an exact degeneracy, not noise.
ROUND_OFF = 1e-12
#: Faces whose largest margin is below this many ``INTERIOR_MARGIN`` are thin (kind 5).
THIN = 2.0


def ranked(lattice: Lattice) -> dict[str, int]:
    return dict(zip(lattice.signs, lattice.ranks.tolist(), strict=True))


def snapped(N: np.ndarray, sign: str) -> bool:
    """Whether the face's unit zero rows have a singular value in (ROUND_OFF, RANK_TOL]."""
    zero = unit_rows(N[[i for i, c in enumerate(sign) if c == "0"]].reshape(-1, N.shape[1]))
    if zero.shape[0] == 0:
        return False
    s = np.linalg.svd(zero, compute_uv=False)
    return bool(np.any((s > ROUND_OFF) & (s <= RANK_TOL)))


def thin(N: np.ndarray, sign: str) -> bool:
    """Whether the face's largest margin (the rule's LP) is below ``THIN * INTERIOR_MARGIN``."""
    zero = N[[i for i, c in enumerate(sign) if c == "0"]].reshape(-1, N.shape[1])
    pos = N[[i for i, c in enumerate(sign) if c == "+"]].reshape(-1, N.shape[1])
    return max_margin(zero, pos)[0] < THIN * INTERIOR_MARGIN


def check_hull(N: np.ndarray) -> tuple[Lattice, Lattice]:
    """The hull's modes are brute-force modes of the same rank; it misses only the residual."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        hull = enumerate_cs_hull(N)
    brute = enumerate_cs_brute(N)
    got, want = ranked(hull), ranked(brute)
    assert not set(got) - set(want), sorted(set(got) - set(want))
    assert all(got[s] == want[s] for s in got)
    missed = [s for s in want if s not in got and not snapped(N, s) and not thin(N, s)]
    assert not missed, missed
    for s, v in zip(hull.signs, hull.interior_points, strict=True):
        assert sign_vector(N, v) == s and has_margin(N, s, v), s
    return hull, brute


@pytest.mark.parametrize(
    ("name", "face", "margin"),
    [("noisy_box_opposite_walls", "0+000", 1.7e-3), ("noisy_box_in_corner", "++00+++000", 1.1e-2)],
)
def test_noisy_boxes_hull_equals_brute(name, face, margin):
    N = scene_rows(load_scene(DATA / f"{name}.json")).N
    hull, brute = check_hull(N)
    assert ranked(hull) == ranked(brute)
    v = hull.interior_points[hull.signs.index(face)]
    s = np.array([1.0 if c == "+" else 0.0 for c in face])
    rows = N[s > 0]
    assert np.min(rows @ v / np.linalg.norm(rows, axis=1)) / np.max(np.abs(v)) > margin
    assert margin > 100 * INTERIOR_MARGIN  # no tolerance effect


@settings(SCENE_SETTINGS, max_examples=40)
@given(noisy_box_scene_dicts(max_contacts=8))
def test_noisy_boxes_hull_is_sound_and_misses_only_snapped_faces(scene_dict):
    check_hull(scene_rows(scene_from_dict(scene_dict)).N)


@pytest.mark.slow
@settings(SCENE_SETTINGS, max_examples=300)
@given(noisy_box_scene_dicts(max_contacts=10))
def test_noisy_boxes_sweep(scene_dict):
    check_hull(scene_rows(scene_from_dict(scene_dict)).N)
