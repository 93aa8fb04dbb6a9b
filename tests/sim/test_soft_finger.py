"""Fingertip spinning friction in PyBullet: the soft-finger γ of the world's hand contacts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from amp_gym.amp import contact_dynamics, solve_feasibility
from amp_gym.errors import InvalidOption
from amp_gym.scene import STANDARD_GRAVITY, Scene
from amp_gym.sim import (
    FingertipSpec,
    Layout,
    ObjectSpec,
    World,
    combined_spinning_friction,
)
from amp_gym.sim.bullet import dynamics_info
from amp_gym.sim.transforms import rotation_matrix

pytestmark = pytest.mark.sim

HALF = 0.05  # m: half size of the default box
SQUEEZE = 0.01  # m: how far past the face the fingertips are driven


def soft_world(spin: float, object_friction: float = 1.0) -> World:
    tips = tuple(FingertipSpec(spinning_friction=spin) for _ in range(2))
    return World(Layout(object=ObjectSpec(lateral_friction=object_friction), fingertips=tips))


def test_combined_spinning_friction_is_bullets_formula():
    assert combined_spinning_friction(0.5, 0.0, 0.8, 0.01) == pytest.approx(0.005)
    assert combined_spinning_friction(0.5, 0.02, 0.8, 0.01) == pytest.approx(0.021)
    assert combined_spinning_friction(10.0, 5.0, 10.0, 5.0) == 10.0  # Bullet's clip


def test_fingertip_spinning_friction_reaches_pybullet_and_the_hand_contacts():
    world = soft_world(0.004, object_friction=0.7)
    try:
        for i in range(2):
            body = world._body(f"fingertip{i}")
            assert dynamics_info(body, world._cid).spinning_friction == pytest.approx(0.004)
            assert world.spinning_friction(f"fingertip{i}") == pytest.approx(0.004)
            assert world.torsional_friction(i) == pytest.approx(0.004 * 0.7)
        assert world.spinning_friction("object") == 0.0
        placement = world.candidate_placements()[0]
        hands = world.placement_hand_contacts(placement)
        assert [h.torsional_friction for h in hands] == pytest.approx([0.0028] * len(hands))
        world.set_lateral_friction("fingertip0", 0.5)  # keeps the spinning friction
        assert world.spinning_friction("fingertip0") == pytest.approx(0.004)
        world.set_lateral_friction("object", 0.5)
        assert world.torsional_friction(0) == pytest.approx(0.002)
    finally:
        world.close()


def test_spinning_friction_is_checked():
    with pytest.raises(InvalidOption, match="fingertip.spinning_friction"):
        FingertipSpec(spinning_friction=-0.001)
    with pytest.raises(InvalidOption, match="fingertip.spinning_friction"):
        FingertipSpec(spinning_friction=float("nan"))


def pinch_and_lift(world: World, offset: float, lift: float = 0.05) -> tuple[Scene, float, float]:
    """Pinch the box across y, ``offset`` off its centre along x, and lift it.

    Returns:
        ``(scene when the lift starts, rise of the box (m), tilt of its z axis (deg))``.
    """
    start, _ = world.object_pose()
    axis = start + np.array([offset, 0.0, 0.0])
    reach = HALF + world.fingertip_radius(0)
    for i, side in enumerate((1.0, -1.0)):
        world.teleport_fingertip(i, axis + [0.0, side * (reach + 0.002), 0.0])
    n_squeeze, n_lift = 60, 180  # a few hundred physics steps
    grasp = None
    for k in range(n_squeeze + n_lift):
        if k == n_squeeze:
            grasp = world.scene()  # pinched, still on the table
        dz = lift * max(0, k + 1 - n_squeeze) / n_lift
        for i, side in enumerate((1.0, -1.0)):
            world.move_fingertip(i, axis + [0.0, side * (reach - SQUEEZE), dz])
        world.step(1)
    assert grasp is not None
    position, quaternion = world.object_pose()
    up_z = float(rotation_matrix(quaternion)[2, 2])
    return grasp, float(position[2] - start[2]), math.degrees(math.acos(min(1.0, up_z)))


@pytest.mark.parametrize(("factor", "upright"), [(0.0, False), (0.4, False), (2.0, True)])
def test_a_pinch_holds_an_off_centre_box_upright_iff_its_torsion_covers_gravity(factor, upright):
    """γ* = x m g / (2F) of Problem 7.1 is where the simulated pinch starts holding.

    The fingertips press with their force limit F (the drive saturates), so the torsion
    they can hold is ``2 γ F``; the box's weight ``x`` off the pinch axis needs ``x m g``.
    """
    offset = 0.02
    world = soft_world(0.0)
    limit = world.layout.fingertips[0].max_force
    mass = world.scene(()).mass
    world.close()
    gamma_star = offset * mass * STANDARD_GRAVITY / (2.0 * limit)
    world = soft_world(factor * gamma_star)  # object friction 1: γ = the spinning friction
    try:
        grasp, rise, tilt = pinch_and_lift(world, offset)
        assert world.fingertip_normal_force(0) == pytest.approx(limit, rel=0.05)
    finally:
        world.close()
    hands = grasp.hand_contacts
    assert len(hands) == 2
    assert [h.torsional_friction for h in hands] == pytest.approx([factor * gamma_star] * 2)
    # Problem 7.1 on the world's scene at the grasp: lifting (every table contact
    # separating) is feasible exactly when the simulated pinch holds the box upright
    lifting = solve_feasibility(contact_dynamics(grasp), "+" * grasp.n_contacts, "")
    assert lifting.feasible is upright
    if upright:
        assert tilt < 5.0 and rise > 0.04
    else:
        assert tilt > 45.0
