"""World: contacts read from PyBullet, independence, states, fingertips, errors, divergence."""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import numpy as np
import pytest

import amp_gym.sim
from amp_gym.errors import InvalidOption, SimulationError
from amp_gym.sim import BoxSpec, FingertipSpec, Layout, ObjectSpec, TableSpec, World
from amp_gym.sim.transforms import yaw_quaternion

BOX_CORNERS = np.array([[sx, sy, -0.05] for sx in (-0.05, 0.05) for sy in (-0.05, 0.05)])


@pytest.fixture
def world():
    w = World()
    yield w
    w.close()


def _placement(world: World, name: str):
    return {p.name: p for p in world.candidate_placements()}[name]


def _sorted_rows(a: np.ndarray) -> np.ndarray:
    return a[np.lexsort(a.T[::-1])]


def _push(world: World, placement: str, direction, distance: float, speed: float = 0.1):
    """Drive fingertip 0 from 5 mm off the placement along ``direction`` (world)."""
    start = world.placement_targets(_placement(world, placement), standoff=0.005)[0]
    world.teleport_fingertip(0, start)
    direction = np.asarray(direction, dtype=float)
    n_steps = int(round(distance / (speed * world.timestep)))
    for k in range(1, n_steps + 1):
        world.move_fingertip(0, start + direction * speed * world.timestep * k)
        world.step(1)


@pytest.mark.sim
def test_box_resting_on_table_gives_its_four_bottom_corners(world):
    world.step(240)
    contacts = world.environment_contacts()
    assert len(contacts) == 4
    points = np.array([c.point for c in contacts])
    normals = np.array([c.normal for c in contacts])
    np.testing.assert_allclose(_sorted_rows(points), BOX_CORNERS, atol=1e-3)
    np.testing.assert_allclose(normals, np.tile([0.0, 0.0, 1.0], (4, 1)), atol=1e-3)
    assert {c.body for c in contacts} == {"table"}
    assert all(c.mu == pytest.approx(0.5) for c in contacts)  # 1.0 (object) * 0.5 (table)

    scene = world.scene()
    assert scene.n_contacts == 4
    assert scene.dim == 3 and scene.k == 2 and scene.hand_contacts == ()
    assert scene.mass == pytest.approx(0.5)
    np.testing.assert_allclose(scene.com, 0.0, atol=1e-12)
    np.testing.assert_allclose(scene.gravity, [0.0, 0.0, -9.81], atol=1e-2)


@pytest.mark.sim
def test_box_on_table_read_from_pybullet_has_the_box_on_table_modes(world):
    """Same counts as tests/data/cases/box_on_table_rotated (n_cs = 10, n_ss_total = 196)."""
    from amp_gym.modes import enumerate_modes

    world.step(240)
    modes = enumerate_modes(world.scene(), cs_method="brute", ss_method="brute")
    assert len(modes.cs.signs) == 10
    assert sum(len(lattice.signs) for lattice in modes.ss.values()) == 196


@pytest.mark.sim
def test_contacts_are_in_the_object_frame_and_stable_step_to_step():
    with World(Layout(object_xy=(0.1, -0.05), object_yaw=0.7)) as world:
        previous = None
        for _ in range(5):
            world.step(37)
            points = np.array([c.point for c in world.environment_contacts()])
            np.testing.assert_allclose(_sorted_rows(points), BOX_CORNERS, atol=1e-3)
            if previous is not None:  # same order every step (mode strings follow it)
                np.testing.assert_allclose(points, previous, atol=1e-3)
            previous = points


@pytest.mark.sim
def test_two_worlds_in_one_process_are_independent():
    def trajectory(world: World, n: int = 120) -> list[np.ndarray]:
        out = []
        for _ in range(n):
            world.step(1)
            out.append(world.object_pose()[0])
        return out

    tilt = np.array([math.sin(0.1), 0.0, 0.0, math.cos(0.1)])  # dropped slightly tilted
    with World() as alone:
        alone.set_object_pose([0.0, 0.0, 0.08], tilt)
        reference = trajectory(alone)

    a = World()
    b = World(Layout(object=ObjectSpec("book", mass=2.0), table=TableSpec(lateral_friction=0.1)))
    try:
        assert a._cid != b._cid
        a.set_object_pose([0.0, 0.0, 0.08], tilt)
        b.set_object_pose([0.0, 0.0, 0.3], yaw_quaternion(0.3))
        b.move_fingertip(1, [0.2, 0.2, 0.2])
        ours = []
        for _ in range(120):  # interleaved with the other world
            b.step(1)
            a.step(1)
            ours.append(a.object_pose()[0])
        np.testing.assert_array_equal(np.array(ours), np.array(reference))
        assert b.object_pose()[0][2] < 0.1  # b did its own thing (fell onto its table)
        b.close()
        a.step(10)  # closing one world leaves the other running
    finally:
        a.close()
        b.close()


@pytest.mark.sim
def test_save_restore_reproduces_the_pose_after_stepping(world):
    world.step(10)
    start = world.placement_targets(_placement(world, "face-x"), standoff=0.005)[0]
    world.teleport_fingertip(0, start)
    world.move_fingertip(0, start + [0.02, 0.0, 0.0])
    state = world.save_state()
    world.step(120)
    pose, t = world.object_pose(), world.time
    assert pose[0][0] > 0.005  # the push moved the box

    world.move_fingertip(0, start + [-0.1, 0.0, 0.3])  # a target the restore must undo
    world.step(30)
    world.restore_state(state)
    np.testing.assert_allclose(world.fingertip_target(0), start + [0.02, 0.0, 0.0])
    world.step(120)
    np.testing.assert_allclose(world.object_pose()[0], pose[0], atol=1e-9)
    np.testing.assert_allclose(world.object_pose()[1], pose[1], atol=1e-9)
    assert world.time == pytest.approx(t)

    world.remove_state(state)
    with pytest.raises(InvalidOption, match="state_id"):
        world.restore_state(state)


@pytest.mark.sim
def test_reset_context_returns_to_the_loaded_state(world):
    initial = world.object_pose()
    world.set_object_pose([0.2, 0.1, 0.3], yaw_quaternion(1.0))
    world.step(50)
    with world.reset_context() as w:
        np.testing.assert_allclose(w.object_pose()[0], initial[0], atol=1e-12)
        assert w.time == 0.0
        w.set_object_pose([0.1, 0.0, 0.05], yaw_quaternion(0.2))
    np.testing.assert_allclose(world.object_pose()[0], [0.1, 0.0, 0.05], atol=1e-12)


@pytest.mark.sim
def test_fingertip_pushed_into_the_side_of_a_box_moves_it_that_way(world):
    world.step(30)
    x0 = world.object_pose()[0]
    _push(world, "face-x", [1.0, 0.0, 0.0], distance=0.06)
    moved = world.object_pose()[0] - x0
    assert moved[0] > 0.03
    assert abs(moved[1]) < 3e-3 and abs(moved[2]) < 1e-3
    # Quasi-static sliding: the push balances table friction, mu m g = 0.5 * 0.5 * 9.81.
    assert world.fingertip_normal_force(0) == pytest.approx(0.5 * 0.5 * 9.81, rel=0.2)
    force = world.fingertip_contact_force(0)
    assert force[0] == pytest.approx(world.fingertip_normal_force(0), rel=0.05)
    contact = world.fingertip_contact(0)
    assert contact is not None
    np.testing.assert_allclose(contact.point, [-0.05, 0.0, 0.0], atol=2e-3)
    np.testing.assert_allclose(contact.normal, [1.0, 0.0, 0.0], atol=1e-2)  # into the box
    assert contact.mu == pytest.approx(0.8) and contact.max_normal_force == 20.0
    assert world.scene().hand_contacts[0].point == pytest.approx(contact.point)


@pytest.mark.sim
def test_fingertip_friction_force_on_the_object_points_along_the_drag():
    layout = Layout(
        object=ObjectSpec(mass=2.0),
        table=TableSpec(lateral_friction=5.0),  # the box cannot slide: the finger does
        fingertips=(FingertipSpec(lateral_friction=0.3, max_force=5.0), FingertipSpec()),
    )
    with World(layout) as world:
        top = world.placement_targets(_placement(world, "face+z"))[0]
        world.teleport_fingertip(0, top + [0.0, 0.0, 0.001])
        world.move_fingertip(0, top - [0.0, 0.0, 0.01])  # press with the 5 N limit
        world.step(60)
        for k in range(60):
            world.move_fingertip(0, top + [0.0005 * k, 0.0, -0.01])
            world.step(1)
        force = world.fingertip_contact_force(0)
        normal = world.fingertip_normal_force(0)
        assert force[2] == pytest.approx(-normal, rel=1e-3)  # pressing down on the top
        assert force[0] == pytest.approx(0.3 * normal, rel=0.05)  # kinetic friction, +x


@pytest.mark.sim
def test_fingertips_park_move_and_keep_their_own_friction():
    tips = (FingertipSpec(lateral_friction=0.2), FingertipSpec(lateral_friction=1.5, radius=0.015))
    with World(Layout(fingertips=tips)) as world:
        assert world.n_fingertips == 2
        assert world.lateral_friction("fingertip0") == pytest.approx(0.2)
        assert world.lateral_friction("fingertip1") == pytest.approx(1.5)
        assert world.fingertip_radius(1) == 0.015
        parked = [world.fingertip_position(i) for i in range(2)]
        assert all(p[2] > 0.5 for p in parked)
        world.move_fingertip(1, parked[1] + [0.05, 0.0, -0.05])
        world.step(120)
        np.testing.assert_allclose(
            world.fingertip_position(1), parked[1] + [0.05, 0, -0.05], atol=1e-3
        )
        np.testing.assert_allclose(world.fingertip_position(0), parked[0], atol=1e-4)
        world.set_lateral_friction("fingertip0", 0.9)
        assert world.lateral_friction("fingertip0") == pytest.approx(0.9)
        world.park_fingertips()
        np.testing.assert_allclose(world.fingertip_position(1), parked[1], atol=1e-12)


@pytest.mark.sim
def test_book_overhanging_the_table_edge_touches_only_over_the_table():
    with World(Layout(object=ObjectSpec("book"), object_xy=(0.35, 0.0))) as world:
        world.step(60)
        points = np.array([c.point for c in world.environment_contacts()])
        # Table edge at world x = 0.4, i.e. object x = 0.05; the book spans x in [-0.1, 0.1].
        expected = np.array([[x, y, -0.015] for x in (-0.1, 0.05) for y in (-0.075, 0.075)])
        np.testing.assert_allclose(_sorted_rows(points), expected, atol=1e-3)


@pytest.mark.sim
def test_box_against_a_wall_reads_both_faces():
    wall = BoxSpec("wall", size=(0.02, 0.6, 0.3), position=(0.06, 0.0, 0.15))
    with World(Layout(boxes=(wall,))) as world:
        world.step(30)
        contacts = world.environment_contacts()
        on_wall = [c for c in contacts if c.body == "wall"]
        assert len(contacts) == 8 and len(on_wall) == 4
        for c in on_wall:
            np.testing.assert_allclose(c.normal, [-1.0, 0.0, 0.0], atol=1e-3)
            assert c.point[0] == pytest.approx(0.05, abs=1e-3)
        assert world.scene().n_contacts == 8


@pytest.mark.sim
def test_block_tipped_onto_an_edge_gives_two_contacts():
    with World(Layout(object=ObjectSpec("block"))) as world:
        q = np.array([0.0, math.sin(0.15), 0.0, math.cos(0.15)])  # 0.3 rad about y
        world.set_object_pose([0.0, 0.0, 0.06], q)
        lowest = world.to_world(world.object_geometry.support([0, 0, -1], 0.0).points)
        world.set_object_pose([0.0, 0.0, 0.06 - lowest[:, 2].min()], q)
        world.step(1)
        contacts = world.environment_contacts()
        assert len(contacts) == 2
        for c in contacts:  # on the +x bottom edge... of the object, normal = table +z
            assert c.point[0] == pytest.approx(0.025) and c.point[2] == pytest.approx(-0.05)
            np.testing.assert_allclose(
                world.to_world(c.normal) - world.to_world([0, 0, 0]), [0, 0, 1], atol=1e-3
            )


@pytest.mark.sim
@pytest.mark.parametrize(
    ("shape", "n_contacts"),
    [("box", 4), ("block", 4), ("book", 4), ("rhomboid", 4), ("cylinder", 6)],
)
def test_every_shape_rests_on_its_bottom_face(shape, n_contacts):
    with World(Layout(object=ObjectSpec(shape))) as world:
        start = world.object_pose()[0]
        world.step(120)
        np.testing.assert_allclose(world.object_pose()[0], start, atol=2e-3)
        contacts = world.environment_contacts()
        assert len(contacts) == n_contacts
        h = world.object_geometry.half_height
        for c in contacts:
            np.testing.assert_allclose(c.normal, [0.0, 0.0, 1.0], atol=1e-3)
            assert c.point[2] == pytest.approx(-h, abs=1e-9)
        assert world.scene().n_contacts == n_contacts


@pytest.mark.sim
def test_close_twice_is_fine_and_a_closed_world_refuses_work():
    world = World()
    world.close()
    world.close()
    assert world.closed
    with pytest.raises(SimulationError, match="closed"):
        world.step(1)


@pytest.mark.sim
@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: ObjectSpec(shape="sphere"), "shape"),
        (lambda: ObjectSpec(shape="cylindre"), 'did you mean "cylinder"'),
        (lambda: ObjectSpec(mass=-1.0), "mass"),
        (lambda: ObjectSpec(size=(0.1, 0.1, 0.0)), "size"),
        (lambda: ObjectSpec(shape="cylinder", size=(0.05, 0.07, 0.1)), "size"),
        (lambda: ObjectSpec(lateral_friction=-0.1), "lateral_friction"),
        (lambda: FingertipSpec(max_force=0.0), "fingertip.max_force"),
        (lambda: Layout(object_xy=(0.0, float("nan"))), "object_xy"),
        (lambda: Layout(fingertips=()), "fingertips"),
        (lambda: Layout(boxes=(BoxSpec("table", (1, 1, 1), (0, 0, 0)),)), "boxes[0].name"),
        (lambda: World(timestep=0.0), "timestep"),
    ],
)
def test_invalid_specs_raise_naming_the_argument(make, field):
    with pytest.raises(InvalidOption, match=re.escape(field)):
        make()


@pytest.mark.sim
def test_invalid_world_arguments_raise_naming_the_argument(world):
    nan = float("nan")
    with pytest.raises(InvalidOption, match=r"position: expected 3 finite numbers"):
        world.move_fingertip(0, [0.0, nan, 0.1])
    with pytest.raises(InvalidOption, match="position"):
        world.set_object_pose([nan, 0.0, 0.0], [0, 0, 0, 1])
    with pytest.raises(InvalidOption, match="quaternion"):
        world.set_object_pose([0.0, 0.0, 0.05], [0, 0, 0, 0])
    with pytest.raises(InvalidOption, match="fingertip index"):
        world.move_fingertip(2, [0.0, 0.0, 0.1])
    with pytest.raises(InvalidOption, match="n_substeps"):
        world.step(0)
    with pytest.raises(InvalidOption, match="mass"):
        world.set_object_mass(-2.0)
    with pytest.raises(InvalidOption, match="body"):
        world.set_lateral_friction("tabel", 0.3)
    with pytest.raises(InvalidOption, match="state_id"):
        world.restore_state(12345)
    assert np.all(np.isfinite(world.object_pose()[0]))  # nothing was applied


@pytest.mark.sim
def test_object_off_the_table_is_a_divergence(world):
    assert world.divergence() is None
    world.set_object_pose([0.0, 0.0, -1.0], [0, 0, 0, 1])
    assert "fell off" in world.divergence()
    with pytest.raises(SimulationError, match="object position"):
        world.step(1)


@pytest.mark.sim
def test_set_object_mass_changes_the_scene_mass(world):
    world.set_object_mass(2.5)
    assert world.object_mass() == pytest.approx(2.5)
    world.step(10)
    assert world.scene().mass == pytest.approx(2.5)


@pytest.mark.sim
def test_render_gives_an_rgb_image(world):
    image = world.render(64, 48)
    assert image.shape == (48, 64, 3) and image.dtype == np.uint8
    assert image.std() > 0  # not blank


@pytest.mark.sim
def test_every_pybullet_call_in_sim_passes_its_client_id():
    """Several worlds per process rely on it: no call may fall back to the default client."""
    exempt = {"connect"}  # creates the client
    package = Path(amp_gym.sim.__file__).parent
    missing = []
    for path in sorted(package.glob("*.py")):
        tree = ast.parse(path.read_text())
        imports_pybullet = any(
            isinstance(node, ast.Import) and any(a.name == "pybullet" for a in node.names)
            for node in ast.walk(tree)
        )
        if not imports_pybullet:
            continue
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and isinstance(node.func.value, ast.Name)
                and node.func.value.id == "p"
                and node.func.attr not in exempt
                and not any(k.arg == "physicsClientId" for k in node.keywords)
            ):
                missing.append(f"{path.name}:{node.lineno} p.{node.func.attr}")
    assert missing == []


@pytest.mark.sim
def test_fingertip_targets_are_validated_and_copied_on_the_fast_path(world):
    target = np.array([0.01, 0.02, 0.1])
    world.move_fingertip(0, target)
    target[0] = 5.0  # the caller's array is not the world's
    assert world.fingertip_target(0) == pytest.approx([0.01, 0.02, 0.1], abs=0.0)
    for bad in (
        np.array([0.0, np.nan, 0.1]),
        np.array([np.inf, 0.0, 0.1]),
        np.array([1e308, 1e308, -np.inf]),
    ):
        with pytest.raises(InvalidOption, match=r"position: expected 3 finite numbers"):
            world.move_fingertip(0, bad)
    with pytest.raises(InvalidOption, match=r"position: expected 3 numbers"):
        world.move_fingertip(0, np.zeros(4))
    world.move_fingertip(0, np.array([1e308, 1e308, 0.0]))  # finite, though its sum is not
    world.move_fingertip(1, np.array([0, 0, 1], dtype=np.int64))  # other dtypes: converted
    assert world.fingertip_target(1).dtype == np.float64


@pytest.mark.sim
def test_object_pose_and_velocity_read_outs_match_the_inertial_frame_formulas():
    from amp_gym.sim.transforms import quaternion_multiply, rotation_matrix

    layout = Layout(object=ObjectSpec("rhomboid"))
    with World(layout) as world:
        world.step(30)
        position, quaternion = world.object_pose()
        cid, body = world._cid, world._object
        import pybullet as p

        com, q_com = p.getBasePositionAndOrientation(body, physicsClientId=cid)
        # the object frame composed with the inertial frame is Bullet's base frame
        q = quaternion_multiply(quaternion, world._inertial_quaternion)
        assert q == pytest.approx(np.array(q_com), abs=1e-12)
        R = rotation_matrix(quaternion)
        assert position + R @ world._inertial_position == pytest.approx(np.array(com), abs=1e-12)
        p.resetBaseVelocity(body, [0.1, 0.0, 0.0], [0.0, 0.0, 2.0], physicsClientId=cid)
        linear, angular = world.object_velocity()
        # rigid motion: v(origin) = v(com) + w x (origin - com)
        expected = np.array([0.1, 0.0, 0.0]) + np.cross([0.0, 0.0, 2.0], position - np.array(com))
        assert linear == pytest.approx(expected, abs=1e-12)
        assert angular == pytest.approx([0.0, 0.0, 2.0], abs=0.0)


@pytest.mark.sim
def test_named_contact_fields_read_a_resting_box_as_physics_says(world):
    """The named indices pick the right fields: normals up, tiny distances, forces carry m g."""
    import pybullet as p

    from amp_gym.sim.bullet import (
        CONTACT_DISTANCE,
        CONTACT_NORMAL_FORCE,
        CONTACT_NORMAL_ON_B,
        CONTACT_POSITION_ON_A,
        dynamics_info,
    )

    world.step(240)
    table = world._names["table"]
    rows = p.getContactPoints(bodyA=world._object, bodyB=table, physicsClientId=world._cid)
    assert rows
    for q in rows:
        assert q[CONTACT_NORMAL_ON_B] == pytest.approx((0.0, 0.0, 1.0), abs=1e-6)
        assert abs(q[CONTACT_DISTANCE]) < 1e-3
        assert q[CONTACT_POSITION_ON_A][2] == pytest.approx(0.0, abs=1e-3)  # the box's bottom
    weight = world.object_mass() * 9.81
    assert sum(q[CONTACT_NORMAL_FORCE] for q in rows) == pytest.approx(weight, rel=1e-2)
    info = dynamics_info(world._object, world._cid)
    assert info.mass == world.object_mass() == 0.5
    assert info.lateral_friction == world.lateral_friction("object") == 1.0
    assert info.local_inertial_orientation == pytest.approx((0.0, 0.0, 0.0, 1.0))


@pytest.mark.sim
def test_cached_friction_and_mass_follow_every_change_and_survive_restores(world):
    state = world.save_state()
    world.set_lateral_friction("table", 0.3)
    world.set_object_mass(0.9)
    world.restore_state(state)  # restoreState leaves dynamics alone, and so do the read-outs
    from amp_gym.sim.bullet import dynamics_info

    table = world._names["table"]
    assert world.lateral_friction("table") == dynamics_info(table, world._cid).lateral_friction
    assert world.lateral_friction("table") == 0.3
    assert world.object_mass() == dynamics_info(world._object, world._cid).mass == 0.9
    world.load(world.layout)
    assert world.lateral_friction("table") == 0.5 and world.object_mass() == 0.5
    world.close()
    with pytest.raises(SimulationError, match="closed"):
        world.object_mass()
    with pytest.raises(SimulationError, match="closed"):
        world.lateral_friction("table")


@pytest.mark.sim
def test_park_fingertip_puts_one_fingertip_at_its_spot_at_rest(world):
    world.teleport_fingertip(1, [0.2, 0.0, 0.3])
    world.move_fingertip(1, [0.25, 0.0, 0.3])
    world.park_fingertip(1)
    np.testing.assert_array_equal(world.fingertip_target(1), [0.0, 0.1, 1.0])
    np.testing.assert_array_equal(world.fingertip_position(1), [0.0, 0.1, 1.0])
    world.step(10)
    assert world.fingertip_position(1) == pytest.approx([0.0, 0.1, 1.0], abs=1e-9)
    with pytest.raises(InvalidOption, match=r"^i: expected a fingertip index"):
        world.park_fingertip(2)


@pytest.mark.sim
def test_divergence_fast_path_gives_the_term_by_term_verdict(world):
    """Finite values whose sum overflows are finite; one NaN among them is not."""
    import pybullet as p

    cid, tip = world._cid, world._tips[0].body
    p.resetBaseVelocity(tip, [1e308, 1e308, 0.0], [0.0, 0.0, 0.0], physicsClientId=cid)
    assert world.divergence() is None  # the sum is inf, every term is finite
    p.resetBaseVelocity(tip, [1e308, 1e308, float("nan")], [0.0] * 3, physicsClientId=cid)
    assert world.divergence().startswith("fingertip0 pose or velocity: expected finite values")


@pytest.mark.sim
def test_object_pose_read_once_per_physics_change_is_always_the_current_one(world):
    """The pose read-outs follow every change and hand out copies."""
    import pybullet as p

    from amp_gym.sim.transforms import quaternion_multiply, rotation_matrix

    def fresh():
        com, q_com = p.getBasePositionAndOrientation(world._object, physicsClientId=world._cid)
        q = quaternion_multiply(q_com, world._inertial_conjugate)
        return np.array(com) - rotation_matrix(q) @ world._inertial_position, q

    def check():
        position, quaternion = world.object_pose()
        expected = fresh()
        np.testing.assert_array_equal(position, expected[0])
        np.testing.assert_array_equal(quaternion, expected[1])
        position[:] = 7.0  # a copy: the next read-out is not changed
        np.testing.assert_array_equal(world.object_pose()[0], expected[0])

    check()
    saved = world.save_state()
    world.teleport_fingertip(0, world.placement_targets(_placement(world, "face-x"), 0.005)[0])
    world.move_fingertip(0, world.fingertip_target(0) + [0.01, 0.0, 0.0])
    for _ in range(3):
        world.step(5)
        check()
    world.set_object_pose([0.05, 0.02, 0.06], yaw_quaternion(0.3))
    check()
    world.restore_state(saved)
    check()
    with world.reset_context():
        check()
    world.set_object_mass(0.7)
    check()
    world.close()
    with pytest.raises(SimulationError, match="closed"):
        world.object_pose()
