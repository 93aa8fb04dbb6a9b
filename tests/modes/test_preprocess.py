"""Alg. 6 preprocessing: column space, zero rows, parallel merge, sign map back."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from amp_gym.modes import lift_affine, null_space, preprocess_rows, row_space, sign_vector


def test_merges_parallel_and_drops_zero_rows_keeping_the_map():
    A = np.array([[1.0, 0, 0], [2.0, 0, 0], [0, 0, 0], [-3.0, 0, 0], [0, 1.0, 1.0]])
    red = preprocess_rows(A)  # all two-sided: anti-parallel rows merge with sign -1
    assert red.rows.shape == (2, 2) and red.dim == 2
    assert list(red.row_map) == [0, 0, -1, 0, 1]
    assert list(red.row_sign) == [1, 1, 0, -1, 1]
    np.testing.assert_allclose(np.linalg.norm(red.rows, axis=1), 1.0)


def test_antiparallel_halfspaces_stay_distinct():
    A = np.array([[1.0, 0], [-1.0, 0], [0, 1.0]])
    red = preprocess_rows(A, one_sided=np.array([True, True, True]))
    assert red.rows.shape[0] == 3 and red.one_sided.all()


def test_two_sided_row_merging_into_halfspace_from_its_negative_side_flips_it():
    A = np.array([[1.0, 0], [-1.0, 0]])
    red = preprocess_rows(A, one_sided=np.array([False, True]))
    assert red.rows.shape[0] == 1 and red.one_sided[0]
    np.testing.assert_allclose(red.lift(red.rows[0]), [-1.0, 0])  # the halfspace's direction
    assert list(red.row_sign) == [-1, 1]


def test_snaps_rows_within_rank_tolerance():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(5, 2)) @ rng.normal(size=(2, 6))
    noisy = A + 1e-9 * rng.normal(size=A.shape)
    assert row_space(noisy).shape == (6, 2)
    assert null_space(noisy).shape == (6, 4)
    assert preprocess_rows(noisy).dim == 2


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(1, 6), st.integers(1, 6), st.integers(0, 2**31 - 1))
def test_signs_map_back_through_the_reduction(m, d, seed):
    rng = np.random.default_rng(seed)
    base = rng.normal(size=(m, d))
    # duplicate / negate / zero some rows
    A = np.vstack([base, 2.0 * base[:1], -base[-1:], np.zeros((1, d))])
    red = preprocess_rows(A)
    x = rng.normal(size=red.dim)
    v = red.lift(x)
    assert red.original_signs(sign_vector(red.rows, x)) == sign_vector(A, v)
    # the basis spans the row space: A = (A basis) basis^T
    np.testing.assert_allclose(A @ red.basis @ red.basis.T, A, atol=1e-9)


def test_lift_affine():
    A = np.array([[1.0, 2.0]])
    lifted = lift_affine(A, np.array([3.0]))
    x = np.array([1.0, 1.0])
    assert lifted @ np.append(x, 1.0) == pytest.approx(A @ x - 3.0)
    with pytest.raises(ValueError, match="z: shape"):
        lift_affine(A, np.zeros(2))


def test_rows_after_a_flip_compare_against_the_flipped_direction():
    A = np.array([[1.0, 0], [-1.0, 0], [-2.0, 0], [3.0, 0]])
    red = preprocess_rows(A, one_sided=np.array([False, True, False, False]))
    assert red.rows.shape[0] == 1 and red.one_sided[0]
    np.testing.assert_allclose(red.lift(red.rows[0]), [-1.0, 0])
    assert list(red.row_sign) == [-1, 1, 1, -1]


def test_row_scale_decides_zero_rows_after_a_projection():
    # A wall contact's tangent row equals the floor's normal row: on Null(N_c) of the
    # floor every row of H is projection noise (~1e-17), and relative to the largest
    # projected row (noise too) that noise looked like real rows.
    floor = np.array([[0.0, 0.0, 1.0, 0.5, -0.5, 0.0], [0.0, 0.0, 1.0, -0.5, 0.5, 0.0]])
    rng = np.random.default_rng(0)
    H = rng.normal(size=(4, 2)) @ floor  # every row in the row space of N_c
    B = null_space(floor)
    HB = H @ B
    assert np.max(np.linalg.norm(HB, axis=1)) < 1e-12
    noise = preprocess_rows(HB)
    assert np.all(noise.row_map >= 0)  # without the row scale: noise taken for rows
    red = preprocess_rows(HB, row_scale=np.linalg.norm(H, axis=1))
    assert red.dim == 0 and red.rows.shape[0] == 0
    assert list(red.row_map) == [-1] * 4 and list(red.row_sign) == [0] * 4
    assert red.original_signs("") == "0000"


def test_row_scale_keeps_rows_that_survive_the_projection():
    floor = np.array([[0.0, 0.0, 1.0, 0.5, -0.5, 0.0]])
    B = null_space(floor)
    H = np.vstack([floor * 3.0, [[1.0, 0, 0, 0, 0, 0]], floor + 1e-3 * np.eye(6)[0]])
    red = preprocess_rows(H @ B, row_scale=np.linalg.norm(H, axis=1))
    assert list(red.row_map) == [-1, 0, 0]  # the last one is 1e-3 of e_0 on Null(N_c)
    assert list(red.row_sign) == [0, 1, 1]
    # RANK_TOL relative to each row's own norm: 1e-7 of its length is a zero row
    tiny = floor + 1e-7 * np.eye(6)[0]
    assert preprocess_rows(tiny @ B, row_scale=np.linalg.norm(tiny, axis=1)).row_map[0] == -1
