"""Consistent single shooting: environment contacts move with the plan, contact-set cuts."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from amp_gym.amp import contact_dynamics, solve_feasibility
from amp_gym.control import ContactTrack, ModeAlongPlan, se3_exp, single_shoot, twist_in_frame
from amp_gym.errors import DegenerateGeometryError
from amp_gym.modes.signs import sign_vector
from amp_gym.scene import Scene, scene_from_dict
from amp_gym.sim.transforms import rotation_matrix
from amp_gym.tolerances import KNOT_EDGE_REACH, KNOT_GAP_TOL

HALF = 0.05  # m: half width of the block's square base


def block(mu_finger=0.3, mu_table=0.4, height=0.2, finger_z=0.08, hands=None) -> Scene:
    """A 0.1 x 0.1 x height block (1 kg) on a table, corners 0, 1 on the +x bottom edge."""
    corners = [(HALF, -HALF), (HALF, HALF), (-HALF, HALF), (-HALF, -HALF)]
    contacts = [
        {"point": [x, y, -height / 2], "normal": [0, 0, 1], "mu": mu_table} for x, y in corners
    ]
    if hands is None:  # one finger on the -x side face, pushing +x
        hands = [{"point": [-HALF, 0, finger_z], "normal": [1, 0, 0], "mu": mu_finger}]
    return scene_from_dict(
        {"name": "block", "dim": 3, "contacts": contacts, "hand_contacts": hands, "mass": 1.0}
    )


def pivot_twist(height=0.2, rate=1.0) -> np.ndarray:
    """Rotation about the +x bottom edge, top towards +x (rad/s)."""
    w = np.array([0.0, rate, 0.0])
    edge = np.array([HALF, 0.0, -height / 2])
    return np.concatenate([-np.cross(w, edge), w])


def test_pivot_at_3_degrees_is_feasible_once_the_table_turns_in_the_object_frame():
    """The issue's case: ``00++|0000``, side finger μ 0.3, table μ 0.4, 3° tilt."""
    scene, twist = block(), pivot_twist()
    assert solve_feasibility(contact_dynamics(scene), "00++", "0000").feasible  # the start
    motion = se3_exp(twist, math.radians(3.0))
    check = ModeAlongPlan(scene, "00++", "0000", twist)
    assert check(motion), check.last_failure
    # the old check rotated only gravity: a block on a tilted table, which says no
    tilted = dataclasses.replace(scene, gravity=motion[:3, :3].T @ scene.gravity)
    assert not solve_feasibility(contact_dynamics(tilted), "00++", "0000").feasible
    # past the balance angle (atan(0.5) = 26.6°) a pushing finger cannot hold it
    late = ModeAlongPlan(scene, "00++", "0000", twist)
    assert not late(se3_exp(twist, math.radians(29.0)))
    assert late.last_failure.startswith("force")


def test_moved_scene_of_a_pivot_turns_the_table_normal_and_lifts_the_far_corners():
    scene, twist = block(), pivot_twist()
    angle = math.radians(10.0)
    moved, v = ModeAlongPlan(scene, "00++", "0000", twist).knot_scene(se3_exp(twist, angle))
    np.testing.assert_array_equal(v, twist)
    for c0, c in zip(scene.contacts, moved.contacts, strict=True):
        np.testing.assert_allclose(c.point, c0.point, atol=1e-15)  # points of the object
        # the world's +z seen from the object, turned by -angle about y
        np.testing.assert_allclose(c.normal, [-math.sin(angle), 0, math.cos(angle)], atol=1e-12)
        assert c.tangent @ c.normal == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(moved.gravity, -9.81 * moved.contacts[0].normal, atol=1e-12)


def _book_scene(points, hands=True) -> Scene:
    contacts = [{"point": list(p), "normal": [0, 0, 1], "mu": 0.3} for p in points]
    hand = [{"point": [-0.1, 0, 0], "normal": [1, 0, 0], "mu": 0.8}] if hands else []
    return scene_from_dict(
        {"name": "book", "dim": 3, "contacts": contacts, "hand_contacts": hand, "mass": 0.4}
    )


BOOK_BOTTOM = np.array(
    [[-0.1, -0.075, -0.015], [0.1, -0.075, -0.015], [0.1, 0.075, -0.015], [-0.1, 0.075, -0.015]]
)


def _table_top(edge_x: float) -> np.ndarray:
    """The table top (object frame at the start): x from -0.5 to the edge, z = -0.015."""
    return np.array(
        [[-0.5, -0.4, -0.015], [edge_x, -0.4, -0.015], [edge_x, 0.4, -0.015], [-0.5, 0.4, -0.015]]
    )


def test_a_book_sliding_past_the_table_edge_is_cut_where_its_corners_leave_the_table():
    scene = _book_scene(BOOK_BOTTOM)
    tracks = [ContactTrack(True, _table_top(0.13), BOOK_BOTTOM)] * 4
    twist = np.array([0.1, 0, 0, 0, 0, 0])  # +x, 1 cm per knot below
    # default tangents for n = +z: t_x = +y, t_y = -x, so sliding +x reads "0-"
    check = ModeAlongPlan(scene, "0000", "0-0-0-0-", twist, tracks)
    plan = single_shoot(np.eye(4), twist, 1.0, 10, np.zeros((1, 3)), check)
    # the +x corners reach the edge (x = 0.13) after 3 cm: knots 0-3 hold, knot 4 is cut
    assert plan.n_feasible == 4, check.last_failure
    assert check.last_failure == "contact set: environment contact 1 left its surface"
    assert plan.cut and not plan.feasible
    # refined, the plan ends where the corners reach the edge (x = 0.135: after 0.35 s)
    tracks = [ContactTrack(True, _table_top(0.135), BOOK_BOTTOM)] * 4
    check = ModeAlongPlan(scene, "0000", "0-0-0-0-", twist, tracks)
    plan = single_shoot(np.eye(4), twist, 1.0, 10, np.zeros((1, 3)), check, refine=12)
    assert plan.n_feasible == 5 and plan.cut and plan.times.shape == (11,)
    slack = KNOT_GAP_TOL * scene.length_scale / 0.1  # s: the corner may overhang by tol
    assert 0.35 <= plan.times[4] <= 0.35 + slack + 1e-3
    np.testing.assert_allclose(plan.poses[4][:3, 3], [0.1 * plan.times[4], 0, 0], atol=1e-12)
    assert plan.truncated().times[-1] == plan.times[4]
    # without the face's extents the same plan runs to the end
    unbounded = ModeAlongPlan(scene, "0000", "0-0-0-0-", twist)
    assert single_shoot(np.eye(4), twist, 1.0, 10, np.zeros((1, 3)), unbounded).feasible


def test_a_book_corner_within_the_fingers_reach_of_the_edge_slides_on_past_it():
    """A press-pull leaves the book its fingers' tracking lag short of a cut at the edge:
    a corner that near the edge continues past it as the table edge under the book."""
    scene = _book_scene(BOOK_BOTTOM)
    reach = KNOT_EDGE_REACH * scene.length_scale
    assert 1.5e-3 < reach < 5e-3  # m: above the ~1.2 mm lag, far below a slide step
    twist = np.array([0.1, 0, 0, 0, 0, 0])  # +x, 1 cm per knot below
    short = 0.1 + 0.6 * reach  # the table edge, just ahead of the +x corners
    tracks = [ContactTrack(True, _table_top(short), BOOK_BOTTOM)] * 4
    check = ModeAlongPlan(scene, "0000", "0-0-0-0-", twist, tracks)
    plan = single_shoot(np.eye(4), twist, 0.5, 5, np.zeros((1, 3)), check, refine=5)
    assert plan.feasible, check.last_failure  # 5 cm: the book overhangs by 5 cm less that
    for d in (0.01, 0.03, 0.05):
        moved, _ = check.knot_scene(se3_exp(twist, d / 0.1))
        # the +x corners became points of the table (fixed in the world), the back ones stay
        np.testing.assert_allclose(moved.contacts[1].point, [0.1 - d, -0.075, -0.015])
        np.testing.assert_allclose(moved.contacts[2].point, [0.1 - d, 0.075, -0.015])
        np.testing.assert_allclose(moved.contacts[0].point, BOOK_BOTTOM[0])
    # beyond the reach the plan is still cut where the corners reach the edge
    far = 0.1 + 2 * reach
    tracks = [ContactTrack(True, _table_top(far), BOOK_BOTTOM)] * 4
    check = ModeAlongPlan(scene, "0000", "0-0-0-0-", twist, tracks)
    plan = single_shoot(np.eye(4), twist, 0.5, 5, np.zeros((1, 3)), check, refine=12)
    assert plan.cut and check.last_failure == "contact set: environment contact 1 left its surface"
    slack = KNOT_GAP_TOL * scene.length_scale / 0.1  # s
    assert 2 * reach / 0.1 <= plan.times[plan.n_feasible - 1] <= 2 * reach / 0.1 + slack + 1e-3
    # the reach is for vertices of the object: a patch point that near the edge is not on it
    point = np.array([0.1 - 0.1 * reach, 0.0, -0.015])
    table = _table_top(0.1 + 0.5 * reach)
    normal = np.array([0.0, 0.0, 1.0])
    gap = KNOT_GAP_TOL * scene.length_scale
    assert ContactTrack(False, table, BOOK_BOTTOM).kinds(point, normal, gap, reach) == ("object",)
    assert ContactTrack(True, table, BOOK_BOTTOM).kinds(point, normal, gap, reach) == (
        "object",
        "world",
    )
    assert ContactTrack(True, table, BOOK_BOTTOM).kinds(point, normal, gap) == ("object",)


def test_an_overhanging_book_keeps_sliding_on_the_table_edge_until_its_back_leaves():
    """Patch points on the table edge are points of the table (fixed in the world)."""
    edge = 0.05
    points = [
        [-0.1, -0.075, -0.015],
        [edge, -0.075, -0.015],
        [edge, 0.075, -0.015],
        [-0.1, 0.075, -0.015],
    ]
    scene = _book_scene(points)
    table = _table_top(edge)
    tracks = [
        ContactTrack(True, table, BOOK_BOTTOM),
        ContactTrack(False, table, BOOK_BOTTOM),  # where the book's sides cross the edge
        ContactTrack(False, table, BOOK_BOTTOM),
        ContactTrack(True, table, BOOK_BOTTOM),
    ]
    twist = np.array([0.1, 0, 0, 0, 0, 0])
    check = ModeAlongPlan(scene, "0000", "0-0-0-0-", twist, tracks)
    # the contact set: the back corners (x = -0.1) reach the edge after 15 cm
    for d in np.arange(0.01, 0.155, 0.01):
        moved, _ = check.knot_scene(se3_exp(twist, d / 0.1))
        np.testing.assert_allclose(moved.contacts[1].point, [edge - d, -0.075, -0.015])
        np.testing.assert_allclose(moved.contacts[0].point, points[0])
    assert check.knot_scene(se3_exp(twist, 1.6)) is None
    assert check.last_failure == "contact set: environment contact 0 left its surface"
    # the forces: once the centroid passes the edge (5 cm) the book tips, Problem 7.1 says
    check = ModeAlongPlan(scene, "0000", "0-0-0-0-", twist, tracks)
    plan = single_shoot(np.eye(4), twist, 1.0, 10, np.zeros((1, 3)), check)
    assert plan.n_feasible == 6 and check.last_failure.startswith("force")


def test_a_sliding_twist_that_turns_the_table_normal_breaks_the_contacting_rows():
    """Rolling the block about an axis off its contacts lifts one side at once."""
    scene = block()
    twist = np.array([0.0, 0.0, 0.0, 0.0, 0.5, 0.0])  # about y through the centroid
    check = ModeAlongPlan(scene, "0000", "0" * 8, twist)
    assert check.knot_scene(se3_exp(twist, 1e-3)) is None or not check(se3_exp(twist, 1e-3))


def _random_plan(rng):
    """A box scene, a start pose and a twist of one of three families (pivot, slide, lift)."""
    height = rng.uniform(0.05, 0.3)
    finger_z = rng.uniform(-height / 2, height / 2)
    hands = [
        {"point": [-HALF, 0, finger_z], "normal": [1, 0, 0], "mu": rng.uniform(0.1, 1.0)},
        {"point": [HALF, 0, finger_z], "normal": [-1, 0, 0], "mu": rng.uniform(0.1, 1.0)},
    ]
    scene = block(mu_table=rng.uniform(0.1, 1.0), height=height, hands=hands)
    family = rng.integers(3)
    if family == 0:
        twist = pivot_twist(height, rng.uniform(0.2, 2.0))
    elif family == 1:
        twist = np.array([*rng.normal(size=2) * 0.1, 0.0, 0.0, 0.0, rng.normal()])
    else:
        twist = np.array([*rng.normal(size=2) * 0.05, rng.uniform(0.05, 0.2), 0, 0, 0])
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0, math.pi)
    q = np.array([*np.sin(angle / 2) * axis, math.cos(angle / 2)])
    pose = np.eye(4)
    pose[:3, :3] = rotation_matrix(q)
    pose[:3, 3] = rng.normal(size=3) * 0.3
    return scene, twist, pose


def _mode(scene: Scene, twist: np.ndarray) -> tuple[str, str]:
    from amp_gym.contact import scene_rows

    rows = scene_rows(scene)
    v = twist.copy()
    v[3:] *= rows.length_scale
    cs = sign_vector(rows.N, v)
    contacting = [i for i, c in enumerate(cs) if c == "0"]
    T = rows.T.reshape(scene.n_contacts, rows.k, -1)[contacting].reshape(-1, v.size)
    return cs, sign_vector(T, v)


@pytest.mark.parametrize("seed", range(16))
def test_the_world_frame_and_the_moved_object_frame_agree(seed):
    rng = np.random.default_rng(seed)
    scene, twist, pose = _random_plan(rng)
    cs, ss = _mode(scene, twist)
    extent = rng.uniform(0.06, 0.3)  # the table top may end near the box
    table = np.array([[-1, -1, 0], [extent, -1, 0], [extent, 1, 0], [-1, 1, 0]], float)
    table[:, 2] = scene.contacts[0].point[2]
    tracks = [ContactTrack(True, table, None)] * scene.n_contacts
    obj = ModeAlongPlan(scene, cs, ss, twist, tracks)
    world = ModeAlongPlan(scene, cs, ss, twist, tracks, frame="world", pose=pose)
    # a plan starts where AMP found the mode feasible (the object frame trusts its start)
    start = solve_feasibility(contact_dynamics(scene), cs, ss).feasible
    for t in np.sort(rng.uniform(0.0, 0.5, size=4)):
        motion = se3_exp(twist, float(t))
        a, b = obj.knot_scene(motion), world.knot_scene(motion)
        assert (a is None) == (b is None)
        if a is not None:
            (sa, va), (sb, vb) = a, b
            for ca, cb in zip(sa.contacts, sb.contacts, strict=True):
                # the normal velocity of the contact point: a scalar, frame-free
                speed_a = ca.normal @ (va[:3] + np.cross(va[3:], ca.point))
                speed_b = cb.normal @ (vb[:3] + np.cross(vb[3:], cb.point))
                assert speed_a == pytest.approx(speed_b, abs=1e-12)
            fa = solve_feasibility(contact_dynamics(sa), cs, ss).feasible
            fb = solve_feasibility(contact_dynamics(sb), cs, ss).feasible
            assert fa == fb
        if start:
            assert obj(motion) == world(motion)
            assert obj.last_failure == world.last_failure


@pytest.mark.parametrize("seed", range(5))
def test_twist_in_frame_gives_every_material_point_the_same_velocity(seed):
    rng = np.random.default_rng(seed)
    twist = rng.normal(size=6)
    _, _, pose = _random_plan(rng)
    point = rng.normal(size=3)  # object frame
    body = twist[:3] + np.cross(twist[3:], point)
    moved = twist_in_frame(twist, pose)
    x = pose[:3, :3] @ point + pose[:3, 3]
    np.testing.assert_allclose(moved[:3] + np.cross(moved[3:], x), pose[:3, :3] @ body, atol=1e-12)


def test_bad_input_names_the_field():
    scene = block()
    with pytest.raises(DegenerateGeometryError, match="tracks"):
        ModeAlongPlan(scene, "0000", "0" * 8, np.zeros(6), [ContactTrack()])
    with pytest.raises(DegenerateGeometryError, match="frame"):
        ModeAlongPlan(scene, "0000", "0" * 8, np.zeros(6), frame="table")


def test_gravity_snap_keeps_solver_noise_from_failing_a_pinch_lift():
    """Two point fingertips pinching a book's edge resist no moment about their axis, so a
    1e-6 rad roll fails the lift -- unless gravity is judged on AMP's grid, as AMP would."""
    fingers = [
        {"point": [0.075, 0, 0.015], "normal": [0, 0, -1], "mu": 0.8, "max_normal_force": 25},
        {"point": [0.075, 0, -0.015], "normal": [0, 0, 1], "mu": 0.8, "max_normal_force": 25},
    ]
    scene = scene_from_dict(
        {"name": "pinch", "dim": 3, "contacts": [], "hand_contacts": fingers, "mass": 0.4}
    )
    assert solve_feasibility(contact_dynamics(scene), "", "").feasible
    twist = np.array([0.0, 0.0, 0.1, 4e-6, 0.0, 0.0])  # a lift with a roll of 1e-6 rad
    motion = se3_exp(twist, 0.25)
    assert not ModeAlongPlan(scene, "", "", twist)(motion)
    grid = ModeAlongPlan(scene, "", "", twist, gravity_snap=lambda g: np.round(g / 9.81, 4) * 9.81)
    assert grid(motion)


@pytest.mark.parametrize("seed", range(5))
def test_inside_polygon_matches_the_distance_to_a_random_convex_polygon(seed):
    """Regular polygons: inside iff the in-plane distance from the centre, along each edge's
    normal, is at most the apothem (+ tol); either winding; the off-plane part is ignored."""
    from amp_gym.control import inside_polygon

    rng = np.random.default_rng(seed)
    m, radius = int(rng.integers(3, 8)), rng.uniform(0.05, 0.5)
    angles = np.arange(m) * 2 * math.pi / m + rng.uniform(0, 1)
    flat = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(m)], axis=1)
    _, _, pose = _random_plan(rng)
    R, t = pose[:3, :3], pose[:3, 3]
    corners, normal = flat @ R.T + t, R[:, 2]
    apothem = radius * math.cos(math.pi / m)
    mids = (angles + math.pi / m)[None, :]
    for _ in range(50):
        p = rng.uniform(-1.5 * radius, 1.5 * radius, size=2)
        outside = float(np.max(p[0] * np.cos(mids) + p[1] * np.sin(mids))) - apothem
        x = R @ np.array([*p, rng.normal() * 0.1]) + t
        for tol in (0.0, 0.01, -0.01):
            if abs(outside - tol) > 1e-9:
                assert inside_polygon(x, corners, normal, tol) == (outside <= tol)
                assert inside_polygon(x, corners[::-1], normal, tol) == (outside <= tol)


def test_a_second_order_drift_off_a_wall_is_a_lift_off_not_a_velocity_cut():
    """A corner pivots about a horizontal diagonal while the opposite corner slides up a
    wall: the wall normal turns in the object frame, so the sliding corner drifts off the
    wall at second order (towards the axis, the free side). Its row turns clearly positive:
    the corner lets go, and the knot is judged with it separating -- by the forces (this
    made-up scene has no hand that could hold it), never as a velocity failure, with or
    without the knot interval's drift tolerance."""
    table, wall = [-HALF, -HALF, -0.1], [HALF, HALF, -0.1]
    scene = scene_from_dict(
        {
            "name": "wedge",
            "dim": 3,
            "contacts": [
                {"point": table, "normal": [0, 0, 1], "mu": 0.8},
                {"point": wall, "normal": [-1, 0, 0], "mu": 0.8},
            ],
            "hand_contacts": [{"point": [-HALF, 0, 0.1], "normal": [1, 0, 0], "mu": 0.8}],
        }
    )
    w = np.array([0.4, -0.4, 0.0])
    twist = np.concatenate([-np.cross(w, table), w])
    cs, ss = _mode(scene, twist)
    assert cs == "00" and ss[:2] == "00"  # the table corner sticks, the wall corner slides
    for interval in (None, 0.05):
        for t in (0.01, 0.3, 1.5):
            check = ModeAlongPlan(scene, cs, ss, twist, interval=interval)
            motion = se3_exp(twist, t)
            moved, _ = check.knot_scene(motion)
            corner = moved.contacts[1]
            assert corner.normal @ (twist[:3] + np.cross(twist[3:], corner.point)) > 0.0
            assert not check(motion)
            assert check.last_failure.startswith("force"), (interval, t, check.last_failure)
    # without the hand, and with the wall alone holding the table corner: the same verdict
    assert solve_feasibility(contact_dynamics(moved), "0+", ss[:2]).feasible is False


def test_contacts_that_lift_off_a_wall_let_go_and_the_pivot_goes_on():
    """A block pivots on its +x bottom edge away from a wall on its -x side (the carton
    tilting out of its corner): the wall contacts are contacting at the start (they move
    up the wall) and lift off at once. They let go: the plan holds while the finger can
    pivot the block without them, as for the block alone (cut past the balance angle)."""
    base = block()
    walls = [{"point": [-HALF, y, -0.1], "normal": [1, 0, 0], "mu": 0.4} for y in (-HALF, HALF)]
    scene = scene_from_dict(
        {
            "name": "cornered",
            "dim": 3,
            "contacts": [
                *(
                    {"point": list(c.point), "normal": list(c.normal), "mu": c.mu}
                    for c in base.contacts
                ),
                *walls,
            ],
            "hand_contacts": [{"point": [-HALF, 0, 0.08], "normal": [1, 0, 0], "mu": 0.3}],
            "mass": 1.0,
        }
    )
    twist = pivot_twist()
    cs, ss = _mode(scene, twist)
    assert cs == "00++00"  # the wall corners are contacting (sliding up) at the start
    assert solve_feasibility(contact_dynamics(scene), cs, ss).feasible
    for degrees in (0.5, 3.0, 10.0):
        check = ModeAlongPlan(scene, cs, ss, twist, interval=0.05)
        assert check(se3_exp(twist, math.radians(degrees))), (degrees, check.last_failure)
    late = ModeAlongPlan(scene, cs, ss, twist)
    assert not late(se3_exp(twist, math.radians(29.0)))
    assert late.last_failure.startswith("force")
    # into the wall (the pivot the other way round the far edge) is still cut
    w = np.array([0.0, -1.0, 0.0])
    into = np.concatenate([-np.cross(w, [-HALF, 0.0, -0.1]), w])
    check = ModeAlongPlan(scene, cs, ss, into)
    assert not check(se3_exp(into, math.radians(3.0)))


BOX_SIDE = np.array(
    [[-HALF, HALF, -0.1], [HALF, HALF, -0.1], [HALF, HALF, 0.1], [-HALF, HALF, 0.1]]
)
PLATE_X0 = -0.02  # m: the plate's -x edge; it ends at the box's +x side and half way up


def _flush_patch():
    """A 0.1 x 0.1 x 0.2 box whose +y side is flush against a smaller plate (normal -y):
    x from PLATE_X0 to 0.05, z from -0.1 (the table) to 0. The patch is the plate, its
    corners the contacts: 0 a box vertex, 1 where the box's +x edge crosses the plate's top
    edge, 2 a plate corner under the box side, 3 where the box's bottom edge crosses the
    plate's -x edge."""
    plate = np.array(
        [[PLATE_X0, HALF, -0.1], [HALF, HALF, -0.1], [HALF, HALF, 0.0], [PLATE_X0, HALF, 0.0]]
    )
    contacts = [{"point": list(p), "normal": [0, -1, 0], "mu": 0.5} for p in plate[[1, 2, 3, 0]]]
    scene = scene_from_dict(
        {"name": "flush", "dim": 3, "contacts": contacts, "hand_contacts": [], "mass": 0.3}
    )
    tracks = [ContactTrack(v, plate, BOX_SIDE) for v in (True, False, False, False)]
    # about the box's -x bottom edge (parallel to y, normal to the plate), top towards -x
    w = np.array([0.0, -1.0, 0.0])
    twist = np.concatenate([-np.cross(w, [-HALF, 0.0, -0.1]), w])
    return scene, tracks, twist


def _crossing_x(angle: float) -> float:
    """Where (world x, m) the turned box's +x edge crosses the plate's top edge (z = 0)."""
    return -HALF + 0.1 * math.cos(angle) - 0.1 * (1 - math.sin(angle)) * math.tan(angle)


def test_a_box_turning_flush_against_a_smaller_plate_keeps_its_patch_while_they_overlap():
    """The patch vertex where an object edge crosses the plate's edge moves along both
    edges: neither a point of the object nor one of the plate. It holds while the edges
    cross within both segments; the plan is cut once the box's edge passes the plate."""
    scene, tracks, twist = _flush_patch()
    end = float(
        next(a for a in np.linspace(0, 1, 100001) if _crossing_x(a) < PLATE_X0)
    )  # rad: the box's +x edge leaves the plate's top edge (about 35°)
    slack = 2 * KNOT_GAP_TOL * scene.length_scale / 0.1  # rad: the tolerance along the edge
    cs, ss = _mode(scene, twist)
    assert cs == "0000" and "0" in ss  # contacting; the crossing slides, so does the box vertex
    check = ModeAlongPlan(scene, cs, ss, twist, tracks)
    for angle in np.linspace(0.01, end - slack, 12):
        moved = check.knot_scene(se3_exp(twist, float(angle)))
        assert moved is not None, (angle, check.last_failure)
        crossing = moved[0].contacts[1].point
        # on the box's +x edge, at the plate's top edge: world z = 0, x = _crossing_x
        assert crossing[0] == pytest.approx(HALF) and crossing[1] == pytest.approx(HALF)
        world = se3_exp(twist, float(angle)) @ np.array([*crossing, 1.0])
        np.testing.assert_allclose(world[[0, 2]], [_crossing_x(angle), 0.0], atol=1e-9)
        # the velocity rows hold along the plan (there is no hand: the forces cannot)
        assert not check(se3_exp(twist, float(angle)))
        assert check.last_failure.startswith("force"), check.last_failure
    late = ModeAlongPlan(scene, cs, ss, twist, tracks)
    assert late.knot_scene(se3_exp(twist, end + slack)) is None
    assert late.last_failure == "contact set: environment contact 1 left its surface"


def test_a_patch_tilting_off_its_plate_lets_go_into_it_or_sliding_off_it_is_cut():
    scene, tracks, _ = _flush_patch()
    # tilting the side about the box's bottom +y edge: away from the plate the top
    # contacts let go (judged separating: by the forces, and there is no hand); into it
    # they would penetrate, a cut
    for rate, verdict in ((0.2, "force"), (-0.2, "contact set")):
        w = np.array([rate, 0.0, 0.0])
        tilt = np.concatenate([-np.cross(w, [0.0, HALF, -0.1]), w])
        check = ModeAlongPlan(scene, "0000", "0" * 8, tilt, tracks)
        assert not check(se3_exp(tilt, 0.05))
        assert check.last_failure.startswith(verdict), check.last_failure
    # sliding along +z (the box's +x edge stays on the plate's +x edge... and its crossing
    # with the top edge stays in the world): the patch holds until the bottom edge leaves
    up = np.array([0.0, 0.0, 0.1, 0.0, 0.0, 0.0])
    slide = ModeAlongPlan(scene, "0000", "0" * 8, up, tracks)
    assert slide.knot_scene(se3_exp(up, 0.5)) is not None, slide.last_failure
    # the plate's bottom corner (a box vertex at the start) is left behind at once
    assert slide.knot_scene(se3_exp(up, 1.5)) is None


def test_an_overhanging_book_turning_keeps_its_crossings_on_the_table_edge():
    """The book's sides cross the table edge: turning the book about z moves those patch
    vertices along the edge (neither a book point nor a table point). They follow the
    crossing while it stays on the book's side; the back corners, inside the table, keep
    their kind."""
    edge = 0.05
    points = [[-0.1, -0.075, -0.015], [edge, -0.075, -0.015], [edge, 0.075, -0.015]]
    points.append([-0.1, 0.075, -0.015])
    scene = _book_scene(points)
    table = _table_top(edge)
    tracks = [ContactTrack(v, table, BOOK_BOTTOM) for v in (True, False, False, True)]
    twist = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.2])  # about z through the centre
    cs, ss = _mode(scene, twist)
    check = ModeAlongPlan(scene, cs, ss, twist, tracks)
    for angle in (0.02, 0.1, 0.2):
        moved, _ = check.knot_scene(se3_exp(twist, angle / 0.2))
        for j, y in ((1, -0.075), (2, 0.075)):
            # on the book's side y, where it crosses the table edge x = edge in the world
            x = (edge + y * math.sin(angle)) / math.cos(angle)
            np.testing.assert_allclose(moved.contacts[j].point, [x, y, -0.015], atol=1e-12)
        np.testing.assert_allclose(moved.contacts[0].point, points[0])
    # the +y crossing reaches the book's front corner (x = 0.1) after turning 0.516 rad:
    # the corner comes onto the table, a new patch vertex: the contact set changes
    assert check.knot_scene(se3_exp(twist, 0.5 / 0.2)) is not None
    assert check.knot_scene(se3_exp(twist, 0.53 / 0.2)) is None
    assert check.last_failure == "contact set: environment contact 2 left its surface"


@pytest.mark.parametrize("seed", range(6))
def test_the_frames_agree_on_crossings_and_lift_offs(seed):
    """The flush patch (crossings) under random poses: random turns about the -x bottom
    edge (in the plate's plane, either way) or away from the plate about the bottom +y
    edge (a lift-off)."""
    rng = np.random.default_rng(seed)
    scene, tracks, _ = _flush_patch()
    _, _, pose = _random_plan(rng)
    rate = rng.uniform(0.2, 2.0)
    if seed % 2:
        pivot, w = np.array([-HALF, 0.0, -0.1]), np.array([0.0, rate * rng.choice([-1, 1]), 0])
    else:
        pivot, w = np.array([0.0, HALF, -0.1]), np.array([rate, 0.0, 0.0])
    twist = np.concatenate([-np.cross(w, pivot), w])
    cs, ss = _mode(scene, twist)
    obj = ModeAlongPlan(scene, cs, ss, twist, tracks)
    world = ModeAlongPlan(scene, cs, ss, twist, tracks, frame="world", pose=pose)
    for t in np.sort(rng.uniform(0.0, 1.0, size=4)):
        motion = se3_exp(twist, float(t))
        a, b = obj.knot_scene(motion), world.knot_scene(motion)
        assert (a is None) == (b is None)
        assert obj(motion) == world(motion)
        assert obj.last_failure == world.last_failure


def test_a_knot_moves_every_contact_exactly_as_the_per_contact_formulas():
    from amp_gym.control.consistency import _Knot, _project_tangent

    rng = np.random.default_rng(7)
    for _ in range(50):
        G = np.eye(4)
        G[:3, :3], G[:3, 3] = rotation_matrix(rng.normal(size=4)), rng.normal(size=3) * 0.01
        R, t = G[:3, :3], G[:3, 3]
        p0 = rng.normal(size=(5, 3)) * 0.05
        n0 = rng.normal(size=(5, 3))
        n0 /= np.linalg.norm(n0, axis=1, keepdims=True)
        t0 = np.cross(n0, rng.normal(size=(5, 3)))
        t0 /= np.linalg.norm(t0, axis=1, keepdims=True)
        knot = _Knot(R, t, p0, n0, t0)
        # bit for bit: batching must change no answer. The gaps are sums of products, as
        # the batch computes them; `@` of two 3-vectors is BLAS's dot, whose rounding
        # (fused multiply-adds or not) differs from machine to machine.
        for i in range(5):
            x = R @ p0[i] + t
            assert np.array_equal(knot.x[i], x)
            assert np.array_equal(knot.normal[i], R.T @ n0[i])
            assert knot.gap[i] == float(((x - p0[i]) * n0[i]).sum())
            assert np.array_equal(knot.world_point[i], R.T @ (p0[i] - t))
            assert knot.world_gap[i] == float((-(R.T @ (p0[i] - t) - p0[i]) * n0[i]).sum())
            assert np.array_equal(knot.tangent(i), _project_tangent(t0[i], R.T @ n0[i]))


def test_edge_planes_are_kept_by_exact_bytes_and_the_memo_is_bounded():
    from amp_gym.control import consistency

    square = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    up = np.array([0.0, 0.0, 1.0])
    unit, offsets = consistency._edge_planes(square, up)
    assert consistency._edge_planes(square, up)[0] is unit  # kept
    fresh = consistency._compute_edge_planes(square, up)
    assert np.array_equal(fresh[0], unit) and np.array_equal(fresh[1], offsets)
    # a point 0.25 outside the x = 1 edge, either winding
    assert consistency._outside(np.array([1.25, 0.5, 0.0]), (unit, offsets)) == pytest.approx(0.25)
    flipped = consistency._edge_planes(square[::-1], up)
    assert consistency._outside(np.array([1.25, 0.5, 0.0]), flipped) == pytest.approx(0.25)
    shifted = consistency._edge_planes(square + 1e-12, up)  # other bytes: its own answer
    assert shifted[1] == pytest.approx(offsets + 1e-12 * unit.sum(axis=1), abs=1e-15)
    for j in range(consistency._EDGE_PLANES_KEPT + 5):
        consistency._edge_planes(square + j, up)
    assert len(consistency._EDGE_PLANES) <= consistency._EDGE_PLANES_KEPT
