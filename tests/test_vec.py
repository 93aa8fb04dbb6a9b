"""amp_gym.vec agrees with NumPy on random and special 3-vectors."""

import numpy as np
import pytest

from amp_gym.vec import cross3, norm3


@pytest.mark.parametrize("seed", range(200))
def test_cross3_and_norm3_match_numpy(seed):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(2, 3)) * 10.0 ** rng.integers(-8, 8)
    np.testing.assert_allclose(cross3(a, b), np.cross(a, b), rtol=1e-14, atol=0)
    assert norm3(a) == float(np.linalg.norm(a))  # bit for bit


def test_cross3_properties():
    e = np.eye(3)
    np.testing.assert_array_equal(cross3(e[0], e[1]), e[2])
    a = np.array([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(cross3(a, a), np.zeros(3))
    b = np.array([-4.0, 0.5, 2.0])
    np.testing.assert_array_equal(cross3(a, b), -cross3(b, a))
    assert cross3([1, 0, 0], [0, 1, 0]).dtype == np.float64
    assert norm3([3, 4, 0]) == 5.0
