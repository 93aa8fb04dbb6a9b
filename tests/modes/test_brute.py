"""The brute-force oracle itself: the reference cases and hand-checkable counts."""

from __future__ import annotations

import numpy as np

from amp_gym.contact import scene_rows
from amp_gym.modes import enumerate_cs_brute, enumerate_modes, enumerate_ss_brute, sign_vector
from amp_gym.scene import scene_from_dict


def test_reproduces_the_reference_cases(reference_case):
    scene, expected = reference_case
    modes = enumerate_modes(scene, cs_method="brute", ss_method="brute")
    assert modes.n_cs == expected["n_cs"]
    assert modes.n_ss_total == expected["n_ss_total"]
    assert list(modes.cs.signs) == sorted(expected["cs_modes"])
    for cs, ss in expected["ss_modes"].items():
        assert list(modes.ss[cs].signs) == sorted(ss)


def test_full_modes_list_every_cs_ss_pair_of_the_reference_cases(reference_case):
    scene, expected = reference_case
    modes = enumerate_modes(scene)
    full = modes.full_modes()
    assert len(full) == len(set(full)) == expected["n_ss_total"]
    assert full == sorted(full, key=lambda m: (m.split("|")[0], m.split("|")[1]))
    assert {m.split("|")[0] for m in full} == set(expected["cs_modes"])
    for cs, ss_modes in expected["ss_modes"].items():
        assert {m for m in full if m.split("|")[0] == cs} == {f"{cs}|{ss}" for ss in ss_modes}


def test_single_contact_k2_counts():
    s = scene_from_dict({"dim": 3, "contacts": [{"point": [0, 0, 0], "normal": [0, 0, 1]}]})
    modes = enumerate_modes(s, "brute", "brute")
    assert modes.n_cs == 2 and modes.n_ss_total == 10 and len(modes.ss["0"]) == 9


def test_interior_points_realize_their_signs_and_ranks_are_dimensions(reference_case):
    scene, _ = reference_case
    rows = scene_rows(scene)
    cs = enumerate_cs_brute(rows.N)
    for sign, v, r in zip(cs.signs, cs.interior_points, cs.ranks, strict=True):
        assert sign_vector(rows.N, v) == sign
        zero = rows.N[[i for i, c in enumerate(sign) if c == "0"]]
        assert r == rows.d - (np.linalg.matrix_rank(zero) if len(zero) else 0)
    for m in cs.signs:
        ss = enumerate_ss_brute(rows.N, rows.T, m, rows.k)
        c = [i for i, ch in enumerate(m) if ch == "0"]
        Tc = rows.T[[i * rows.k + j for i in c for j in range(rows.k)]].reshape(-1, rows.d)
        for sign, v in zip(ss.signs, ss.interior_points, strict=True):
            assert sign_vector(Tc, v) == sign
            assert sign_vector(rows.N, v) == m


def test_no_contacts_gives_one_mode():
    s = scene_from_dict({"dim": 3, "contacts": []})
    modes = enumerate_modes(s, "brute", "brute")
    assert modes.cs.signs == ("",) and modes.n_ss_total == 1
