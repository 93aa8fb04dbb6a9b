"""Physics anyone can check by hand (the paper's Figs. 18-20), through both algorithms.

Conventions used in the derivations: the k = 2 pyramid of a contact has its generators
``n + μ d_m`` on the sector bisectors, at 45° between ``±t_x`` and ``±t_y``. Its
tangential forces per unit normal force therefore fill the *square* with vertices
``μ (±1, ±1)/√2`` in the (t_x, t_y) axes: the force along an axis is at most ``μ/√2`` per
newton of normal force (and independent of the force along the other axis), while along
a bisector (a diagonal) it is ``μ``. Sliding along a dividing line (ss ``+0``) leaves the
two generators beside the opposite ray: friction ``-μ/√2`` per newton along the motion,
exactly; sliding in an open sector leaves one generator: ``μ`` along the opposite diagonal.

The box is 1 × 1 × 1 m centred at the origin (mass 1 kg, g = 9.81 m/s², com at the
centre) on a table at z = -0.5, contacts at its four bottom corners, table ``t_x = +x``.
"""

from __future__ import annotations

import math

import pytest

from amp_gym.amp import generate_primitives
from tests.amp.helpers import G, box_scene, check_certificates, modes_of

ALGORITHMS = ["amp", "full"]
PRESS_PULL_X = "0000|+0+0+0+0"  # every corner sliding +x (along t_x), hand sticking
PRESS_PULL_DIAG = "0000|++++++++"  # every corner sliding in the (+x, +y) sector
PUSH_X = PRESS_PULL_X
LIFT = "++++|"


def feasible(scene, algorithm: str) -> set[str]:
    library = generate_primitives(scene, algorithm=algorithm, modes=modes_of(scene))
    check_certificates(library)
    return set(library.feasible_modes())


def top_finger(mu: float, max_force: float | None = None) -> dict:
    """A fingertip pressing down on the centre of the top face (normal -z into the box)."""
    hand = {"point": [0.0, 0.0, 0.5], "normal": [0, 0, -1], "mu": mu}
    if max_force is not None:
        hand["max_normal_force"] = max_force
    return hand


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_box_resting_on_a_table_only_sticks(algorithm):
    """No hand: the only feasible mode is all-contacting, all-sticking.

    Power argument: in equilibrium the total wrench is zero, so its power on any mode's
    twist is zero. Normal forces of contacting contacts do no work, sticking contacts do
    none, a loaded sliding contact does strictly negative work (its active generators
    point into the sector opposite the sliding velocity), and gravity does work
    ``m g · v_com``, which is 0 for planar sliding and < 0 when the box tips up (the
    centre of mass rises). So no sliding or tipping mode balances, and with a separating
    corner the remaining contacts cannot carry the moment of the weight about them.
    """
    assert feasible(box_scene(), algorithm) == {"0000|00000000"}


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize(
    ("mu_hand", "expected"), [(0.8, True), (0.55, True), (0.45, False), (0.3, False)]
)
def test_press_pull_needs_the_fingertip_to_grip_better_than_the_table(algorithm, mu_hand, expected):
    """Press-pull with a fingertip on top: feasible iff μ_hand > μ_table (= 0.5).

    Sliding +x, the four corners carry friction ``-(μ_t/√2)(m g + N_h)`` along x; the
    fingertip (normal -z, default ``t_x = -y``, so its square is also aligned with x, y)
    supplies at most ``(μ_h/√2) N_h``. Balance needs ``N_h (μ_h - μ_t) >= μ_t m g``:
    possible (for large enough N_h, unbounded here) iff μ_h > μ_t. The diagonal
    direction gives the same condition (``μ_h N_h >= μ_t (m g + N_h)``). The couple of
    the two horizontal forces (lever 1 m) is carried by shifting normal force between
    front and back corners: ``(μ_t/√2)(m g + N_h) <= 0.5 (m g + N_h)`` holds for μ_t = 0.5.
    """
    got = feasible(box_scene(mu=0.5, hands=[top_finger(mu_hand)]), algorithm)
    assert (PRESS_PULL_X in got) is expected
    assert (PRESS_PULL_DIAG in got) is expected


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_press_pull_threshold_on_the_pressing_force(algorithm):
    """With μ_h = 0.8 > μ_t = 0.5 press-pull needs ``N_h >= μ_t m g / (μ_h - μ_t)`` = 16.35 N.

    ``max_normal_force`` bounds the sum of the fingertip's generator weights, i.e. its
    normal force: 5 % above the threshold is feasible, 5 % below is not.
    """
    threshold = 0.5 * 1.0 * G / (0.8 - 0.5)
    above = feasible(box_scene(hands=[top_finger(0.8, 1.05 * threshold)]), algorithm)
    below = feasible(box_scene(hands=[top_finger(0.8, 0.95 * threshold)]), algorithm)
    assert PRESS_PULL_X in above and PRESS_PULL_X not in below


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("mu_hand", [0.0, 0.1, 0.3, 1.0])
def test_pushing_from_a_side_face_works_whatever_the_fingertip_mu(algorithm, mu_hand):
    """A fingertip on the -x face (normal +x) pushes the box along +x for any μ_hand >= 0.

    Its normal force alone balances the table friction: ``N_h = (μ_t/√2) m g`` = 3.47 N,
    and the couple ``0.5 m · N_h`` is far below the ``0.5 m · m g`` the corners can carry.
    """
    hand = {"point": [-0.5, 0.0, 0.0], "normal": [1, 0, 0], "mu": mu_hand}
    got = feasible(box_scene(hands=[hand]), algorithm)
    assert PUSH_X in got
    # ... while pulling away from the finger (-x) is not possible with a pushing contact
    assert "0000|-0-0-0-0" not in got


def squeeze(max_force: float, mu: float = 0.5, tangent: list[float] | None = None) -> list[dict]:
    """Two fingertips on the ±x faces at the height of the centre of mass."""
    hands = []
    for x, n in ((-0.5, [1, 0, 0]), (0.5, [-1, 0, 0])):
        hand = {"point": [x, 0.0, 0.0], "normal": n, "mu": mu, "max_normal_force": max_force}
        if tangent is not None:
            hand["tangent"] = tangent
        hands.append(hand)
    return hands


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_squeeze_lift_threshold_with_default_tangents(algorithm):
    """Lifting by squeezing: feasible iff ``√2 μ F >= m g``, i.e. F >= 13.87 N (μ = 0.5).

    Default tangents (DESIGN.md): for n = +x the least aligned axis is y (lowest index on
    the y/z tie), so ``t_x = n × e_y = +z`` (``t_y = -y``); for n = -x, ``t_x = -z``. The
    bisectors are at 45° from the vertical, so each pyramid carries at most ``μ/√2`` per
    newton of normal force vertically (two generators at ±45° from +z, y parts
    cancelling), and a normal force of at most F: total ``2 μ F/√2``. The normal forces
    cancel each other, the fingertips are level with the centre of mass (no moment).
    """
    threshold = G / (math.sqrt(2.0) * 0.5)
    assert LIFT in feasible(box_scene(hands=squeeze(1.02 * threshold)), algorithm)
    assert LIFT not in feasible(box_scene(hands=squeeze(0.98 * threshold)), algorithm)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_squeeze_lift_threshold_with_a_vertical_bisector(algorithm):
    """Tangents at 45° in the face plane put a bisector on +z: F >= m g / (2 μ) = 9.81 N.

    ``tangent = [0, 1, 1]`` gives ``t_x = (y + z)/√2``; for n = +x, ``t_y = (z - y)/√2``
    and the 45° bisector ``(t_x + t_y)/√2 = +z``; for n = -x the 315° bisector is +z.
    Each pyramid then lifts ``μ`` per newton, ``2 μ F`` in all. Between 9.81 N and
    13.87 N the same squeeze lifts or not depending only on the pyramid's orientation.
    """
    threshold = G / (2 * 0.5)
    assert LIFT in feasible(
        box_scene(hands=squeeze(1.02 * threshold, tangent=[0, 1, 1])), algorithm
    )
    assert LIFT not in feasible(
        box_scene(hands=squeeze(0.98 * threshold, tangent=[0, 1, 1])), algorithm
    )
    # 12 N: enough with the vertical bisector, not with the default tangents
    assert LIFT in feasible(box_scene(hands=squeeze(12.0, tangent=[0, 1, 1])), algorithm)
    assert LIFT not in feasible(box_scene(hands=squeeze(12.0)), algorithm)


# --------------------------------------------------------------------------- pivoting

PIVOT_CS = "00++"  # far (+x) bottom edge contacting, near (-x) edge lifting
PIVOT = "00++|0000"  # ... sticking on the far edge: a rotation about it


def tall_block(finger_height: float):
    """A 1 × 1 × 2 m block (z in [-1, 1]), μ = 0.5 everywhere, a fingertip on its -x face.

    ``finger_height`` is the fingertip's height H above the table (m).
    """
    hand = {"point": [-0.5, 0.0, -1.0 + finger_height], "normal": [1, 0, 0], "mu": 0.5}
    return box_scene(half=(0.5, 0.5, 1.0), mu=0.5, hands=[hand])


def pivot_threshold(width: float = 1.0, mu: float = 0.5) -> float:
    """Lowest fingertip height that can pivot the block about its far bottom edge.

    Moments about the far edge: ``H N_h + w f_z = (w/2) m g`` (finger normal force N_h at
    height H, its vertical friction f_z at lever w; the weight at lever w/2). Forces:
    edge friction ``N_h <= a N_e``, edge normal ``N_e = m g - f_z``, finger friction
    ``|f_z| <= a N_h``, with ``a = μ/√2`` (axis-aligned squares: table ``t_x = x``, finger
    ``t_x = z``). Taking ``f_z = a N_h`` (best) gives ``N_h = w m g / (2 (H + a w))`` and
    ``N_h (1 + a²) <= a m g``, i.e. ``H >= w (1 - a²) / (2 a)`` = 1.237 m for μ = 0.5.
    """
    a = mu / math.sqrt(2.0)
    return width * (1.0 - a * a) / (2.0 * a)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_pivoting_from_the_top_edge_but_not_from_a_quarter_height(algorithm):
    """Fig. 19: the fingertip at the top edge (H = 2 m) pivots the block about its far
    bottom edge; at a quarter of the height (H = 0.5 m) it cannot (threshold 1.237 m)."""
    top = generate_primitives(tall_block(2.0), algorithm=algorithm, modes=modes_of(tall_block(2.0)))
    low = generate_primitives(tall_block(0.5), algorithm=algorithm, modes=modes_of(tall_block(0.5)))
    assert PIVOT in top.feasible_modes()
    assert top.feasibility.cs[PIVOT_CS]
    assert PIVOT not in low.feasible_modes()
    assert not low.feasibility.cs[PIVOT_CS]  # no sliding variant either
    check_certificates(top)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_pivot_threshold_height(algorithm):
    """5 % above the derived threshold height pivots, 5 % below does not."""
    h = pivot_threshold()
    assert 1.23 < h < 1.24
    above = tall_block(1.05 * h)
    below = tall_block(0.95 * h)
    assert (
        PIVOT
        in generate_primitives(above, algorithm=algorithm, modes=modes_of(above)).feasible_modes()
    )
    assert (
        PIVOT
        not in generate_primitives(
            below, algorithm=algorithm, modes=modes_of(below)
        ).feasible_modes()
    )
