"""Bit sets as Python ints (amp_gym.bitsets)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from amp_gym.bitsets import bits, bits_rows, unbits


@settings(max_examples=50, deadline=None, derandomize=True)
@given(st.lists(st.lists(st.booleans(), min_size=13, max_size=13), min_size=1, max_size=5))
def test_round_trip_and_set_operations(rows):
    M = np.array(rows, dtype=bool)
    sets = bits_rows(M)
    assert sets == [bits(r) for r in M]
    np.testing.assert_array_equal(unbits(sets, M.shape[1]), M)
    for a, ra in zip(sets, M, strict=True):
        assert a.bit_count() == int(ra.sum())
        for b, rb in zip(sets, M, strict=True):
            assert (a & b == a) == bool(np.all(rb[ra]))  # subset


def test_empty_and_wide_sets():
    assert bits(np.zeros(0, dtype=bool)) == 0
    wide = np.zeros(200, dtype=bool)
    wide[[0, 64, 199]] = True
    assert bits(wide) == (1 << 0) | (1 << 64) | (1 << 199)
    np.testing.assert_array_equal(unbits([bits(wide)], 200)[0], wide)
