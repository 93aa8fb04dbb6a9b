"""Rows given directly that are noise relative to the matrix's scale are zero rows (Alg. 6).

The case: a multi-body box-on-box row matrix (12-D twists ``[v_1, v_2]``; box 1 on the
table, box 2 on box 1, four corner contacts each) plus two contacts whose rows are GJK
noise: normal rows of norm 3.1e-14 that are exact negatives of each other, tangent rows of
norm ~3e-14. Every count must be the one without the noise contacts (the noise contacts
always contacting, their tangent rows always '0').
"""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.modes import enumerate_cs_modes, enumerate_ss_modes, zero_noise_rows

K = 2


def _wrench(p, u):
    return np.hstack([u, np.cross(p, u)])


def _box_on_box(noise: bool) -> tuple[np.ndarray, np.ndarray]:
    """N, shape (n, 12), and T, shape (2 n, 12), contact-major (n = 8, or 10 with noise)."""
    ex, ey, ez = np.eye(3)
    zero = np.zeros(6)
    N, T = [], []
    for sx in (-1, 1):
        for sy in (-1, 1):  # box 1's bottom corners on the table
            p = np.array([0.5 * sx, 0.5 * sy, 0.0])
            N.append(np.hstack([_wrench(p, ez), zero]))
            T += [np.hstack([_wrench(p, ex), zero]), np.hstack([_wrench(p, ey), zero])]
    for sx in (-1, 1):
        for sy in (-1, 1):  # box 2's bottom corners on box 1: rows of J_2 - J_1
            p = np.array([0.3 * sx, 0.3 * sy, 1.0])
            for rows, u in ((N, ez), (T, ex), (T, ey)):
                rows.append(np.hstack([-_wrench(p, u), _wrench(p, u)]))
    N, T = np.array(N), np.array(T)
    if noise:
        rng = np.random.default_rng(0)
        u = rng.normal(size=12)
        u *= 3.1e-14 / np.linalg.norm(u)
        N = np.vstack([N, u, -u])
        T = np.vstack([T, 3e-14 * rng.normal(size=(2 * K, 12)) / np.sqrt(12)])
    return N, T


def test_zero_noise_rows_zeroes_exactly_the_rows_below_the_relative_scale():
    rng = np.random.default_rng(3)
    for _ in range(20):
        scale = 10.0 ** rng.uniform(-6, 6)  # the rule is relative: any overall scale
        A = scale * rng.normal(size=(6, 4))
        A[2] *= 1e-13  # noise relative to the others
        A[4] *= 1e-6  # small but not noise
        out = zero_noise_rows(A)
        np.testing.assert_array_equal(out[2], 0.0)
        np.testing.assert_array_equal(np.delete(out, 2, axis=0), np.delete(A, 2, axis=0))
    clean = rng.normal(size=(3, 4))
    assert zero_noise_rows(clean) is not None
    np.testing.assert_array_equal(zero_noise_rows(clean), clean)


def test_noisy_box_on_box_cs_modes_are_those_without_the_noise():
    N_clean, _ = _box_on_box(noise=False)
    N, _ = _box_on_box(noise=True)
    clean = enumerate_cs_modes(N_clean)
    hull = enumerate_cs_modes(N, method="hull")
    brute = enumerate_cs_modes(N, method="brute")
    assert len(clean) == 100  # 10 x 10: the two boxes' box-on-table lattices
    assert sorted(hull.signs) == sorted(brute.signs) == sorted(s + "00" for s in clean.signs)
    rank = dict(zip(hull.signs, hull.ranks, strict=True))
    assert rank == dict(zip(brute.signs, brute.ranks, strict=True))
    assert rank == {s + "00": r for s, r in zip(clean.signs, clean.ranks, strict=True)}


@pytest.mark.parametrize("method", ["arrangement", "zonotope"])
def test_noisy_box_on_box_all_contact_mode_has_the_product_count(method):
    """All contacting: 51 x 51 ss-modes (each box slides planar, as box-on-table's 51)."""
    N_clean, T_clean = _box_on_box(noise=False)
    N, T = _box_on_box(noise=True)
    single = enumerate_ss_modes(N_clean[:4, :6], T_clean[:8, :6], "0000", K, method="brute")
    assert len(single) == 51
    clean = enumerate_ss_modes(N_clean, T_clean, "0" * 8, K, method=method)
    noisy = enumerate_ss_modes(N, T, "0" * 10, K, method=method)
    assert len(clean) == len(noisy) == 51 * 51
    assert sorted(noisy.signs) == sorted(s + "0000" for s in clean.signs)


@pytest.mark.parametrize("cs_mode", ["0000++++00", "++++000000"])
def test_noisy_box_on_box_ss_counts_equal_brute_force(cs_mode):
    N, T = _box_on_box(noise=True)
    brute = enumerate_ss_modes(N, T, cs_mode, K, method="brute")
    for method in ("arrangement", "zonotope"):
        lattice = enumerate_ss_modes(N, T, cs_mode, K, method=method)
        assert sorted(lattice.signs) == sorted(brute.signs), method
