"""Lattice.above_sets / below_sets: the closures as bit sets, equal to above() / below()."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.bench.scenes import benchmark_scene
from amp_gym.bitsets import unbits
from amp_gym.modes import enumerate_modes


def _check_sets(lattice) -> None:
    n = len(lattice)
    above = unbits(list(lattice.above_sets), n)
    below = unbits(list(lattice.below_sets), n)
    for i in range(n):
        assert np.flatnonzero(above[i]).tolist() == lattice.above(i)
        assert np.flatnonzero(below[i]).tolist() == lattice.below(i)
        for j in range(n):  # the order itself: j above i iff i below j
            assert above[i, j] == below[j, i] == (i != j and lattice.leq(i, j))


@pytest.mark.parametrize("name", ["box_on_table", "cup_on_table_6"])
def test_closure_sets_equal_the_walked_closures_on_every_lattice(name):
    modes = enumerate_modes(benchmark_scene(name))
    _check_sets(modes.cs)
    sizes = []
    for lattice in modes.ss.values():
        _check_sets(lattice)
        sizes.append(len(lattice))
    assert max(sizes) > 10  # lattices with a real order, not only chains


def test_closure_sets_are_built_once():
    modes = enumerate_modes(benchmark_scene("box_on_table"))
    assert modes.cs.above_sets is modes.cs.above_sets
    assert modes.cs.below_sets is modes.cs.below_sets
