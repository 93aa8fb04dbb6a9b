"""Modes whose velocity set is a linear subspace: their basis and the twist they rank by."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from amp_gym.amp import (
    generate_primitives,
    is_subspace_mode,
    ranking_twists,
    velocity_score,
    velocity_subspace,
)
from amp_gym.contact import scene_rows
from amp_gym.errors import DegenerateGeometryError
from amp_gym.scene import scene_from_dict

G = 9.81
TILT = math.radians(15.0)  # rad: the block leans onto its -x bottom edge
HALF = (0.025, 0.04, 0.05)  # m: the block's half extents
EDGE = np.array([-HALF[0], 0.0, -HALF[2]])  # a point of the pivot edge (object frame)
UP = np.array([math.sin(TILT), 0.0, math.cos(TILT)])  # the table normal, object frame


def _tilted_block():
    """A block tilted by 15 deg about its -x bottom edge, object frame: 2 edge contacts.

    A fingertip presses on the +x face high up; gravity points along -UP.
    """
    hx, hy, hz = HALF
    return scene_from_dict(
        {
            "name": "tilted block",
            "dim": 3,
            "contacts": [
                {"point": [-hx, y, -hz], "normal": UP.tolist(), "mu": 0.8} for y in (hy, -hy)
            ],
            "hand_contacts": [{"point": [hx, 0.0, 0.03], "normal": [-1, 0, 0], "mu": 0.8}],
            "mass": 0.3,
            "gravity": (-G * UP).tolist(),
        }
    )


def _pivot(rate):
    """Rotation about the pivot edge (object y axis through EDGE): [v, w], physical."""
    w = np.array([0.0, rate, 0.0])
    return np.concatenate([-np.cross(w, EDGE), w])


def _scaled(v, L):
    out = np.array(v, dtype=float)
    out[3:] *= L
    return out


def test_tilted_block_edge_mode_is_a_line_of_rotations_ranked_by_the_projection():
    scene = _tilted_block()
    lib = generate_primitives(scene)
    p = lib.primitive("00|0000")
    assert p.feasible  # the fingertip holds the block on its edge
    assert p.subspace is not None and p.subspace.shape == (6, 1)
    assert p.rank == 1  # the lattice agrees: one degree of freedom
    np.testing.assert_allclose(p.certificate, 0.0, atol=1e-12)  # the certificate is zero
    L = scene.length_scale
    # the basis is the scaled rotation about the edge
    axis = _scaled(_pivot(1.0), L)
    assert abs(float(p.subspace[:, 0] @ axis)) == pytest.approx(np.linalg.norm(axis))
    # the pivot ranks with cosine 1 (score = its whole size), either direction
    for rate in (0.5, -0.5):
        desired = _pivot(rate)
        size = float(np.linalg.norm(_scaled(desired, L)))
        assert velocity_score(p, desired, scene) == pytest.approx(size)
    # a slide along the edge has no component in V: 0, as with the zero certificate
    slide = np.array([0.0, 0.02, 0.0, 0.0, 0.0, 0.0])
    assert velocity_score(p, slide, scene) == 0.0
    assert lib.rank_by_velocity(_pivot(-0.5))[0].mode == "00|0000"
    # a sliding mode still ranks by its certificate (unchanged rule)
    for q in lib.primitives:
        if q.subspace is None:
            c = _scaled(q.certificate, L)
            d = _scaled(_pivot(-0.5), L)
            assert velocity_score(q, _pivot(-0.5), scene) == pytest.approx(
                c @ d / np.linalg.norm(c)
            )


def test_three_non_collinear_sticking_contacts_leave_no_motion():
    scene = scene_from_dict(
        {
            "dim": 3,
            "contacts": [
                {"point": p, "normal": [0, 0, 1], "mu": 0.8}
                for p in ([0.05, 0.0, -0.05], [-0.05, 0.04, -0.05], [-0.05, -0.04, -0.05])
            ],
            "hand_contacts": [{"point": [0.0, 0.0, 0.05], "normal": [0, 0, -1], "mu": 0.8}],
        }
    )
    lib = generate_primitives(scene)
    p = lib.primitive("000|000000")
    assert p.feasible and p.subspace is not None and p.subspace.shape == (6, 0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        d = rng.normal(size=6)
        assert velocity_score(p, d, scene) == 0.0
        np.testing.assert_array_equal(ranking_twists(np.zeros((1, 6)), [p.subspace], d), 0.0)


def test_only_all_sticking_modes_are_subspace_modes():
    assert is_subspace_mode("00", "0000") and is_subspace_mode("", "")
    assert not is_subspace_mode("0+", "00") and not is_subspace_mode("00", "00-0")
    rows = scene_rows(_tilted_block())
    with pytest.raises(DegenerateGeometryError, match="contacting and sticking"):
        velocity_subspace(rows, "00", "+000")
    with pytest.raises(DegenerateGeometryError, match="2 contacts"):
        velocity_subspace(rows, "000", "000000")


def _random_scene(rng, dim, n):
    d = 3 if dim == 3 else 2
    contacts = []
    for _ in range(n):
        normal = rng.normal(size=d)
        contacts.append(
            {"point": (0.1 * rng.normal(size=d)).tolist(), "normal": normal.tolist(), "mu": 0.5}
        )
    return scene_from_dict({"dim": dim, "contacts": contacts})


@pytest.mark.parametrize("seed", range(12))
def test_random_subspace_modes_rank_by_the_best_aligned_twist_of_v(seed):
    """Property: the ranked twist lies in V and maximizes the cosine over V (brute sample)."""
    rng = np.random.default_rng(seed)
    dim = 3 if seed % 2 else 2  # with n below: every (dim, n) pair in 6 seeds
    n = 1 + seed % 3
    scene = _random_scene(rng, dim, n)
    rows = scene_rows(scene)
    cs, ss = "0" * n, "0" * (rows.k * n)
    B = velocity_subspace(rows, cs, ss)
    A = np.vstack([rows.N, rows.T])
    # the oracle: V from scipy's SVD null space of the unnormalized rows
    V = scipy.linalg.null_space(A)
    assert B.shape == V.shape
    np.testing.assert_allclose(B.T @ B, np.eye(B.shape[1]), atol=1e-10)
    np.testing.assert_allclose(A @ B, 0.0, atol=1e-10)
    desired = rng.normal(size=(5, rows.d))
    U = ranking_twists(rng.normal(size=(1, rows.d)), [B], desired)[0]  # certificate unused
    samples = rng.normal(size=(4000, V.shape[1])) @ V.T  # brute sample of V
    for d, u in zip(desired, U, strict=True):
        cos = float(u @ d) / np.linalg.norm(d)
        if V.shape[1] == 0:
            np.testing.assert_array_equal(u, 0.0)
            continue
        assert np.linalg.norm(u) == pytest.approx(1.0)
        np.testing.assert_allclose(rows.N @ u, 0.0, atol=1e-10)  # N_c v = 0
        np.testing.assert_allclose(rows.T @ u, 0.0, atol=1e-10)  # T_c v = 0
        brute = samples @ d / (np.linalg.norm(samples, axis=1) * np.linalg.norm(d))
        assert cos >= float(brute.max()) - 1e-12
        assert cos == pytest.approx(np.linalg.norm(V.T @ d) / np.linalg.norm(d))
        assert float(brute.max()) > cos - 0.02  # the sample comes close: cos is the max


def test_cone_modes_keep_their_unit_certificate_for_every_motion():
    C = np.array([[2.0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0]])
    D = np.eye(6)[:3]
    U = ranking_twists(C, [None, None], D)
    assert U.shape == (2, 3, 6)
    np.testing.assert_allclose(U[0], np.tile([1.0, 0, 0, 0, 0, 0], (3, 1)))
    np.testing.assert_array_equal(U[1], 0.0)
    assert ranking_twists(np.zeros((0, 6)), [], D).shape == (0, 3, 6)  # an empty library
