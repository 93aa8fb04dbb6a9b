"""Executing a primitive in PyBullet: closest twist, single shooting, fingertip tracking.

For a chosen primitive and desired object displacement: hold the mode's twist closest to
the desired one, single-shoot it with the environment moved consistently and cut the plan at
the first failing knot, drive the fingertips from pre-contact along the waypoints, then back
off and park or keep holding as the caller decided, and settle; :class:`ExecutionResult`
gives both the planned and the actual pose. The tracking is :func:`track_plan`, which the
hand-written baseline also runs on its unchecked :func:`nominal_plan`
(docs/simulation.md#envs-executor).
"""

from __future__ import annotations

import time
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from amp_gym.amp import Primitive
from amp_gym.contact import ContactRows, scene_rows
from amp_gym.control import (
    ContactTrack,
    ModeAlongPlan,
    ShootingPlan,
    closest_twist_in_mode,
    inside_polygon,
    single_shoot,
)
from amp_gym.envs.amp_runner import snap_gravity
from amp_gym.scene import Scene
from amp_gym.sim import TOUCH_DISTANCE, EnvironmentBox, Geometry, Placement, World
from amp_gym.sim.transforms import rotation_matrix
from amp_gym.types import FloatArray, Twist
from amp_gym.vec import norm3

__all__ = [
    "ExecutionSettings",
    "SettleRule",
    "ExecutionResult",
    "execute_primitive",
    "nominal_plan",
    "pose_matrix",
    "release_fingertips",
    "track_plan",
]

_SAME_DIRECTION = 0.999  # cosine: a face whose normal is this close to a contact's holds it
_REST_CHECKS = 4  # speed checks in a row (4 physics steps apart) that must find the object at rest
_SPEED_NOISE = 1e-5  # m/s: a rise in speed below this is read-out noise, not a start
#: The constraint rows of the scenes planned in (scenes are immutable; kept while alive).
_SCENE_ROWS: weakref.WeakKeyDictionary[Scene, ContactRows] = weakref.WeakKeyDictionary()
#: Per scene planned in: its geometry and :func:`_object_side`'s answer (kept while alive).
_OBJECT_SIDES: weakref.WeakKeyDictionary[
    Scene, tuple[Geometry, tuple[tuple[bool, FloatArray | None], ...]]
] = weakref.WeakKeyDictionary()
#: Per fixed box (immutable, kept while alive): the faces found so far.
_BOX_FACES: weakref.WeakKeyDictionary[EnvironmentBox, dict[tuple[int, float], FloatArray]] = (
    weakref.WeakKeyDictionary()
)


@dataclass(frozen=True, kw_only=True)
class SettleRule:
    """When the physics has settled after a primitive (:func:`settle`).

    Attributes:
        min_substeps: Physics steps after the primitive, at least.
        max_substeps: Physics steps after the primitive, at most (the object settles
            when slower than ``speed``).
        speed: Object speed (m/s, and rad/s times 0.05 m) counted as at rest.
    """

    min_substeps: int = 6
    max_substeps: int = 120
    speed: float = 0.01


@dataclass(frozen=True, kw_only=True)
class ExecutionSettings:
    """How a primitive is executed: physics steps per phase, then the plan and the targets.

    Attributes:
        approach_substeps: Physics steps from pre-contact into contact.
        substeps_per_target: Physics steps per fingertip target update while tracking.
        hold_substeps: Physics steps at the final targets before releasing.
        release_substeps: Physics steps backing off along the normals.
        settle: When the physics has settled after the primitive.
        horizon: Duration (s) of the held twist for the full desired displacement.
        n_knots: Shooting intervals (the mode checked at each knot after the start).
        cut_refinement: Bisection steps locating where the mode stops holding inside
            the first failing interval (the plan ends there, not at the knot before: a
            book pushed to the table edge reaches it).
        press_depth: How far (m) inside the surface the fingertip targets are: the
            constraint presses with up to its force limit.
        standoff: Pre-contact gap (m) along the outward contact normal.
    """

    approach_substeps: int = 10
    substeps_per_target: int = 2
    hold_substeps: int = 3
    release_substeps: int = 3
    settle: SettleRule = SettleRule()
    horizon: float = 0.25
    n_knots: int = 5
    cut_refinement: int = 5
    press_depth: float = 0.002
    standoff: float = 0.005


def pose_matrix(position: FloatArray, quaternion: FloatArray) -> FloatArray:
    """World-from-object homogeneous transform, shape (4, 4), from a position and xyzw."""
    T = np.eye(4)
    T[:3, :3] = rotation_matrix(quaternion)
    T[:3, 3] = position
    return T


@dataclass(frozen=True, eq=False)
class ExecutionResult:
    """What executing one primitive did.

    Attributes:
        twist: The held body twist, shape (6,), object frame (m/s, rad/s).
        plan: The shooting plan up to its last feasible knot.
        n_knots_feasible: Leading knots at which the mode was feasible (>= 1).
        planned_pose: World-from-object transform at the end of the plan, shape (4, 4).
        achieved_pose: World-from-object transform after the physics settled, (4, 4).
        n_substeps: Physics steps taken.
        released: Whether the fingertips let go (False: they still hold the object).
        fingers: The fingertip of each placement finger.
        executed: Whether any motion was tracked (False when the plan had no feasible
            interval; the fingertips then never touched the object).
        timing_ms: ``"shooting"`` (QP, integration and knot checks) and ``"physics"``.
    """

    twist: Twist
    plan: ShootingPlan
    n_knots_feasible: int
    planned_pose: FloatArray
    achieved_pose: FloatArray
    n_substeps: int
    released: bool
    executed: bool
    fingers: tuple[int, ...] = ()
    timing_ms: dict[str, float] = field(default_factory=dict)


def plan_primitive(
    world: World,
    primitive: Primitive,
    scene: Scene,
    placement: Placement,
    displacement: Twist,
    settings: ExecutionSettings,
) -> tuple[Twist, ShootingPlan]:
    """Closest twist in the mode and the single-shooting plan (no physics).

    Args:
        world: The world (object pose and gravity read-outs).
        primitive: The primitive (its mode and certificate).
        scene: The scene with the placement's hand contacts (object frame).
        placement: The placement (object frame).
        displacement: Desired displacement twist over the horizon, shape (6,), object
            frame (m, rad).
        settings: Execution settings.

    Returns:
        ``(twist, plan)``: the held body twist (m/s, rad/s) and the plan, truncated at
        its last feasible knot.
    """
    desired = np.asarray(displacement, dtype=np.float64) / settings.horizon
    rows = _SCENE_ROWS.get(scene)
    if rows is None:  # a library's scene serves every step the memo finds it again
        rows = _SCENE_ROWS[scene] = scene_rows(scene)
    twist = closest_twist_in_mode(
        rows, primitive.cs_mode, primitive.ss_mode, desired, primitive.certificate
    )
    position, quaternion = world.object_pose()
    check = ModeAlongPlan(
        scene,
        primitive.cs_mode,
        primitive.ss_mode,
        twist,
        contact_tracks(world, scene),
        interval=settings.horizon / settings.n_knots,
        gravity_snap=snap_gravity,
    )
    plan = single_shoot(
        pose_matrix(position, quaternion),
        twist,
        settings.horizon,
        settings.n_knots,
        placement.points,
        check,
        refine=settings.cut_refinement,
    )
    return twist, plan.truncated()


def contact_tracks(world: World, scene: Scene) -> tuple[ContactTrack, ...]:
    """What the world knows of each environment contact's geometry, for the knot check.

    For each environment contact of ``scene``: whether its point is a vertex of the
    object (within ``TOUCH_DISTANCE``: patch corners clipped by a fixed body's extent lie
    that close to the corner they stand for), the environment face it lies on (a face of a fixed box whose outward normal is
    the contact normal and whose plane and extent hold the point, within
    ``TOUCH_DISTANCE``; corners in the object frame now) and the object face it lies on
    (outward normal opposite to the contact normal). Geometry only: no contact query.

    Args:
        world: The world, in the state ``scene`` was read from.
        scene: The scene (object frame), e.g. a library's.

    Returns:
        One :class:`~amp_gym.control.ContactTrack` per environment contact (a face not
        found is None: unbounded).
    """
    position, quaternion = world.object_pose()
    R = rotation_matrix(quaternion)
    boxes = [_box_faces(box) for box in world.environment_boxes()]
    tracks = []
    for c, (vertex, object_face) in zip(
        scene.contacts, _object_side(scene, world.object_geometry), strict=True
    ):
        x, normal = R @ c.point + position, R @ c.normal  # world
        env_face = None
        for box, Rb, faces in boxes:
            corners = _box_face(box, Rb, normal, faces)
            if corners is None or abs(float((x - corners[0]) @ normal)) > TOUCH_DISTANCE:
                continue
            if inside_polygon(x, corners, normal, TOUCH_DISTANCE):
                env_face = (corners - position) @ R  # world -> object frame now
                break
        tracks.append(ContactTrack(vertex, env_face, object_face))
    return tuple(tracks)


def execute_primitive(
    world: World,
    primitive: Primitive,
    scene: Scene,
    placement: Placement,
    displacement: Twist,
    settings: ExecutionSettings | None = None,
    *,
    fingers: Sequence[int] | None = None,
    in_contact: bool = False,
    handover: Sequence[int] = (),
    release: bool | Callable[[], bool] = True,
    on_substep: Callable[[], None] | None = None,
) -> ExecutionResult:
    """Plan a primitive and execute it with the fingertips while stepping physics.

    Args:
        world: The world.
        primitive: The primitive.
        scene: The scene with the placement's hand contacts (the library's scene).
        placement: The placement (object frame).
        displacement: Desired displacement twist, shape (6,), object frame (m, rad).
        settings: Execution settings (defaults when None).
        fingers: Fingertip index for each finger of the placement (default 0, 1, ...).
        in_contact: The fingers already press at this placement (a held object): no
            teleport and approach.
        handover: Fingertips that hold the object now and are parked only once the new
            fingers touch it (a regrasp); every other unused fingertip is parked first.
        release: True: back off and park at the end; False: keep holding; a callable:
            asked once after the hold (True: let go); it may read the world and must not
            change it.
        on_substep: Called after each physics advance of the approach, the tracking, the
            hold, the release and the final settling (e.g. to record video frames). It
            must not change the simulation.

    Returns:
        The :class:`ExecutionResult`.

    Raises:
        SimulationError: The physics diverged (from :meth:`World.step`).
    """
    settings = settings or ExecutionSettings()
    t0 = time.perf_counter()
    _, plan = plan_primitive(world, primitive, scene, placement, displacement, settings)
    t1 = time.perf_counter()
    result = track_plan(
        world,
        plan,
        placement,
        settings,
        fingers=fingers,
        in_contact=in_contact,
        handover=handover,
        release=release,
        on_substep=on_substep,
    )
    return replace(result, timing_ms={"shooting": 1e3 * (t1 - t0), **result.timing_ms})


def nominal_plan(
    world: World, placement: Placement, displacement: Twist, settings: ExecutionSettings
) -> ShootingPlan:
    """The plan of a fixed motion: the object moving rigidly by ``displacement``, unchecked.

    The twist ``displacement / horizon`` held for ``settings.horizon``, integrated at
    ``settings.n_knots`` knots with no mode check (every knot counts as feasible): where
    the placement's contact points would go if the object followed the motion exactly.

    Args:
        world: The world (object pose read-out).
        placement: The placement (object frame).
        displacement: Desired displacement twist, shape (6,), object frame (m, rad).
        settings: Execution settings (``horizon``, ``n_knots``).

    Returns:
        The full plan (``n_feasible == n_knots + 1``).
    """
    twist = np.asarray(displacement, dtype=np.float64) / settings.horizon
    return single_shoot(
        pose_matrix(*world.object_pose()),
        twist,
        settings.horizon,
        settings.n_knots,
        placement.points,
    )


def track_plan(
    world: World,
    plan: ShootingPlan,
    placement: Placement,
    settings: ExecutionSettings | None = None,
    *,
    fingers: Sequence[int] | None = None,
    in_contact: bool = False,
    handover: Sequence[int] = (),
    release: bool | Callable[[], bool] = True,
    on_substep: Callable[[], None] | None = None,
) -> ExecutionResult:
    """Drive the fingertips along a plan's waypoints while stepping physics, then settle.

    From pre-contact (``standoff`` out along each normal) into contact (``press_depth``
    in) over ``approach_substeps``, along :func:`tracking_targets`, a hold, then the
    release (or not) and the settling. A plan with no feasible interval (its last knot
    at t = 0) moves no fingertip.

    Args:
        world: The world.
        plan: The plan (:func:`plan_primitive`'s or :func:`nominal_plan`'s).
        placement: The placement (object frame) whose points the plan carries.
        settings: Execution settings (defaults when None).
        fingers: Fingertip index for each finger of the placement (default 0, 1, ...).
        in_contact: The fingers already press at this placement (a held object): no
            teleport and approach.
        handover: Fingertips that hold the object now and are parked only once the new
            fingers touch it (a regrasp); every other unused fingertip is parked first.
        release: True: back off and park at the end; False: keep holding; a callable:
            asked once after the hold (True: let go); it may read the world and must not
            change it.
        on_substep: Called after each physics advance (must not change the simulation).

    Returns:
        The :class:`ExecutionResult` (``timing_ms`` has ``"physics"``).

    Raises:
        SimulationError: The physics diverged (from :meth:`World.step`).
    """
    settings = settings or ExecutionSettings()
    t1 = time.perf_counter()
    n_fingers = placement.n_fingers
    tips = list(range(n_fingers)) if fingers is None else [int(j) for j in fingers]
    radii = np.array([world.fingertip_radius(j) for j in tips])
    # waypoints: contact points and inward normals in the world, shape (n_knots+1, n_fingers, 3)
    points = plan.finger_points
    normals = np.einsum("kij,nj->kni", plan.poses[:, :3, :3], placement.normals)
    n_sub = int(round(float(plan.times[-1]) / world.timestep))
    n_steps = 0
    executed = n_sub > 0
    released = False
    if executed:
        keep = set(tips) | ({int(j) for j in handover} if not in_contact else set())
        for j in range(world.n_fingertips):
            if j not in keep and not (in_contact and j in tips):
                world.park_fingertip(j)
        if not in_contact:
            pre = points[0] - (radii + settings.standoff)[:, None] * normals[0]
            touch = points[0] - (radii - settings.press_depth)[:, None] * normals[0]
            for j, tip in enumerate(tips):
                world.teleport_fingertip(tip, pre[j])
            for s in range(1, settings.approach_substeps + 1):
                alpha = s / settings.approach_substeps
                _drive(world, tips, pre + alpha * (touch - pre))
                world.step(1)
                n_steps += 1
                if on_substep is not None:
                    on_substep()
            for j in handover:
                if j not in tips:
                    world.park_fingertip(int(j))
        every = max(1, int(settings.substeps_per_target))
        targets = tracking_targets(
            plan.times, points, normals, radii - settings.press_depth, world.timestep, n_sub, every
        )
        for target in targets:
            _drive(world, tips, target)
            world.step(every)
            n_steps += every
            if on_substep is not None:
                on_substep()
        if settings.hold_substeps:
            world.step(settings.hold_substeps)
            n_steps += settings.hold_substeps
            if on_substep is not None:
                on_substep()
        released = bool(release()) if callable(release) else bool(release)
        if released:
            n_steps += _back_off(world, tips, normals[-1], settings, on_substep)
    else:
        released = not in_contact
    n_steps += _settle(world, settings, on_substep)
    t2 = time.perf_counter()
    return ExecutionResult(
        twist=plan.twist,
        plan=plan,
        n_knots_feasible=plan.n_feasible,
        planned_pose=plan.poses[-1].copy(),
        achieved_pose=pose_matrix(*world.object_pose()),
        n_substeps=n_steps,
        released=released,
        executed=executed,
        fingers=tuple(tips),
        timing_ms={"physics": 1e3 * (t2 - t1)},
    )


def tracking_targets(
    times: FloatArray,
    points: FloatArray,
    normals: FloatArray,
    offsets: FloatArray,
    timestep: float,
    n_substeps: int,
    every: int,
) -> FloatArray:
    """The fingertip centre targets of the tracking phase, one per ``every`` physics steps.

    At ``t = min(s * timestep, times[-1])`` for ``s = every, 2 every, ...`` up to the
    first ``s >= n_substeps``: the contact points and normals interpolated linearly
    between the knots around ``t`` (the normals renormalized), and the centre ``offsets``
    behind each point along its inward normal.

    Args:
        times: Knot times, shape (n_knots + 1,), s, increasing, at least 2.
        points: Contact points at the knots, shape (n_knots + 1, n_fingers, 3), world (m).
        normals: Inward contact normals at the knots, same shape, world, unit.
        offsets: Per finger, how far (m) the centre is behind the point along the inward
            normal (the radius less the press depth), shape (n_fingers,).
        timestep: Physics time step (s), > 0.
        n_substeps: Physics steps of the tracking, >= 1.
        every: Physics steps per target, >= 1.

    Returns:
        Shape (ceil(n_substeps / every), n_fingers, 3), world (m), in time order.
    """
    times = np.asarray(times, dtype=np.float64)
    steps = np.arange(every, n_substeps + every, every)
    t = np.minimum(steps * timestep, float(times[-1]))
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, times.shape[0] - 2)
    a = ((t - times[k]) / (times[k + 1] - times[k]))[:, None, None]
    p = (1 - a) * points[k] + a * points[k + 1]
    n = (1 - a) * normals[k] + a * normals[k + 1]
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    return p - np.asarray(offsets, dtype=np.float64)[:, None] * n


def settle(world: World, settings: ExecutionSettings | None = None) -> int:
    """Step until the object rests (or the settle budget is spent); returns the steps."""
    return _settle(world, settings or ExecutionSettings())


def release_fingertips(
    world: World,
    tips: Sequence[int],
    placement: Placement,
    settings: ExecutionSettings | None = None,
    on_substep: Callable[[], None] | None = None,
) -> int:
    """Open the fingers: the holding fingertips back off along their normals and park.

    The object is then left to the physics (it may fall back or drop) until it settles;
    nothing is judged or undone.

    Args:
        world: The world.
        tips: The holding fingertips, finger j of ``placement`` is ``tips[j]``.
        placement: The held placement (object frame).
        settings: Execution settings (defaults when None).
        on_substep: Called after each physics advance (must not change the simulation).

    Returns:
        Physics steps taken.
    """
    settings = settings or ExecutionSettings()
    R = rotation_matrix(world.object_pose()[1])
    normals = np.asarray(placement.normals, dtype=np.float64).reshape(-1, 3) @ R.T
    n = _back_off(world, tips, normals[: len(tips)], settings, on_substep)
    return n + _settle(world, settings, on_substep)


# --------------------------------------------------------------------------- helpers


def _object_side(scene: Scene, geometry: Geometry) -> tuple[tuple[bool, FloatArray | None], ...]:
    """Per environment contact: whether its point is an object vertex, the object face it is on.

    Both within ``TOUCH_DISTANCE`` and :data:`_SAME_DIRECTION` as :func:`contact_tracks`
    says; kept per scene and geometry (a library's scene comes back every step the memo
    finds it again).
    """
    kept = _OBJECT_SIDES.get(scene)
    if kept is not None and kept[0] is geometry:
        return kept[1]
    vertices = np.asarray(getattr(geometry, "vertices", np.zeros((0, 3)))).reshape(-1, 3)
    sides = []
    for c in scene.contacts:
        vertex = bool(
            vertices.shape[0]
            and float(np.min(np.linalg.norm(vertices - c.point, axis=1))) <= TOUCH_DISTANCE
        )
        object_face = None
        for face in geometry.faces:
            if float(face.normal @ -c.normal) >= _SAME_DIRECTION:
                object_face = np.asarray(face.vertices, dtype=np.float64)
                break
        sides.append((vertex, object_face))
    _OBJECT_SIDES[scene] = (geometry, tuple(sides))
    return tuple(sides)


def _box_faces(
    box: EnvironmentBox,
) -> tuple[EnvironmentBox, FloatArray, dict[tuple[int, float], FloatArray]]:
    """A fixed box, its rotation matrix (3, 3) and its faces found so far (kept per box)."""
    faces = _BOX_FACES.get(box)
    if faces is None:
        faces = _BOX_FACES[box] = {}
    return box, box.rotation, faces


def _box_face(
    box: EnvironmentBox,
    Rb: FloatArray,
    normal: FloatArray,
    faces: dict[tuple[int, float], FloatArray],
) -> FloatArray | None:
    """Corners (4, 3), world, of the box face whose outward normal is ``normal`` (world).

    Args:
        box: The fixed box.
        Rb: Its rotation matrix, (3, 3) (``box.rotation``).
        normal: The outward normal sought, (3,), world, unit.
        faces: The box's faces found so far, ``(axis, side)`` -> corners; updated.
    """
    local = Rb.T @ np.asarray(normal, dtype=np.float64)
    axis = int(np.argmax(np.abs(local)))
    if abs(float(local[axis])) < _SAME_DIRECTION:
        return None
    side = float(np.sign(local[axis]))
    key = (axis, side)
    if key not in faces:
        h = np.asarray(box.half_extents, dtype=np.float64)
        a, b = (i for i in range(3) if i != axis)
        corners = np.zeros((4, 3))
        for j, (sa, sb) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1))):
            corners[j, axis] = side * h[axis]
            corners[j, a], corners[j, b] = sa * h[a], sb * h[b]
        faces[key] = box.position + corners @ Rb.T
    return faces[key]


def _drive(world: World, tips: Sequence[int], targets: FloatArray) -> None:
    for tip, target in zip(tips, targets, strict=True):
        world.move_fingertip(tip, target)


def _back_off(
    world: World,
    tips: Sequence[int],
    normals: FloatArray,
    settings: ExecutionSettings,
    on_substep: Callable[[], None] | None = None,
) -> int:
    """Back the fingertips off along their contact normals, then park them.

    Args:
        world: The world.
        tips: Fingertip indices.
        normals: Inward contact normals (into the object), shape (len(tips), 3), world.
        settings: Execution settings (``release_substeps``, ``press_depth``, ``standoff``).
        on_substep: Called after each physics step (must not change the simulation).

    Returns:
        Physics steps taken.
    """
    end = np.array([world.fingertip_target(j) for j in tips]).reshape(-1, 3)
    n = 0
    for s in range(1, settings.release_substeps + 1):
        back = (settings.press_depth + settings.standoff) * s / settings.release_substeps
        _drive(world, tips, end - back * normals)
        world.step(1)
        n += 1
        if on_substep is not None:
            on_substep()
    for j in tips:
        world.park_fingertip(j)
    return n


def _settle(
    world: World, settings: ExecutionSettings, on_substep: Callable[[], None] | None = None
) -> int:
    """Step until the object rests: slower than ``settings.settle.speed``, not speeding up.

    "Not speeding up" matters right after a release: an object let go at rest starts to
    fall or tip slowly (near its balance angle), and its speed alone would say "at rest".
    Both must hold at :data:`_REST_CHECKS` checks in a row (16 physics steps, 67 ms at
    240 Hz): a block that falls back and rocks is slow for an instant at the top of each
    rebound, and one instant would stop the settling mid-swing.
    """
    rule = settings.settle
    n = 0
    calm = 0  # consecutive checks at rest
    previous = _speed(world)
    if rule.min_substeps:
        world.step(rule.min_substeps)
        n += rule.min_substeps
        if on_substep is not None:
            on_substep()
    while n < rule.max_substeps:
        speed = _speed(world)
        calm = calm + 1 if speed < rule.speed and speed <= previous + _SPEED_NOISE else 0
        if calm >= _REST_CHECKS:
            break
        previous = speed
        world.step(4)
        n += 4
        if on_substep is not None:
            on_substep()
    return n


def _speed(world: World) -> float:
    """The object's speed: m/s plus rad/s times 0.05 m."""
    linear, angular = world.object_velocity()
    return norm3(linear) + 0.05 * norm3(angular)
