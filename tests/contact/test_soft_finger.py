"""Soft-finger generators: point fingers unchanged, the exact linearised soft-finger cone."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import nnls

from amp_gym.contact import (
    friction_generators,
    hand_generator_count,
    stacked_friction_generators,
    stacked_hand_generators,
)
from amp_gym.scene import HandContact, scene_from_dict

unit3 = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1)


def hand(point, normal, gamma=0.0, mu=0.6) -> HandContact:
    data = {"point": list(point), "normal": list(normal), "mu": mu, "torsional_friction": gamma}
    scene = scene_from_dict({"dim": 3, "contacts": [], "hand_contacts": [data]})
    return scene.hand_contacts[0]


@pytest.mark.parametrize("k", [2, 3, 4])
def test_point_fingers_get_the_friction_generators_bit_for_bit(k):
    hands = [hand([0.1, 0.2, 0.3], [0, -1, 0.2]), hand([0, -0.2, 0.1], [0.3, 1, 0])]
    got = stacked_hand_generators(hands, k, 0.7)
    assert got.tobytes() == stacked_friction_generators(hands, k, 0.7).tobytes()
    assert [hand_generator_count(h, k) for h in hands] == [2 * k, 2 * k]


@pytest.mark.parametrize("k", [2, 3])
def test_a_soft_finger_has_each_generator_twice_with_opposite_torsion(k):
    L, gamma = 0.8, 0.01
    point, soft = hand([0.1, 0.2, 0.3], [0, 0, -1]), hand([0.3, -0.1, 0.0], [1, 1, 0], gamma)
    rows = stacked_hand_generators([point, soft], k, L)
    g = 2 * k
    assert hand_generator_count(soft, k) == 4 * k and rows.shape == (g + 4 * k, 6)
    assert rows[:g].tobytes() == friction_generators(point, k, L).tobytes()
    base = friction_generators(soft, k, L)
    torque = gamma / L * soft.normal
    for m in range(g):
        for row, sign in ((rows[g + 2 * m], 1.0), (rows[g + 2 * m + 1], -1.0)):
            np.testing.assert_array_equal(row[:3], base[m, :3])  # the force of f_m
            np.testing.assert_allclose(row[3:], base[m, 3:] + sign * torque, atol=1e-15)
    # every column still has unit normal component: the normal force is Σλ
    np.testing.assert_allclose(rows[g:, :3] @ soft.normal, 1.0)


def _in_cone(columns: np.ndarray, wrench: np.ndarray) -> float:
    """Residual of the best non-negative combination of ``columns`` (rows) for ``wrench``."""
    return float(nnls(columns.T, wrench)[1])


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    normal=unit3,
    point=st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3),
    gamma=st.floats(0.001, 0.05),
    weights=st.lists(st.floats(0, 1), min_size=4, max_size=4),
    s=st.floats(-1, 1),
)
def test_the_generators_span_exactly_the_linearised_soft_finger_cone(
    normal, point, gamma, weights, s
):
    """``(f, τ)`` with ``f`` in the friction pyramid is in the cone iff ``|τ| <= γ f_n``."""
    k = 2
    h = hand(point, normal, gamma)
    rows = stacked_hand_generators([h], k, 1.0)
    pyramid = friction_generators(h, k, 1.0)
    c = np.array(weights) + 0.05
    f = c @ pyramid[:, :3]
    f_n = float(f @ h.normal)
    assert f_n == pytest.approx(c.sum())
    p = np.asarray(h.point)

    def wrench(tau: float) -> np.ndarray:
        return np.concatenate([f, np.cross(p, f) + tau * h.normal])

    scale = float(np.linalg.norm(wrench(gamma * f_n)))
    assert _in_cone(rows, wrench(s * gamma * f_n)) <= 1e-9 * scale
    for sign in (1.0, -1.0):
        assert _in_cone(rows, wrench(sign * 1.02 * gamma * f_n)) > 1e-4 * gamma * f_n
    # the point finger resists no torsion at all
    assert _in_cone(pyramid, wrench(0.5 * gamma * f_n)) > 1e-4 * gamma * f_n
