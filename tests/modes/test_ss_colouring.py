"""The arrangement's colouring near degeneracies: refined until realizable, equal to brute.

The scenes in ``data/inconsistent_colouring.json`` are boxes against planes with a
simulator's offsets (1e-5 to 1e-3 of the box), drawn by ``box_like_scene_dicts``. At the
listed cs-modes one tangent row passes within ``SIGN_TOL`` of some rays of a face it cuts:
coloured at ``SIGN_TOL`` the face had a facet on the hyperplane and rays strictly on both
sides, which no arrangement realizes, and ``enumerate_ss_arrangement`` warned that it
"coloured the arrangement inconsistently". The insertion now colours such a row again with
a finer tolerance until the colouring is realizable (the slivers this creates are thinner
than the existence margin, and the existence rule drops them).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import amp_gym.modes.ss_arrangement as ss_arrangement
from amp_gym.contact import scene_rows
from amp_gym.modes import enumerate_ss_arrangement, enumerate_ss_brute
from amp_gym.modes.preprocess import preprocess_rows, project_rows, split_rows
from amp_gym.scene import scene_from_dict

CASES = json.loads((Path(__file__).parent / "data" / "inconsistent_colouring.json").read_text())
PARAMS = [
    pytest.param(case["scene"], m, id=f"scene{i}-{m}")
    for i, case in enumerate(CASES)
    for m in case["cs_modes"]
]


def ranked(lattice):
    return sorted(zip(lattice.signs, lattice.ranks, strict=True))


def arrangement_of(rows, cs_mode):
    N_c, N_s, T_c = split_rows(rows.N, rows.T, cs_mode, rows.k)
    proj = project_rows(N_c, N_s, T_c)
    one_sided = np.arange(proj.A.shape[0]) < N_s.shape[0]
    R = preprocess_rows(proj.H, one_sided, row_scale=proj.norm_A)
    return ss_arrangement.PartialArrangement(R.rows, R.one_sided)


@pytest.mark.parametrize(("scene_dict", "cs_mode"), PARAMS)
def test_near_degenerate_colouring_is_refined_and_equals_brute(scene_dict, cs_mode):
    rows = scene_rows(scene_from_dict(scene_dict))
    arrangement = arrangement_of(rows, cs_mode)
    assert arrangement.n_refined > 0  # the case this file keeps: a refined insertion
    assert arrangement.n_inconsistent == 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the colouring warning must not fire
        lattice = enumerate_ss_arrangement(rows.N, rows.T, cs_mode, rows.k)
    assert ranked(lattice) == ranked(enumerate_ss_brute(rows.N, rows.T, cs_mode, rows.k))


def test_unrealizable_colouring_at_the_finest_tolerance_still_warns(monkeypatch):
    """If refining cannot help (here: forced off), the enumerator says so."""
    case = CASES[0]
    rows = scene_rows(scene_from_dict(case["scene"]))
    monkeypatch.setattr(ss_arrangement, "COLOURING_FINEST_TOL", ss_arrangement.SIGN_TOL)
    with pytest.warns(UserWarning, match="coloured the arrangement inconsistently"):
        enumerate_ss_arrangement(rows.N, rows.T, case["cs_modes"][0], rows.k)
