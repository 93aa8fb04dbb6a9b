"""Mode enumeration on perturbed degenerate scenes (AMP §9's robustness limitation).

**The project's decision** (stated in :mod:`amp_gym.tolerances`): input that is within the
snapping tolerances (``RANK_TOL = PARALLEL_TOL = SIGN_TOL = 1e-6``, relative to row norms)
of a degenerate configuration -- coplanar contacts, parallel normals, repeated contacts,
concurrent tangent planes -- *is* that degenerate configuration. So:

- noise of relative size 1e-9 and 1e-7 on contact points (times the scene length scale)
  and on normals and tangent axes must give exactly the cs-modes, and for every cs-mode
  exactly the ss-modes (signs and ranks), of the unperturbed degenerate scene: no mode
  lost, none invented (the slivers such noise opens are below the tolerances and are
  read as the degenerate faces they approximate);
- noise of 1e-2 is far above the tolerances: it really changes the combinatorics (the
  scene is generic, or less degenerate), and then the right answer is the exact answer of
  the perturbed scene, which the brute force computes too; the arrangement must agree
  with it at every cs-mode.

Between the two (relative noise around 1e-6 to 1e-5) the answer is whichever side of the
tolerances the noise lands on; no test pins that band.

Tangent axes are given explicitly (the unperturbed scene's, perturbed): the derived
tangent (DESIGN.md: the coordinate axis least aligned with the normal, lowest index on
ties) is discontinuous at ties, so a perturbed axis-aligned normal could pick another axis
and relabel the ss-modes, which is not the question asked here. Seeds are fixed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from amp_gym.contact import scene_rows
from amp_gym.modes import (
    enumerate_cs_brute,
    enumerate_ss_brute,
    interior,
    sign_vector,
    ss_arrangement,
)
from amp_gym.modes.ss_arrangement import enumerate_ss_arrangement
from amp_gym.scene import Scene, load_scene, scene_from_dict, scene_to_dict
from tests.modes.conftest import box_in_corner, reference_cases

#: Relative noise levels below the snapping tolerance (the degenerate answer must stand).
SMALL_NOISE = (1e-9, 1e-7)
#: Relative noise that changes the combinatorics (the answer is the perturbed scene's own).
LARGE_NOISE = 1e-2
#: Fixed seeds, one perturbation each.
SEEDS = (0, 1, 2)


# --------------------------------------------------------------------------- scenes


def _box_on_table() -> dict[str, Any]:
    corners = [[x, y, -0.5] for x in (-0.5, 0.5) for y in (-0.5, 0.5)]
    return {
        "name": "box_on_table",
        "dim": 3,
        "contacts": [{"point": p, "normal": [0, 0, 1]} for p in corners],
    }


def _duplicate_contacts() -> dict[str, Any]:
    """A box on a table whose first two corners are reported twice (6 contacts)."""
    scene = _box_on_table()
    c = scene["contacts"]
    return {
        "name": "duplicates",
        "dim": 3,
        "contacts": [c[0], c[1], c[2], c[3], dict(c[0]), dict(c[1])],
    }


def _planar_box_in_corner() -> dict[str, Any]:
    contacts = [
        {"point": [-0.5, -0.5], "normal": [0, 1]},
        {"point": [0.5, -0.5], "normal": [0, 1]},
        {"point": [-0.5, -0.5], "normal": [1, 0]},
        {"point": [-0.5, 0.5], "normal": [1, 0]},
    ]
    return {"name": "planar_corner", "dim": 2, "contacts": contacts}


def _degenerate_scenes() -> dict[str, dict[str, Any]]:
    out = {c.name: scene_to_dict(c.scene()) for c in reference_cases()}
    out["box_on_table"] = _box_on_table()
    out["duplicates"] = _duplicate_contacts()
    out["box_in_corner_2"] = box_in_corner(per_wall=2)
    out["planar_corner"] = _planar_box_in_corner()
    return out


SCENES = _degenerate_scenes()


def _with_explicit_tangents(scene: dict[str, Any]) -> dict[str, Any]:
    """The scene with each contact's (derived or given) tangent written out."""
    validated = scene_from_dict(scene)
    out = dict(scene)
    pairs = zip(scene["contacts"], validated.contacts, strict=True)
    out["contacts"] = [{**c, "tangent": v.tangent.tolist()} for c, v in pairs]
    return out


def perturb(scene: dict[str, Any], eps: float, seed: int) -> Scene:
    """The scene with relative Gaussian noise eps on points (× length scale), normals, tangents."""
    rng = np.random.default_rng(seed)
    explicit = _with_explicit_tangents(scene)
    L = scene_from_dict(explicit).length_scale
    out = dict(explicit)
    contacts = []
    for c in explicit["contacts"]:
        dim = len(c["point"])
        n = np.asarray(c["normal"], dtype=float)
        n = n / np.linalg.norm(n)
        contacts.append(
            {
                **c,
                "point": (
                    np.asarray(c["point"], dtype=float) + eps * L * rng.normal(size=dim)
                ).tolist(),
                "normal": (n + eps * rng.normal(size=dim)).tolist(),
                "tangent": (
                    np.asarray(c["tangent"], dtype=float) + eps * rng.normal(size=dim)
                ).tolist(),
            }
        )
    out["contacts"] = contacts
    return scene_from_dict(out)


def _all_modes(scene: Scene) -> dict[str, dict[str, int]]:
    """cs-mode -> {ss-mode: rank}, cs by the brute force, ss by the arrangement."""
    rows = scene_rows(scene)
    cs = enumerate_cs_brute(rows.N)
    out = {}
    for m in cs.signs:
        lat = enumerate_ss_arrangement(rows.N, rows.T, m, rows.k)
        _check_points(rows, m, lat)
        out[m] = dict(zip(lat.signs, (int(r) for r in lat.ranks), strict=True))
    return out


def _check_points(rows, cs, lattice):
    d, k = rows.d, rows.k
    c = [i for i, ch in enumerate(cs) if ch == "0"]
    T_c = rows.T[[i * k + j for i in c for j in range(k)]].reshape(-1, d)
    for sign, v in zip(lattice.signs, lattice.interior_points, strict=True):
        assert sign_vector(T_c, v) == sign, (cs, sign)
        assert sign_vector(rows.N, v) == cs, (cs, sign)


_UNPERTURBED: dict[str, dict[str, dict[str, int]]] = {}


def _unperturbed(name: str) -> dict[str, dict[str, int]]:
    if name not in _UNPERTURBED:
        _UNPERTURBED[name] = _all_modes(perturb(SCENES[name], 0.0, 0))
    return _UNPERTURBED[name]


# --------------------------------------------------------------------------- tests


@pytest.mark.parametrize("name", ["box_on_table", "duplicates", "box_in_corner_2", "planar_corner"])
def test_unperturbed_extra_scenes_match_brute(name):
    scene = perturb(SCENES[name], 0.0, 0)
    rows = scene_rows(scene)
    for cs, modes in _unperturbed(name).items():
        brute = enumerate_ss_brute(rows.N, rows.T, cs, rows.k)
        assert modes == dict(zip(brute.signs, (int(r) for r in brute.ranks), strict=True)), cs


def test_explicit_tangents_do_not_change_the_scene():
    for name, scene in SCENES.items():
        a, b = scene_rows(scene_from_dict(scene)), scene_rows(perturb(scene, 0.0, 0))
        np.testing.assert_allclose(a.T, b.T, atol=1e-12, err_msg=name)


@pytest.mark.parametrize("eps", SMALL_NOISE)
@pytest.mark.parametrize("name", sorted(SCENES))
def test_noise_below_the_snapping_tolerance_keeps_every_mode(name, eps):
    expected = _unperturbed(name)
    for seed in SEEDS:
        got = _all_modes(perturb(SCENES[name], eps, seed))
        assert sorted(got) == sorted(expected), f"cs-modes changed (eps={eps}, seed={seed})"
        for cs in expected:
            lost = set(expected[cs]) - set(got[cs])
            invented = set(got[cs]) - set(expected[cs])
            assert not lost and not invented, (cs, eps, seed, sorted(lost), sorted(invented))
            assert got[cs] == expected[cs], (cs, eps, seed)


@pytest.mark.parametrize(
    "name", ["box_on_table", "box_against_wall", "triangle_on_table", "duplicates", "planar_corner"]
)
def test_large_noise_changes_the_modes_and_agrees_with_brute(name):
    scene = perturb(SCENES[name], LARGE_NOISE, 0)
    rows = scene_rows(scene)
    got = _all_modes(scene)
    assert got != _unperturbed(name), "1e-2 noise should change the combinatorics"
    for cs, modes in got.items():
        brute = enumerate_ss_brute(rows.N, rows.T, cs, rows.k)
        assert modes == dict(zip(brute.signs, (int(r) for r in brute.ranks), strict=True)), cs


def test_large_noise_exercises_the_sliver_path(monkeypatch):
    # 1e-2 noise on repeated contacts opens slivers thinner than INTERIOR_MARGIN: the ray
    # sum does not certify them, the LP rescues some and drops the rest, as the oracle.
    calls = {"lp": 0, "dropped": 0}
    original = interior.realizing_point

    def counted(*args, **kwargs):
        v = original(*args, **kwargs)
        calls["lp"] += 1
        calls["dropped"] += v is None
        return v

    monkeypatch.setattr(interior, "realizing_point", counted)
    scene = perturb(SCENES["duplicates"], LARGE_NOISE, 0)
    rows = scene_rows(scene)
    for cs in enumerate_cs_brute(rows.N).signs:
        lat = ss_arrangement.enumerate_ss_arrangement(rows.N, rows.T, cs, rows.k)
        brute = enumerate_ss_brute(rows.N, rows.T, cs, rows.k)
        assert set(lat.signs) == set(brute.signs), cs
        _check_points(rows, cs, lat)
    assert calls["lp"] > calls["dropped"] > 0


@pytest.mark.parametrize("name", ["box_on_table_k3", "box_against_wall", "duplicates"])
def test_small_noise_needs_no_lp(name, monkeypatch):
    # Below the snapping tolerance every face is certified by its ray sum.
    def fail(*args, **kwargs):
        raise AssertionError("existence LP needed on a snapped scene")

    monkeypatch.setattr(interior, "realizing_point", fail)
    for eps in SMALL_NOISE:
        rows = scene_rows(perturb(SCENES[name], eps, 0))
        for cs in _unperturbed(name):
            ss_arrangement.enumerate_ss_arrangement(rows.N, rows.T, cs, rows.k)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENES))
def test_large_noise_every_scene_and_seed_agrees_with_brute(name):
    for seed in SEEDS:
        scene = perturb(SCENES[name], LARGE_NOISE, seed)
        rows = scene_rows(scene)
        for cs, modes in _all_modes(scene).items():
            brute = enumerate_ss_brute(rows.N, rows.T, cs, rows.k)
            assert modes == dict(zip(brute.signs, (int(r) for r in brute.ranks), strict=True)), cs


def test_load_scene_roundtrip_is_used_for_reference_cases():
    # The reference cases enter SCENES through scene_to_dict; their modes are the expected ones.
    for case in reference_cases():
        got = _unperturbed(case.name)
        assert {cs: sorted(m) for cs, m in got.items()} == {
            cs: sorted(ss) for cs, ss in case.expected["ss_modes"].items()
        }
        assert load_scene(case.path).n_contacts == case.expected["n_contacts"]
