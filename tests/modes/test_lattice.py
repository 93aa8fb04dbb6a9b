"""The Lattice type: ordering, covers, closures, f-vector, Euler characteristic."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from amp_gym.modes import Lattice, covers_from_signs, sign_leq, sign_vector


def square_cone_lattice() -> Lattice:
    """Faces of the 2-D cone {x >= 0, y >= 0}: origin, two rays, the quadrant."""
    signs = ["00", "+0", "0+", "++"]
    ranks = [0, 1, 1, 2]
    pts = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], dtype=float)
    return Lattice(signs, ranks, pts)


def test_sorted_and_indexed():
    lat = square_cone_lattice()
    assert lat.signs == ("++", "+0", "0+", "00")
    assert lat.index("00") == 3 and "0+" in lat and "--" not in lat
    with pytest.raises(KeyError, match="no mode '--'"):
        lat.index("--")


def test_covers_minimal_maximal_closures():
    lat = square_cone_lattice()
    bottom, top = lat.index("00"), lat.index("++")
    assert lat.minimal() == [bottom] and lat.maximal() == [top]
    assert sorted(lat.signs[j] for j in lat.up[bottom]) == ["+0", "0+"]
    assert lat.below(top) == sorted([lat.index("00"), lat.index("+0"), lat.index("0+")])
    assert lat.above(bottom) == sorted([lat.index("++"), lat.index("+0"), lat.index("0+")])
    assert lat.f_vector() == {0: 1, 1: 2, 2: 1}
    assert lat.euler_characteristic() == 0  # pointed cone: Σ(-1)^dim = 0


def test_covers_from_signs_agrees_with_sign_leq_on_the_3_cube_arrangement():
    # coordinate arrangement in R^3: all 27 sign vectors, rank = number of non-zeros
    signs = ["".join(s) for s in itertools.product("+0-", repeat=3)]
    ranks = [sum(c != "0" for c in s) for s in signs]
    up = covers_from_signs(signs, ranks)
    for i, a in enumerate(signs):
        expected = {j for j, b in enumerate(signs) if ranks[j] == ranks[i] + 1 and sign_leq(a, b)}
        assert set(up[i]) == expected
    lat = Lattice(signs, ranks, np.zeros((27, 3)))
    assert lat.euler_characteristic() == -1  # complete arrangement in R^3: (-1)^3
    for i, j in itertools.product(range(27), repeat=2):
        assert (j in lat.below(i)) == (i != j and sign_leq(lat.signs[j], lat.signs[i]))


def test_map_points_keeps_structure():
    lat = square_cone_lattice()
    doubled = lat.map_points(lambda p: 2 * p)
    assert doubled.signs == lat.signs and doubled.up == lat.up
    np.testing.assert_allclose(doubled.interior_points, 2 * lat.interior_points)


def test_rejects_inconsistent_input():
    with pytest.raises(ValueError, match="duplicate sign vectors"):
        Lattice(["0", "0"], [0, 0], np.zeros((2, 1)))
    with pytest.raises(ValueError, match="expected n_modes of each"):
        Lattice(["0", "+"], [0], np.zeros((2, 1)))
    with pytest.raises(ValueError, match="goes from rank"):
        Lattice(["0", "+"], [0, 1], np.zeros((2, 1)), up=[[0], []])


def test_interior_points_are_read_only():
    lat = square_cone_lattice()
    with pytest.raises(ValueError):
        lat.interior_points[0, 0] = 5.0


def test_sign_helpers():
    A = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1e-9]])
    assert sign_vector(A, np.array([0.0, 1.0])) == "0+0"  # 1e-9 relative: below SIGN_TOL
    assert sign_vector(A, np.array([-1.0, 0.0])) == "-0-"
    assert sign_leq("0+0", "++-") and not sign_leq("+", "-") and sign_leq("", "")
    with pytest.raises(ValueError, match="different lengths"):
        sign_leq("0", "00")


@pytest.mark.parametrize("seed", range(5))
def test_sign_array_with_the_callers_products_and_norms_is_the_plain_test(seed):
    from amp_gym.modes.signs import sign_array

    rng = np.random.default_rng(seed)
    A = rng.normal(size=(9, 4))
    A[3] = 0.0
    v = rng.normal(size=4)
    A[5] = rng.normal(size=4)
    A[5] -= (A[5] @ v) / (v @ v) * v  # on the hyperplane: reads 0 within the tolerance
    expected = np.sign(A @ v)
    expected[[3, 5]] = 0
    plain = sign_array(A, v)
    given = sign_array(A, v, values=A @ v, norms=np.linalg.norm(A, axis=1))
    assert np.array_equal(plain, expected) and np.array_equal(given, plain)
    # the given products are the ones tested (not recomputed from A)
    assert np.array_equal(sign_array(A, v, values=-(A @ v)), -plain)


@pytest.mark.parametrize("seed", range(6))
def test_order_and_ranks_agree_with_the_closures_on_random_scenes(seed):
    from amp_gym.modes import enumerate_cs_modes

    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 6))
    normals = rng.normal(size=(n, 3))
    normals[:, 2] = np.abs(normals[:, 2]) + 0.3  # contacts below a body: a pointed cone
    points = rng.normal(size=(n, 3))
    N = np.hstack([normals, np.cross(points, normals)])
    lat = enumerate_cs_modes(N)
    for j in range(len(lat)):
        below = set(lat.below(j))
        for i in range(len(lat)):
            assert lat.leq(i, j) == (i == j or i in below), (lat.signs[i], lat.signs[j])
    ranks = sorted({r for r in lat.f_vector()})
    by_rank = [lat.elements_of_rank(r) for r in ranks]
    assert sorted(i for part in by_rank for i in part) == list(range(len(lat)))
    assert [len(part) for part in by_rank] == [lat.f_vector()[r] for r in ranks]
    assert lat.elements_of_rank(max(ranks) + 1) == []
